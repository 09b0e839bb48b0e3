#!/bin/sh
# CLI: one unit set, --units si|engineering, for every output (issue 27 item 2), read back as a
# third party would (python3's csv and json modules, converting by the units the files state):
#   - robust's and sweep's CSVs: each header names its column's unit ("gas.p_supply[bar]",
#     "x_stop_mm", "[bar gauge]" with a p_atm[bar] column), and the engineering file read back
#     to SI gives the SI file's values within the SI file's 10 printed digits (2e-9 relative);
#   - run --report-json: keys renamed (x_end_mm, p1_end_barg), a "units" block, values back to
#     the SI file's within the 12 printed digits;
#   - run -o FILE.mat in engineering units says so; tune's and sweep's summaries give the values
#     in mm (1000 times the SI summary's).
# usage: sh units_out.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
CFG=$SRC/examples/paper.json
PY=$(command -v /usr/bin/python3 || command -v python3)

# read_back SI.csv ENG.csv: every column of ENG converted to SI by its header's unit equals SI's
read_back() {
  "$PY" - "$1" "$2" <<'PYEOF'
import csv, re, sys
si = list(csv.reader(open(sys.argv[1])))
en = list(csv.reader(open(sys.argv[2])))
to_si = {"mm": 1e-3, "bar": 1e5, "bar gauge": 1e5}
def parse(h):  # name and unit of a header cell: "key[unit]" or "name_unit"
    m = re.match(r"^(.*)\[(.*)\]$", h)
    if m: return m.group(1), m.group(2)
    for suf, u in (("_mm", "mm"), ("_m", "m"), ("_s", "s")):
        if h.endswith(suf): return h[: -len(suf)], u
    return h, ""
hs = [parse(h) for h in si[0]]
he = [parse(h) for h in en[0]]
names_si = [n for n, _ in hs]
patm = [i for i, (n, u) in enumerate(he) if n == "p_atm"]
converted = 0
for k, (n, u) in enumerate(he):
    if n == "p_atm": continue
    j = names_si.index(n)  # the same quantity in the SI file
    for rs, re_ in zip(si[1:], en[1:]):
        a, b = rs[j], re_[k]
        if a == "" or b == "" or not re.match(r"^[-+0-9.eE]+$", a):
            assert a == b, (n, a, b); continue
        v = float(b) * to_si.get(u, 1.0)
        if u == "bar gauge": v += float(re_[patm[0]]) * 1e5
        if u in to_si: converted += 1
        assert abs(v - float(a)) <= 2e-9 * abs(float(a)) + 1e-15, (n, u, a, b, v)
assert converted > 0, "nothing converted"
print(converted)
PYEOF
}

D="--disturb carriage.mass:4kg:9kg --disturb gas.p_supply:5.4bar:6.6bar"
# shellcheck disable=SC2086
"$BIN" robust "$CFG" $D --samples 16 --jobs 1 -q -o "$T/r_si.csv" 2>"$ERR" || fail "robust si" "$ERR"
# shellcheck disable=SC2086
"$BIN" robust "$CFG" $D --samples 16 --jobs 1 -q --units engineering -o "$T/r_en.csv" 2>"$ERR" ||
  fail "robust engineering" "$ERR"
[ "$(head -1 "$T/r_en.csv")" = "sample,carriage.mass[kg],gas.p_supply[bar],status,stopped,within,t_B_s,t_D_s,t_stop_s,x_stop_mm,error_mm,steps,message" ] &&
  ok "robust: the engineering header names bar and mm" || fail "robust header: $(head -1 "$T/r_en.csv")"
n=$(read_back "$T/r_si.csv" "$T/r_en.csv" 2>"$ERR") && ok "robust: the engineering CSV reads back to the SI one ($n values converted)" ||
  fail "robust: read back" "$ERR"
# gauge: the supply in bar gauge, its reference in a column
# shellcheck disable=SC2086
"$BIN" robust "$CFG" $D --set sim.pressure_reference=gauge --set gas.p_atm=0.98bar --samples 16 \
  --jobs 1 -q -o "$T/g_si.csv" 2>"$ERR" || fail "robust gauge si" "$ERR"
# shellcheck disable=SC2086
"$BIN" robust "$CFG" $D --set sim.pressure_reference=gauge --set gas.p_atm=0.98bar --samples 16 \
  --jobs 1 -q --units engineering -o "$T/g_en.csv" 2>"$ERR" || fail "robust gauge" "$ERR"
head -1 "$T/g_en.csv" | grep -q '^sample,carriage.mass\[kg\],gas.p_supply\[bar gauge\],p_atm\[bar\],' &&
  sed -n 2p "$T/g_en.csv" | cut -d, -f4 | grep -qx '0.98' &&
  ok "robust: gauge pressures say so, p_atm 0.98 bar beside them" || fail "robust gauge header" "$T/g_en.csv"
n=$(read_back "$T/g_si.csv" "$T/g_en.csv" 2>"$ERR") && ok "robust: the gauge CSV reads back to the SI one ($n)" ||
  fail "robust gauge: read back" "$ERR"

# sweep: the CSV and the summary
V="--vary control.x_slow:280mm:340mm:4"
# shellcheck disable=SC2086
"$BIN" sweep "$CFG" $V --jobs 1 -o "$T/s_si.csv" >"$T/s_si.out" 2>"$ERR" || fail "sweep si" "$ERR"
# shellcheck disable=SC2086
"$BIN" sweep "$CFG" $V --jobs 1 --units engineering -o "$T/s_en.csv" >"$T/s_en.out" 2>"$ERR" ||
  fail "sweep engineering" "$ERR"
head -1 "$T/s_en.csv" | grep -q '^control.x_slow\[mm\],status,stopped,t_B_s,t_D_s,t_stop_s,x_stop_mm,error_mm,' &&
  ok "sweep: the engineering header names mm" || fail "sweep header: $(head -1 "$T/s_en.csv")"
n=$(read_back "$T/s_si.csv" "$T/s_en.csv" 2>"$ERR") && ok "sweep: the engineering CSV reads back to the SI one ($n)" ||
  fail "sweep: read back" "$ERR"
a=$(sed -n 's/.*at control.x_slow = \([0-9.e+-]*\) m$/\1/p' "$T/s_si.out")
b=$(sed -n 's/.*at control.x_slow = \([0-9.e+-]*\) mm$/\1/p' "$T/s_en.out")
[ -n "$a" ] && [ -n "$b" ] && awk -v a="$a" -v b="$b" 'BEGIN { d = b / 1e3 - a; exit !(d < 1e-9 && d > -1e-9) }' &&
  ok "sweep: the summary's best point in mm ($b mm = $a m)" || fail "sweep summary: '$a' m, '$b' mm" "$T/s_en.out"

# tune's summary: the tuned value in mm, 1000 times the SI one
TUNE="tune $CFG --set control.x_close=363mm --free control.x_slow:250mm:355mm --starts 1 --max-evals 20"
# shellcheck disable=SC2086
"$BIN" $TUNE >"$T/t_si.out" 2>"$ERR" || fail "tune si" "$ERR"
# shellcheck disable=SC2086
"$BIN" $TUNE --units engineering >"$T/t_en.out" 2>"$ERR" || fail "tune engineering" "$ERR"
a=$(sed -n 's/^  control.x_slow  *[0-9.]* ->  *\([0-9.]*\) m$/\1/p' "$T/t_si.out")
b=$(sed -n 's/^  control.x_slow  *[0-9.]* ->  *\([0-9.]*\) mm$/\1/p' "$T/t_en.out")
[ -n "$a" ] && [ -n "$b" ] && awk -v a="$a" -v b="$b" 'BEGIN { d = b / 1e3 - a; exit !(d < 1e-6 && d > -1e-6) }' &&
  ok "tune: the tuned x_slow in mm ($b mm = $a m, 6 digits)" || fail "tune summary: '$a' m, '$b' mm" "$T/t_en.out"

# run --report-json: renamed keys, a units block, values back to SI
"$BIN" run "$CFG" -q --report-json "$T/si.json" 2>"$ERR" || fail "run si json" "$ERR"
"$BIN" run "$CFG" -q --units engineering --report-json "$T/en.json" 2>"$ERR" || fail "run eng json" "$ERR"
"$PY" - "$T/si.json" "$T/en.json" <<'PYEOF' 2>"$ERR" && ok "run --report-json: x_end_mm, p1_end_bar and the units block read back to SI" || fail "report JSON" "$ERR"
import json, sys
si, en = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert si["units"]["set"] == "si" and si["units"]["length"] == "m", si["units"]
u = en["units"]
assert u["set"] == "engineering" and u["length"] == "mm" and u["pressure"] == "bar", u
assert u["pressure_reference"] == "absolute" and abs(u["p_atm"] - 1.01325) < 1e-12, u
for a, b in zip(si["stages"], en["stages"]):
    assert "x_end_m" not in b and "p1_end_Pa" not in b
    assert abs(b["x_end_mm"] * 1e-3 - a["x_end_m"]) <= 1e-11 * abs(a["x_end_m"])
    assert abs(b["p1_end_bar"] * 1e5 - a["p1_end_Pa"]) <= 1e-11 * a["p1_end_Pa"]
    assert b["t_end_s"] == a["t_end_s"]
assert abs(en["final"]["x_stop_mm"] * 1e-3 - si["final"]["x_stop_m"]) <= 1e-11 * si["final"]["x_stop_m"]
PYEOF

# run -o FILE.mat in engineering units: the note says so (the file itself: test_mat)
"$BIN" run "$CFG" --units engineering -o "$T/e.mat" >"$OUT" 2>"$ERR" && grep -q 'MAT v5, engineering units' "$OUT" &&
  ok "run -o .mat --units engineering: said" || fail "run mat note" "$OUT"
# a wrong set is a usage error naming the choices, for each command
for c in "run $CFG" "robust $CFG --disturb carriage.mass:4kg:9kg" "sweep $CFG $V" "tune $CFG --free control.x_slow:250mm:355mm"; do
  # shellcheck disable=SC2086
  "$BIN" $c --units imperial >"$OUT" 2>"$ERR"
  rc=$?
  [ $rc -eq 2 ] && grep -q 'si|engineering' "$ERR" && ok "${c%% *} --units imperial: usage error" ||
    fail "${c%% *} --units imperial: status $rc" "$ERR"
done
finish
