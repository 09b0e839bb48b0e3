#!/bin/sh
# CLI: results people can look at. `run --plot/--report/--report-json/-o .mat`, the `plot`
# subcommand, `params --example`, help texts; and bad paths: exit 1 (2 for usage), exactly one
# line on stderr naming the file, no file created, an existing file untouched, no temporary
# file left behind.
# usage: sh results.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
CFG=$SRC/examples/paper.json

# ---- run with every output ------------------------------------------------------------------
if "$BIN" run "$CFG" -o "$T/p.csv" --plot "$T/p.png" --report --report-json "$T/r.json" \
    >"$T/out" 2>"$T/err"; then ok "run with -o, --plot, --report, --report-json"
else fail "run: exit $?" "$T/err"; fi
[ -s "$T/err" ] && fail "run: stderr not empty" "$T/err"

# the table: five stages in the article's order, numbers in the units of the header
prev=0
for s in acceleration steady deceleration positioning braking; do
  n=$(grep -n "^  $s " "$T/out" | head -1 | cut -d: -f1)
  if [ -z "$n" ] || [ "$n" -le "$prev" ]; then fail "report: row $s missing or out of order"; fi
  prev=${n:-$prev}
done
grep -q '\[bar\]' "$T/out" && grep -q '\[mm\]' "$T/out" || fail "report: header lacks units"
grep -q '^  braking .*(not reached)' "$T/out" && fail "report: braking not reached in the paper cycle"
ok "report table"

# PNG: signature, IHDR 1600x1200
if [ "$(png_size "$T/p.png")" = "1600 1200" ] && [ "$(wc -c < "$T/p.png")" -gt 50000 ]; then ok "PNG 1600x1200"
else fail "PNG signature/size: $(od -An -tu1 -N24 "$T/p.png" | tr -s ' \n' '  ')"; fi

# report JSON: exactly the documented keys (and the units block they are in: issue 27)
if command -v python3 >/dev/null 2>&1; then
  if python3 - "$T/r.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert list(d) == ["stages", "final", "solver", "units"], list(d)
assert d["units"] == {"set": "si", "pressure_reference": "absolute", "length": "m",
                      "pressure": "Pa", "time": "s", "speed": "m/s", "mass": "kg",
                      "p_atm": 101325.0, "p_atm_unit": "Pa"}, d["units"]
names = [s["name"] for s in d["stages"]]
assert names == ["acceleration", "steady", "deceleration", "positioning", "braking"], names
keys = ["name", "present", "t_start_s", "t_end_s", "v_mean_m_s", "v_max_m_s", "v_min_m_s",
        "p1_end_Pa", "p2_end_Pa", "x_end_m"]
for s in d["stages"]:
    assert sorted(s) == sorted(keys), sorted(s)
    assert s["present"] is True
    assert s["t_start_s"] < s["t_end_s"]
for a, b in zip(d["stages"], d["stages"][1:]):
    assert a["t_end_s"] == b["t_start_s"]
assert d["stages"][0]["t_start_s"] == 0
assert d["stages"][-1]["t_end_s"] == d["final"]["t_stop_s"]
assert sorted(d["final"]) == sorted(["t_stop_s", "x_stop_m", "x_target_m", "error_m", "positioned",
                                     "error_held_m", "t_left_band_s", "x_end_m", "t_end_s",
                                     "air_kg", "return_air_kg", "air_cycle_kg",
                                     "exhaust_cycle_kg"])
fin = d["final"]  # the full cycle: the return's air on top, drawn = exhausted (5e-4)
assert 0 < fin["air_kg"] < fin["air_cycle_kg"], fin
assert abs(fin["air_cycle_kg"] - fin["air_kg"] - fin["return_air_kg"]) <= 1e-12
assert abs(fin["air_cycle_kg"] - fin["exhaust_cycle_kg"]) <= 5e-4 * fin["air_cycle_kg"], fin
assert d["final"]["t_end_s"] >= d["final"]["t_stop_s"] + 0.5 - 1e-9  # the dwell (12 digits)
assert abs(d["final"]["x_stop_m"] - d["final"]["x_target_m"] - d["final"]["error_m"]) < 1e-9
assert sorted(d["solver"]) == sorted(["steps", "rhs_evals", "events"])
assert all(isinstance(v, int) and v > 0 for v in d["solver"].values())
EOF
  then ok "report JSON keys and stage order"; else fail "report JSON" "$T/r.json"; fi
else
  grep -q '"stages"' "$T/r.json" && grep -q '"final"' "$T/r.json" && grep -q '"solver"' "$T/r.json" \
    && ok "report JSON (grep only)" || fail "report JSON"
fi

# MAT by extension and by --format
"$BIN" run "$CFG" -q -o "$T/p.mat" 2>"$T/err" || fail "run -o .mat: exit $?"
"$BIN" run "$CFG" -q -o "$T/p.dat" --format mat 2>>"$T/err" || fail "run --format mat: exit $?"
for f in p.mat p.dat; do
  if [ "$(head -c 19 "$T/$f")" = "MATLAB 5.0 MAT-file" ]; then ok "$f is MAT v5"
  else fail "$f: not a MAT v5 file"; fi
done
# the CSV header documents every column with its unit (docs/results.md)
head -1 "$T/p.csv" | grep -q '^time_s,x_m,v_m_s,a_m_s2,p1_Pa,p2_Pa,p3_Pa,p4_Pa,p5_Pa,' ||
  fail "p.csv header: $(head -1 "$T/p.csv")"
for col in T1_K T2_K F_brake_N stage mode; do
  head -1 "$T/p.csv" | grep -q "$col" || fail "p.csv header lacks $col"
done

# the plot subcommand reads the CSV back: SVG, PDF and the same report
if "$BIN" plot "$T/p.csv" --plot "$T/q.svg" -q 2>"$T/err" && grep -q '<svg' "$T/q.svg"; then
  ok "plot CSV -> SVG"; else fail "plot -> SVG" "$T/err"; fi
if "$BIN" plot "$T/p.csv" --plot "$T/q.pdf" --report >"$T/out2" 2>"$T/err" &&
   [ "$(head -c 5 "$T/q.pdf")" = "%PDF-" ]; then ok "plot CSV -> PDF"
else fail "plot -> PDF" "$T/err"; fi
for s in acceleration steady deceleration positioning braking; do
  a=$(grep "^  $s " "$T/out" | awk '{print $2, $3}')
  b=$(grep "^  $s " "$T/out2" | awk '{print $2, $3}')
  [ -n "$a" ] && [ "$a" = "$b" ] || fail "plot --report: $s from the CSV ($b) differs from the run ($a)"
done
ok "plot --report matches run --report"

# ---- bad paths --------------------------------------------------------------------------------
# bad NAME STATUS ERE FILE_THAT_MUST_NOT_EXIST command...
bad() {
  name=$1; want=$2; pattern=$3; nofile=$4; shift 4
  refused "$name" "$want" "$pattern" "$@" || return
  if [ -n "$nofile" ] && [ -e "$nofile" ]; then fail "$name: $nofile was created"; return; fi
  ok "$name: $(cat "$ERR")"
}

bad plot_no_dir 1 "$T/nodir/x.png" "$T/nodir/x.png" "$BIN" run "$CFG" -q --plot "$T/nodir/x.png"
mkdir "$T/d.png"
bad plot_dir 1 "directory" "" "$BIN" run "$CFG" -q --plot "$T/d.png"
rmdir "$T/d.png"
bad plot_format 2 "x.jpg" "$T/x.jpg" "$BIN" run "$CFG" -q --plot "$T/x.jpg"
bad plot_size 2 "plot-size" "$T/s.png" "$BIN" run "$CFG" -q --plot "$T/s.png" --plot-size 10x10
bad mat_no_dir 1 "$T/nodir/x.mat" "$T/nodir/x.mat" "$BIN" run "$CFG" -q -o "$T/nodir/x.mat"
bad json_no_dir 1 "$T/nodir/r.json" "$T/nodir/r.json" "$BIN" run "$CFG" -q --report-json "$T/nodir/r.json"
bad format_bad 2 "csv[|]mat" "" "$BIN" run "$CFG" -q -o "$T/f.x" --format xls
bad format_no_o 2 "needs -o" "" "$BIN" run "$CFG" -q --format mat
bad two_outputs 1 "two outputs" "$T/same.png" "$BIN" run "$CFG" -q -o "$T/same.png" --plot "$T/same.png"
bad plot_missing_csv 1 "$T/none.csv" "$T/m.png" "$BIN" plot "$T/none.csv" --plot "$T/m.png"
bad plot_nothing 2 "nothing to do" "" "$BIN" plot "$T/p.csv"
printf 'time_s,x_m\n0,0\n0.1,zz\n' > "$T/bad.csv"
bad plot_bad_csv 1 "bad.csv:3:" "$T/b.png" "$BIN" plot "$T/bad.csv" --plot "$T/b.png"
if [ "$(id -u)" -ne 0 ]; then
  mkdir "$T/ro" && chmod 555 "$T/ro"
  bad plot_read_only 1 "$T/ro/x.png" "$T/ro/x.png" "$BIN" run "$CFG" -q --plot "$T/ro/x.png"
  chmod 755 "$T/ro"
fi

# an existing file survives a failed write
printf 'old' > "$T/keep.png"
bad plot_keeps_file 1 "bad.csv:3:" "" "$BIN" plot "$T/bad.csv" --plot "$T/keep.png"
[ "$(cat "$T/keep.png")" = "old" ] && ok "existing plot untouched" || fail "keep.png was changed"

# no temporary files anywhere
leftover=$(ls -A "$T" | grep '^\.' || true)
[ -z "$leftover" ] && ok "no temporary files left" || fail "temporary files left: $leftover"

# ---- params --example, help ---------------------------------------------------------------------
if "$BIN" params --example "$T/ex.json" >/dev/null && "$BIN" check "$T/ex.json" >/dev/null &&
   grep -q '"_bore": ' "$T/ex.json"; then ok "params --example FILE is accepted by check"
else fail "params --example"; fi
"$BIN" params --example > "$T/ex2.json" && cmp -s "$T/ex.json" "$T/ex2.json" ||
  fail "params --example: file and stdout differ"
# the example file runs the default cycle: same stop as an empty file
printf '{}' > "$T/empty.json"
a=$("$BIN" run "$T/empty.json" | grep 'stopped at')
b=$("$BIN" run "$T/ex.json" | grep 'stopped at')
[ -n "$a" ] && [ "$a" = "$b" ] && ok "example = defaults when run" || fail "example run: '$b' vs '$a'"

for c in run check params plot fit tune bench sweep; do
  if "$BIN" $c --help | grep -q '^  pneudrive '; then ok "$c --help has an example"
  else fail "$c --help: no example"; fi
done
for c in plot fit tune bench sweep; do
  "$BIN" --help | grep -q "^  $c " || fail "--help does not list $c"
done
"$BIN" run --help | grep -q 'units\|"40 mm"' || fail "run --help does not mention units"

# fit, tune and bench refuse an unwritable -o before their (long) work
for args in "fit $CFG --free valve.supply.d:5mm:7mm --targets $SRC/examples/paper_targets.json" \
            "tune $CFG --free control.x_slow:0.3:0.34" "bench $CFG --repeat 2"; do
  # shellcheck disable=SC2086
  if refused "${args%% *} unwritable" 1 'cannot write' "$BIN" $args -o "$T/no/such/dir/x.json"; then
    [ ! -s "$T/out" ] && ok "${args%% *}: unwritable -o refused first" ||
      fail "${args%% *} unwritable: stdout: $(cat "$T/out")"
  fi
done
finish
