#!/bin/sh
# CLI: pneudrive robust on the reference drive over the issue's disturbances (mass 4-9 kg,
# supply 5.4-6.6 bar abs, external force 0-60 N): one CSV row per sample with the disturbances'
# values inside their ranges, the same CSV for 1 and 2 threads, the JSON summary with the
# statistics of the cycle time and the error (p5 <= p50 <= p95 <= worst, the fraction within
# ±DL equal to the CSV's count), the mass ranked first for the error, a plot; the designs' sizes
# (grid k^d, corners 2^d); a disturbance without effect gives σ = 0.
# usage: sh robust.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
CFG=$SRC/examples/paper.json
PY=$(command -v /usr/bin/python3 || command -v python3)
D="--disturb carriage.mass:4kg:9kg --disturb gas.p_supply:5.4bar:6.6bar --disturb carriage.F_ext:0N:60N"

# shellcheck disable=SC2086
"$BIN" robust "$CFG" $D --samples 64 --jobs 1 -q -o "$T/j1.csv" 2>"$T/err" || fail "jobs 1: $(cat "$T/err")"
# shellcheck disable=SC2086
"$BIN" robust "$CFG" $D --samples 64 --jobs 2 --json -o "$T/j2.csv" --plot "$T/r.png" >"$T/j.json" 2>"$T/err" ||
  fail "jobs 2: $(cat "$T/err")"
cmp -s "$T/j1.csv" "$T/j2.csv" && ok "same CSV on 1 and 2 threads" || fail "CSV differs between 1 and 2 threads"
[ "$(wc -l < "$T/j1.csv")" -eq 65 ] && ok "one row per sample" || fail "rows: $(wc -l < "$T/j1.csv")"
[ "$(head -1 "$T/j1.csv")" = "sample,carriage.mass[kg],gas.p_supply[Pa],carriage.F_ext[N],status,stopped,within,t_B_s,t_D_s,t_stop_s,x_stop_m,error_m,steps,message" ] &&
  ok "header" || fail "header: $(head -1 "$T/j1.csv")"
awk -F, 'NR > 1 && !($2 >= 4 && $2 <= 9 && $3 >= 540000 && $3 <= 660000 && $4 >= 0 && $4 <= 60) { bad = 1 }
  END { exit bad }' "$T/j1.csv" && ok "samples inside the ranges" || fail "a sample outside its range"
[ -s "$T/r.png" ] && ok "plot written" || fail "no plot"
"$PY" - "$T/j.json" "$T/j1.csv" <<'PYEOF' && ok "JSON statistics consistent with the CSV" || fail "JSON"
import csv, json, sys
j = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
st = j["statistics"]
for k in ("t_stop_s", "error_m"):
    s = st[k]
    assert s["n"] == 64, s
    assert s["p5"] <= s["p50"] <= s["p95"], s
t = sorted(float(r["t_stop_s"]) for r in rows if r["stopped"] == "1")
assert abs(st["t_stop_s"]["worst"] - t[-1]) <= 1e-9 * t[-1], (st["t_stop_s"], t[-1])
# type-7 p50 of 64 values: the mean of the 32nd and 33rd
assert abs(st["t_stop_s"]["p50"] - 0.5 * (t[31] + t[32])) <= 1e-9, st["t_stop_s"]["p50"]
within = sum(r["within"] == "1" for r in rows)
assert j["within"] == within and abs(j["fraction_within"] - within / 64) < 1e-12, (j["within"], within)
assert j["sensitivity"]["ranking"][0]["key"] == "carriage.mass", j["sensitivity"]
assert len(j["worst"]) == 5
e = max(abs(float(r["error_m"])) for r in rows)
assert abs(abs(j["worst"][0]["error_m"]) - e) <= 1e-12, (j["worst"][0], e)
PYEOF

"$BIN" robust "$CFG" --disturb carriage.mass:4kg:9kg --disturb carriage.F_ext:0N:60N --method grid --samples 20 -q -o "$T/g.csv" ||
  fail "grid"
[ "$(wc -l < "$T/g.csv")" -eq 17 ] && ok "grid: floor(sqrt(20))^2 = 16 samples" || fail "grid rows: $(wc -l < "$T/g.csv")"
# shellcheck disable=SC2086
"$BIN" robust "$CFG" $D --method corners -q -o "$T/c.csv" || fail "corners"
[ "$(wc -l < "$T/c.csv")" -eq 9 ] && ok "corners: 8 samples" || fail "corners rows: $(wc -l < "$T/c.csv")"
cut -d, -f2 "$T/c.csv" | sed 1d | sort -u | tr '\n' ' ' | grep -qx '4 9 ' && ok "corners at the bounds" ||
  fail "corner masses: $(cut -d, -f2 "$T/c.csv" | sed 1d | sort -u | tr '\n' ' ')"
# a disturbance that does not act at the program level: σ 0, every quantile the same
"$BIN" robust "$CFG" --disturb control.dp_slow:0.5bar:1.5bar --samples 8 --json >"$T/n.json" || fail "no effect"
"$PY" -c "
import json, sys
s = json.load(open('$T/n.json'))['statistics']['t_stop_s']
sys.exit(not (s['sigma'] == 0 and s['p5'] == s['p50'] == s['p95'] == s['worst']))" &&
  ok "no effect: sigma 0" || fail "no effect: $(cat "$T/n.json")"

# the progress line: on a terminal only (script(1) gives one), never with -q or into a file
"$BIN" robust "$CFG" --disturb carriage.mass:4kg:9kg --samples 20 >"$T/o" 2>"$T/e" &&
  [ ! -s "$T/e" ] && ok "no progress line into a file" || fail "stderr not empty: $(cat "$T/e")"
if command -v script >/dev/null 2>&1; then
  script -qc "'$BIN' robust '$CFG' --disturb carriage.mass:4kg:9kg --samples 20 >/dev/null" /dev/null >"$T/tty" 2>&1
  grep -q 'robust: samples 20/20, [0-9]*/s' "$T/tty" && ok "progress line on a terminal" ||
    fail "no progress line on a terminal: $(od -c "$T/tty" | head -3)"
  script -qc "'$BIN' robust '$CFG' --disturb carriage.mass:4kg:9kg --samples 20 -q" /dev/null >"$T/tty" 2>&1
  [ ! -s "$T/tty" ] && ok "-q: quiet on a terminal" || fail "-q printed: $(head -c 200 "$T/tty")"
fi

finish
