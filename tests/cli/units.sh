#!/bin/sh
# CLI: --units engineering (issue 27 item 2). run's summary and CSV in mm, bar (absolute, or
# gauge with sim.pressure_reference = gauge: p1_barg and the p_atm_bar column), degC, l/min
# ANR, each stated (the summary's first line, the CSV header); the summary's positions are the
# SI ones times 1000 to the digits printed; pneudrive plot reads the engineering CSV back (the
# reader converts to SI; test_csv engineering_read_back checks every value), and refuses gauge
# columns without their reference. Pressure bounds of --disturb/--vary/--free follow the file's
# sim.pressure_reference and gauge marks.
# usage: sh units.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
EX="$SRC/examples"
"$BIN" run "$EX/paper.json" -o "$T/si.csv" > "$T/si.txt" 2> "$ERR" || fail "run in SI" "$ERR"
"$BIN" run "$EX/paper.json" --units engineering -o "$T/eng.csv" > "$T/eng.txt" 2> "$ERR" ||
  fail "run --units engineering" "$ERR"
head -1 "$T/eng.txt" | grep -q 'units engineering (mm, bar absolute, degC, l/min ANR)$' &&
  head -1 "$T/si.txt" | grep -q 'units SI (m, Pa absolute, K, kg/s)$' &&
  ok "the summary states its units" || fail "summary's units line" "$T/eng.txt"
head -1 "$T/eng.csv" | grep -q '^time_s,x_mm,v_m_s,a_m_s2,p1_bar,p2_bar,.*,T1_degC,.*,G1_l_min_ANR,G2_l_min_ANR,stage,mode$' &&
  ok "the CSV header names the engineering units" || fail "engineering header" "$T/eng.csv"
# the stop position: SI metres (5 decimals) = engineering millimetres (2 decimals) / 1000
si=$(sed -n 's/.*stopped at t = [0-9.]* s, x = \([-0-9.]*\) m .*/\1/p' "$T/si.txt")
en=$(sed -n 's/.*stopped at t = [0-9.]* s, x = \([-0-9.]*\) mm .*/\1/p' "$T/eng.txt")
if [ -n "$si" ] && [ -n "$en" ] && awk -v a="$si" -v b="$en" 'BEGIN { d = a * 1000 - b; exit !(d < 0.0051 && d > -0.0051) }'; then
  ok "stop x = $si m = $en mm"
else
  fail "stop position: '$si' m against '$en' mm" "$T/eng.txt"
fi
"$BIN" plot "$T/eng.csv" --plot "$T/eng.png" -q 2> "$ERR" && [ -s "$T/eng.png" ] &&
  ok "pneudrive plot reads the engineering CSV" || fail "plot of the engineering CSV" "$ERR"
printf '{"sim": {"pressure_reference": "gauge"}, "gas": {"p_supply": "5 bar"}}\n' > "$T/g.json"
"$BIN" run "$T/g.json" --units engineering -q -o "$T/g.csv" 2> "$ERR" || fail "gauge run" "$ERR"
head -1 "$T/g.csv" | grep -q ',p1_barg,.*,p_atm_bar$' && ok "gauge: p1_barg and p_atm_bar" ||
  fail "gauge header" "$T/g.csv"
# bounds typed on the command line are read as the file reads its values (issue 27 item 1):
# under sim.pressure_reference = gauge an unmarked pressure bound is gauge (p_atm added, the
# file's 101325 Pa), a "barg" one is gauge in any file, a plain "bar" one absolute otherwise
lo_of() { python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print("%.0f %.0f" % (d["disturbances"][0]["lo"], d["disturbances"][0]["hi"]))' "$1"; }
"$BIN" robust "$T/g.json" --disturb gas.p_supply:4.4bar:5.6bar --samples 2 --json -q > "$T/rg.json" 2> "$ERR" &&
  "$BIN" robust "$EX/paper.json" --disturb gas.p_supply:4.4barg:5.6barg --samples 2 --json -q > "$T/rb.json" 2>> "$ERR" &&
  "$BIN" robust "$EX/paper.json" --disturb gas.p_supply:4.4bar:5.6bar --samples 2 --json -q > "$T/ra.json" 2>> "$ERR" ||
  fail "robust --disturb in bar" "$ERR"
[ "$(lo_of "$T/rg.json")" = "541325 661325" ] && [ "$(lo_of "$T/rb.json")" = "541325 661325" ] &&
  [ "$(lo_of "$T/ra.json")" = "440000 560000" ] &&
  ok "--disturb bounds: gauge by the file's reference or by barg, else absolute" ||
  fail "--disturb bounds: $(lo_of "$T/rg.json"), $(lo_of "$T/rb.json"), $(lo_of "$T/ra.json")"
"$BIN" sweep "$T/g.json" --vary gas.p_supply:4.4bar:5.6bar:2 -q -o "$T/sw.csv" 2> "$ERR" &&
  [ "$(sed -n '2s/,.*//p;3s/,.*//p' "$T/sw.csv" | tr '\n' ' ')" = "541325 661325 " ] &&
  ok "sweep --vary: gauge bounds under the gauge reference" || fail "sweep --vary gauge" "$T/sw.csv"
printf 'time_s,p1_barg\n0,5\n' > "$T/nog.csv"
refused "plot of gauge columns without p_atm_bar" 1 \
  '^pneudrive: .*nog\.csv:1: gauge pressure columns \(_barg\) without the column p_atm_bar they are relative to$' \
  "$BIN" plot "$T/nog.csv" --plot "$T/nog.png" && ok "gauge columns without their reference are refused"
finish "--units engineering: stated, converted, read back"
