#!/bin/sh
# CLI: one unit set, --units si|engineering, for every output (issue 27 item 2), read back as a
# third party would (python3's csv and json modules, converting by the units the files state):
#   - robust's and sweep's CSVs: each header names its column's unit ("gas.p_supply[bar]",
#     "x_stop_mm", "[bar gauge]" with a p_atm[bar] column), and the engineering file read back
#     to SI gives the SI file's values within the SI file's 10 printed digits (2e-9 relative);
#   - run --report-json: keys renamed (x_end_mm, p1_end_barg), a "units" block, values back to
#     the SI file's within the 12 printed digits;
#   - run -o FILE.mat in engineering units says so; tune's and sweep's summaries give the values
#     in mm (1000 times the SI summary's);
#   - optimal's JSON (--json, -o) and robust's --json: keys renamed by their unit (target_mm,
#     p1_max_afe_barg, error_mm), a "units" block, each value back to the SI file's within its
#     printed digits; optimal's table: F in mm, peak pressures in bar gauge;
#   - tune, fit and sweep --json: the free parameters, axes and targets by their stated units,
#     back to the SI JSON within 1e-9; report --with takes tune's JSON with its units;
#   - optimal --plot in a gauge set: Fig. 1's pressure panel in bar gauge;
#   - sim.units in the file (or --set) is the default of every command's --units, --units
#     overrides it; plot --units engineering draws the temperature axis in degC.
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

# run --report in a gauge engineering set: the five-stage table's pressures in bar gauge, said,
# each equal to the SI report JSON's less p_atm (0.98 bar) to the printed 3 decimals
GA="--set sim.pressure_reference=gauge --set gas.p_atm=0.98bar"
# shellcheck disable=SC2086
"$BIN" run "$CFG" -q $GA --report-json "$T/g.json" 2>"$ERR" &&
  "$BIN" run "$CFG" -q $GA --units engineering --report >"$T/g_rep.txt" 2>>"$ERR" &&
  "$PY" - "$T/g.json" "$T/g_rep.txt" <<'PYEOF' 2>>"$ERR" && ok "run --report: p1_end, p2_end in bar gauge (0.98 bar), stated, equal to the SI JSON's" || fail "run --report gauge" "$ERR"
import json, sys
si, txt = json.load(open(sys.argv[1])), open(sys.argv[2]).read().splitlines()
assert "[barg]" in txt[2] and "pressures bar gauge (relative to p_atm = 0.98 bar)" in txt[-1], txt
rows = {l.split()[0]: l.split() for l in txt[3:-1]}
n = 0
for st in si["stages"]:
    r = rows[st["name"]]
    for col, key in ((6, "p1_end_Pa"), (7, "p2_end_Pa")):
        assert abs(float(r[col]) * 1e5 + 0.98e5 - st[key]) <= 50.0 + 1e-6, (st["name"], key, r[col], st[key])
        n += 1
assert n == 10, n
PYEOF

# run -o FILE.mat in engineering units: the note says so (the file itself: test_mat)
"$BIN" run "$CFG" --units engineering -o "$T/e.mat" >"$OUT" 2>"$ERR" && grep -q 'MAT v5, engineering units' "$OUT" &&
  ok "run -o .mat --units engineering: said" || fail "run mat note" "$OUT"
# JSON read back as a user's script would: every key named by its unit ("_mm", "_bar", "_barg"
# relative to the "units" block's p_atm [bar]) converted to the SI key and value; an object with
# a "unit" (tune's and fit's free parameters, sweep's axes, robust's disturbances) by it, its
# sigma a width; fit's targets by their feature's suffix, the tolerance a width; sweep's best
# values by their axis' unit; anything else must be equal.
# usage: json_back SI.json ENG.json REL (REL: the printed digits' tolerance)
json_back() {
  "$PY" - "$1" "$2" "$3" <<'PYEOF'
import json, sys
si, en, rel = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), float(sys.argv[3])
u = en["units"]
assert si["units"]["set"] == "si" and u["set"] == "engineering", (si["units"], u)
assert u["length"] == "mm" and u["p_atm_unit"] == "bar", u
p_atm = u["p_atm"] * 1e5
sfx = [("_mm", "_m", 1e-3, 0.0), ("_barg", "_Pa", 1e5, p_atm), ("_bar", "_Pa", 1e5, 0.0)]
unit = {"mm": (1e-3, 0.0), "bar": (1e5, 0.0), "bar gauge": (1e5, p_atm)}
axis_unit = {x["key"]: x["unit"] for x in en.get("axes", [])}
n = 0
def by_unit(a, b, u, where, widths=("sigma",), zeros=("lo", "hi", "given", "value", "mean", "model")):
    scale, zero = unit.get(u, (1.0, 0.0))
    for k, v in b.items():
        if k in ("unit", "feature"): continue
        if k in zeros: back_num(a[k], v, scale, zero, where + "." + k)
        elif k in widths: back_num(a[k], v, scale, 0.0, where + "." + k)
        else: back(a[k], v, where + "." + k)
def back(a, b, where):
    global n
    if isinstance(b, dict) and "unit" in b and "key" in b:
        by_unit(a, b, b["unit"], where)
    elif isinstance(b, dict) and "feature" in b:  # fit's target: the feature renamed by its unit
        f, u = b["feature"], ""
        for e, s_, _, _ in sfx:
            if f.endswith(e): assert a["feature"] == f[: -len(e)] + s_, (a, b); u = {"_mm": "mm", "_bar": "bar", "_barg": "bar gauge"}[e]
        if not u: assert a["feature"] == f, (a, b)
        by_unit(a, b, u, where, widths=("tol",))
    elif isinstance(b, dict) and where.endswith(".best.values"):
        for k, v in b.items(): back_num(a[k], v, *unit.get(axis_unit[k], (1.0, 0.0)), where + "." + k)
    elif isinstance(b, dict):
        for k, v in b.items():
            if k == "units": continue
            sk, scale, zero = k, 1.0, 0.0
            for e, s, f, z in sfx:
                if k.endswith(e) or (e + "_per_") in k:
                    sk = k[: -len(e)] + s if k.endswith(e) else k.replace(e + "_per_", s + "_per_")
                    scale, zero = f, z
                    break
            assert sk in a, (where, k, sk)
            if scale != 1.0: back_num(a[sk], v, scale, zero, where + "." + k)
            else: back(a[sk], v, where + "." + k)
    elif isinstance(b, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)): back(x, y, "%s[%d]" % (where, i))
    elif isinstance(b, float) and isinstance(a, (int, float)) and not isinstance(a, bool):
        assert abs(a - b) <= rel * abs(a), (where, a, b)  # not converted: printed to more digits
    else:
        assert a == b, (where, a, b)
def back_num(a, b, scale, zero, where):
    global n
    if isinstance(b, dict):
        for k in b: back_num(a[k], b[k], scale, zero, where + "." + k)
        return
    if b is None:
        assert a is None, where; return
    if scale == 1.0 and zero == 0.0: n -= 1  # not converted: compared only
    v = b * scale + zero
    assert abs(v - a) <= rel * max(abs(a), abs(zero)) + 1e-300, (where, a, b, v)
    n += 1
back(si, en, "")
assert n > 0, "nothing converted"
print(n)
PYEOF
}

# optimal: --json and -o in engineering units, and the table's positions in mm (9 printed digits)
OPT=$SRC/examples/afe.json
"$BIN" optimal "$OPT" --json >"$T/o_si.json" 2>"$ERR" || fail "optimal --json si" "$ERR"
"$BIN" optimal "$OPT" -q --units engineering -o "$T/o_en.json" 2>"$ERR" || fail "optimal -o eng" "$ERR"
grep -q '"target_mm": 363,' "$T/o_en.json" && grep -q '"sensitivity_mm_per_percent"' "$T/o_en.json" &&
  ! grep -o '"[a-z_0-9]*_m"\|"[a-z_0-9]*_Pa"' "$T/o_en.json" | grep -vq '_per_m"' &&
  ok "optimal -o --units engineering: target_mm, no key in m or Pa (but the rates per m)" ||
  fail "optimal engineering keys" "$T/o_en.json"
n=$(json_back "$T/o_si.json" "$T/o_en.json" 1e-8 2>"$ERR") &&
  ok "optimal: the engineering JSON reads back to the SI one ($n values within 1e-8)" || fail "optimal: read back" "$ERR"
# gauge: the peak pressures in bar gauge (p1_max_afe_barg) relative to the block's p_atm
G="--set sim.pressure_reference=gauge --set gas.p_atm=0.98bar"
# shellcheck disable=SC2086
"$BIN" optimal "$OPT" $G --json >"$T/og_si.json" 2>"$ERR" || fail "optimal gauge si" "$ERR"
# shellcheck disable=SC2086
PNEUDRIVE_PLOT_LABELS="$T/og.tsv" "$BIN" optimal "$OPT" $G --units engineering --plot "$T/og.png" >"$T/og_en.out" 2>"$ERR" ||
  fail "optimal gauge table" "$ERR"
grep -q 'pressure \[bar, gauge\]' "$T/og.tsv" && ok "optimal --plot: Fig. 1's pressure panel in bar gauge" ||
  fail "optimal --plot: no gauge pressure axis" "$T/og.tsv"
# shellcheck disable=SC2086
"$BIN" optimal "$OPT" $G --units engineering --json >"$T/og_en.json" 2>"$ERR" || fail "optimal gauge json" "$ERR"
grep -q '"p1_max_afe_barg"' "$T/og_en.json" && grep -q '"pressure": "bar gauge"' "$T/og_en.json" &&
  n=$(json_back "$T/og_si.json" "$T/og_en.json" 1e-8 2>"$ERR") &&
  ok "optimal: gauge pressures p1_max_afe_barg read back to SI with p_atm 0.98 bar ($n)" ||
  fail "optimal gauge: read back" "$ERR"
# the table: the switch F in mm and the peak pressure in bar gauge, against the SI JSON
"$PY" - "$T/og_si.json" "$T/og_en.out" <<'PYEOF' 2>"$ERR" &&
import json, re, sys
si, out = json.load(open(sys.argv[1])), open(sys.argv[2]).read()
assert "target 363.0 mm" in out and "units engineering (mm, bar gauge" in out, out
f = float(re.search(r"F at ([0-9.]+) mm", out).group(1))
assert abs(f * 1e-3 - si["x_switch_m"]) <= 0.5e-4, (f, si["x_switch_m"])
p1 = float(re.search(r"peak p1 \[bar gauge\] +([0-9.]+)", out).group(1))
assert abs(p1 * 1e5 + 0.98e5 - si["p1_max_afe_Pa"]) <= 0.5e2, (p1, si["p1_max_afe_Pa"])
PYEOF
  ok "optimal's table: F in mm, peak p1 in bar gauge (to their printed digits)" || fail "optimal table" "$ERR"

# robust --json: accuracy_mm, the error statistics in mm, the disturbances and the worst
# samples' parameters in the disturbances' stated units
# shellcheck disable=SC2086
"$BIN" robust "$CFG" $D --samples 16 --jobs 1 -q --json >"$T/r_si.json" 2>"$ERR" || fail "robust json" "$ERR"
# shellcheck disable=SC2086
"$BIN" robust "$CFG" $D --samples 16 --jobs 1 -q --json --units engineering >"$T/r_en.json" 2>"$ERR" ||
  fail "robust json eng" "$ERR"
"$PY" - "$T/r_si.json" "$T/r_en.json" <<'PYEOF' 2>"$ERR" && ok "robust --json: mm and bar, stated, read back to SI (10 digits)" || fail "robust json read back" "$ERR"
import json, sys
si, en = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
to_si = {"mm": 1e-3, "bar": 1e5, "kg": 1.0}
close = lambda a, b: abs(a - b) <= 1e-9 * abs(a) + 1e-300
assert en["units"]["length"] == "mm" and close(si["accuracy_m"], en["accuracy_mm"] * 1e-3)
units = {}
for a, b in zip(si["disturbances"], en["disturbances"]):
    units[b["key"]] = b["unit"]
    for k in ("lo", "hi"): assert close(a[k], b[k] * to_si[b["unit"]]), (a, b)
assert units == {"carriage.mass": "kg", "gas.p_supply": "bar"}, units
for k in ("mean", "sigma", "p5", "p50", "p95", "worst"):
    assert close(si["statistics"]["error_m"][k], en["statistics"]["error_mm"][k] * 1e-3), k
assert si["statistics"]["t_stop_s"] == en["statistics"]["t_stop_s"]
for a, b in zip(si["worst"], en["worst"]):
    assert close(a["error_m"], b["error_mm"] * 1e-3)
    for k, v in b["parameters"].items(): assert close(a["parameters"][k], v * to_si[units[k]]), k
PYEOF

# tune --json, fit --json, sweep --json: the same read back (their SI numbers have 10 digits)
TJ="tune $CFG --set control.x_close=363mm --free control.x_slow:250mm:355mm --free gas.p_supply:5bar:7bar --starts 1 --max-evals 20 --json"
FJ="fit $CFG --targets $SRC/examples/paper_targets.json --free valve.supply.d:4mm:9mm --starts 1 --max-evals 10 --json"
SJ="sweep $CFG $V --vary gas.p_supply:5.5bar:6.5bar:2 --accuracy 7mm --jobs 1 --json"
for c in tune fit sweep; do
  eval "cmd=\$$(echo "$c" | tr a-z A-Z | cut -c1)J"
  # shellcheck disable=SC2154,SC2086
  if "$BIN" $cmd >"$T/${c}_si.json" 2>"$ERR" && "$BIN" $cmd --units engineering >"$T/${c}_en.json" 2>>"$ERR" &&
    n=$(json_back "$T/${c}_si.json" "$T/${c}_en.json" 1e-9 2>"$ERR"); then
    ok "$c --json --units engineering: read back to the SI JSON ($n values converted, 1e-9)"
  else
    fail "$c --json: read back" "$ERR"
  fi
done
grep -q '"unit": "bar", "lo": 5, "hi": 7,' "$T/tune_en.json" && grep -q '"feature": "acceleration.p1_end_bar"' "$T/fit_en.json" &&
  grep -q '"error_lo_mm"' "$T/sweep_en.json" && ok "tune, fit, sweep --json: bar, mm and the renamed features stated" ||
  fail "tune/fit/sweep JSON units" "$T/fit_en.json"
# the design report takes tune's JSON as a study (issue 27 item 5's --with tune), its units kept
"$BIN" report "$CFG" --with "$T/tune_en.json" -o "$T/r.html" >"$OUT" 2>"$ERR" &&
  grep -q 'free\[0\]\.unit</td><td>mm<' "$T/r.html" && grep -q 'units\.length</td><td>mm<' "$T/r.html" &&
  ok "report --with tune --json: the tuned parameters' rows in mm" || fail "report --with tune" "$ERR"

# sim.units: the file's unit set is the default of --units, and --units overrides it
sed 's/^{/{"sim": {"units": "engineering"},/' "$CFG" >"$T/su.json"
"$BIN" run "$CFG" -q -o "$T/si_ref.csv" 2>"$ERR" || fail "run si" "$ERR"
"$BIN" run "$T/su.json" -q -o "$T/su.csv" 2>"$ERR" && head -1 "$T/su.csv" | grep -q '^time_s,x_mm,' &&
  "$BIN" run "$T/su.json" -q --units si -o "$T/su2.csv" 2>"$ERR" && cmp -s "$T/su2.csv" "$T/si_ref.csv" &&
  ok "sim.units = engineering in the file: run -o in mm; --units si overrides it (the SI file byte for byte)" ||
  fail "sim.units" "$ERR"
"$BIN" optimal "$OPT" --set sim.units=engineering --json 2>"$ERR" | grep -q '"set": "engineering"' &&
  "$BIN" sweep "$CFG" $V --jobs 1 -q --set sim.units=engineering -o "$T/su_s.csv" 2>"$ERR" &&
  head -1 "$T/su_s.csv" | grep -q '^control.x_slow\[mm\],' &&
  ok "sim.units = engineering: optimal's JSON and sweep's CSV follow it" || fail "sim.units: optimal/sweep" "$ERR"

# plot --units engineering: Fig. 6's temperature axis in degC (the labels the figure drew)
"$BIN" run "$CFG" -q --units engineering -o "$T/eng.csv" 2>"$ERR" || fail "run eng csv" "$ERR"
PNEUDRIVE_PLOT_LABELS="$T/lab_en.txt" "$BIN" plot "$T/eng.csv" --units engineering --plot "$T/p_en.svg" -q 2>"$ERR" &&
  PNEUDRIVE_PLOT_LABELS="$T/lab_si.txt" "$BIN" plot "$T/eng.csv" --plot "$T/p_si.svg" -q 2>>"$ERR" &&
  grep -q 'temperature.*°C\|temperature.*degC' "$T/lab_en.txt" && ! grep -q 'temperature.*°C\|temperature.*degC' "$T/lab_si.txt" &&
  grep -q 'temperature.*\[K\]' "$T/lab_si.txt" &&
  ok "plot --units engineering: the temperature axis in degC (K without it)" || fail "plot --units" "$T/lab_en.txt"

# a wrong set is a usage error naming the choices, for each command
for c in "run $CFG" "robust $CFG --disturb carriage.mass:4kg:9kg" "sweep $CFG $V" "tune $CFG --free control.x_slow:250mm:355mm" "optimal $OPT" "fit $CFG --targets $SRC/examples/paper_targets.json --free carriage.F_coulomb:0:40" "plot $T/eng.csv --plot $T/x.png"; do
  # shellcheck disable=SC2086
  "$BIN" $c --units imperial >"$OUT" 2>"$ERR"
  rc=$?
  [ $rc -eq 2 ] && grep -q 'si|engineering' "$ERR" && ok "${c%% *} --units imperial: usage error" ||
    fail "${c%% *} --units imperial: status $rc" "$ERR"
done
finish
