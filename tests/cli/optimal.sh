#!/bin/sh
# CLI: pneudrive optimal on examples/afe.json: the JSON names both trajectories with the keys of
# issue 12, AFE with one switch rests inside the accuracy, the air used is positive and its
# litres ANR are kg / 1.185 kg/m³; -o writes the same JSON. Bad input (a target outside the
# stroke, an accuracy <= 0, a drive too weak for its target) is one line on stderr, exit 1, no
# output file, and an existing one stays as it was.
# usage: sh optimal.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
CFG=$SRC/examples/afe.json

"$BIN" optimal "$CFG" --json -o "$T/opt.json" >"$T/out" 2>"$T/err" ||
  fail "optimal: exit $?: $(cat "$T/err")"
cmp -s "$T/out" "$T/opt.json" && ok "-o writes what --json prints" || fail "-o differs from --json"
python3 - "$T/out" <<'PY' && ok "keys and values" || fail "keys and values"
import json, sys
j = json.load(open(sys.argv[1]))
for k in ("t_afe_s", "t_abcde_s", "x_switch_m", "t_switch_s", "error_afe_m", "error_abcde_m",
          "air_afe_kg", "air_abcde_kg", "switches"):
    assert k in j and j[k] is not None, k
assert j["switches"] == 1
assert j["feasible_afe"] and abs(j["error_afe_m"]) <= j["accuracy_m"], j["error_afe_m"]
assert j["feasible_abcde"] and abs(j["error_abcde_m"]) <= j["accuracy_m"]
assert 0 < j["t_switch_s"] < j["t_afe_s"] and 0 < j["x_switch_m"] < j["target_m"]
for t in ("afe", "abcde"):
    kg, nl = j["air_%s_kg" % t], j["air_%s_nl" % t]
    # a 40 mm bore, 0.4 m stroke cylinder holds 0.5 l; at 6 bar ~3 g: between 0.5 and 10 g
    assert 5e-4 < kg < 1e-2, kg
    assert abs(nl - 1e3 * kg / 1.185) <= 1e-6 * nl, (nl, kg)
    assert set(j["sensitivity_m_per_percent"][t]) == {"mass", "p_supply", "friction", "F_ext"}
PY

# Fig. 1: --plot writes a PNG beside the JSON (both outputs of one transaction); plot --phase
# draws saved traces; --phase without --plot is a usage error
"$BIN" optimal "$CFG" -q -o "$T/o1.json" --plot "$T/fig1.png" 2>"$T/err" &&
  png_size "$T/fig1.png" > /dev/null &&
  [ -s "$T/o1.json" ] && ok "optimal --plot writes Fig. 1" || fail "optimal --plot: $(cat "$T/err")"
"$BIN" run "$CFG" -q -o "$T/afe.csv" && "$BIN" run "$SRC/examples/paper.json" -q -o "$T/paper.csv" &&
  "$BIN" plot "$T/paper.csv" --with "$T/afe.csv" --phase --target 363mm --accuracy 0.5mm \
    --plot "$T/phase.svg" -q 2>"$T/err" && grep -q '</svg>' "$T/phase.svg" &&
  ok "plot --phase of saved traces" || fail "plot --phase: $(cat "$T/err")"
refused "plot --phase without --plot" 2 '' "$BIN" plot "$T/afe.csv" --phase &&
  ok "plot --phase without --plot: usage error"
rm -f "$T/o2.json"
if refused "optimal --plot FILE.gif" 2 '' "$BIN" optimal "$CFG" -o "$T/o2.json" --plot "$T/fig.gif"; then
  [ ! -e "$T/o2.json" ] && ok "optimal --plot FILE.gif: usage error, no JSON" || fail "optimal --plot gif: o2.json written"
fi

# bench --optimal: the ratios of one optimal run to one cycle, measured in one process (the
# values are not checked here: speed is make bench's, docs/performance.md)
"$BIN" bench --optimal --repeat 2 --solver bdf --json "$CFG" >"$T/bench.json" 2>"$T/err" &&
  python3 - "$T/bench.json" <<'PY' && ok "bench --optimal reports the ratios" || fail "bench --optimal: $(cat "$T/err")"
import json, sys
r = json.load(open(sys.argv[1]))["runs"][0]
for k in ("optimal_search_us", "optimal_afe_us", "optimal_us"):
    assert r[k] > 0, k
    ratio = r[k.replace("_us", "_ratio")]
    assert abs(ratio - r[k] / r["us_per_cycle_median"]) <= 1e-6 * ratio, k
PY

# --method direct (issue 25 item 3): t_ocp_s beside the one-switch and multi-switch times, started
# from the fastest of the 2-, 3- and 4-switch commands (t_multi_tried_s) and no slower than any, its cycles counted in the JSON: at most 2,000 for the
# whole call on the reference drive; the costate's gradient within 2 % of central differences
# and its switching function of the minimum principle's sign where the spool moves; --plot writes
# Fig. 1 and beside it FIG_sigma.png, the switching function; an unknown method is a usage error
"$BIN" optimal "$CFG" --method direct --json -q --plot "$T/direct.png" >"$T/direct.json" 2>"$T/err" &&
  [ -s "$T/direct.png" ] && [ -s "$T/direct_sigma.png" ] &&
  python3 - "$T/direct.json" <<'PY' && ok "optimal --method direct" || fail "optimal --method direct: $(cat "$T/err")"
import json, sys
j = json.load(open(sys.argv[1]))
d = j["direct"]
tried = {int(n): t for n, t in j["t_multi_tried_s"].items() if t is not None}
assert len(tried) >= 2 and j["switches"] == min(tried, key=tried.get), (j["switches"], tried)
assert j["t_multi_s"] == tried[j["switches"]] and all(j["t_ocp_s"] <= t for t in tried.values())
assert j["feasible_ocp"] and abs(j["error_held_ocp_m"]) <= j["accuracy_m"]
assert j["t_ocp_s"] <= j["t_multi_s"] < j["t_afe_s"], (j["t_ocp_s"], j["t_multi_s"])
assert len(d["rate"]) == d["n"] and all(-1 <= s <= 1 for s in d["rate"])
assert abs(d["t_brake_s"] - d["t0_s"] - d["t_grid_s"]) <= 1e-9
assert d["cycles"] == sum(l["cycles"] for l in d["levels"]) + d["cycles_second_start"] + d["cycles_check"]
assert j["cycles"] >= j["evals_afe"] + j["evals_multi"] + j["evals_abcde"] + d["cycles"]
assert j["cycles"] <= 2000, j["cycles"]
assert d["gradient_costate_rel_error"] <= 0.02, d["gradient_costate_rel_error"]
assert len(d["sigma"]) == len(d["sigma_t_s"]) == len(d["sigma_rate"]) > 10
assert d["sigma_violate"] == 0 and d["sigma_agree"] > 0, (d["sigma_agree"], d["sigma_violate"])
PY
refused "optimal --method foo" 2 '' "$BIN" optimal "$CFG" --method foo && ok "--method foo: usage error"

# bad input: one line, exit 1, no output file; an existing one is kept
bad() {
  name=$1
  shift
  rm -f "$T/o.json"
  refused "$name" 1 '' "$BIN" optimal "$CFG" -o "$T/o.json" "$@" || return
  [ -e "$T/o.json" ] && { fail "$name: o.json was written"; return; }
  printf 'precious\n' > "$T/o.json"
  "$BIN" optimal "$CFG" -o "$T/o.json" "$@" >/dev/null 2>&1
  [ "$(cat "$T/o.json")" = precious ] || { fail "$name: an existing o.json was changed"; return; }
  ok "$name: $(cat "$T/err")"
}
# --valve-delays: the cycle time of each scheme at each delay, in JSON and a plot; each time a
# positioned cycle; a bad list is a usage error (exit 2) naming the option
"$BIN" optimal "$CFG" --valve-delays 0,10 -q -o "$T/d.json" --plot "$T/d.png" 2>"$T/err" &&
  png_size "$T/d.png" > /dev/null || fail "optimal --valve-delays: $(cat "$T/err")"
python3 - "$T/d.json" <<'PY' && ok "--valve-delays JSON" || fail "--valve-delays JSON"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["valve_delay_s"] == [0, 0.01], j["valve_delay_s"]
for k in ("t_abcde_solenoid_s", "t_abcde_stepper_s", "t_afe_s"):
    assert len(j[k]) == 2 and all(0.3 < t < 1 for t in j[k]), (k, j[k])
assert "t_multi_s" not in j
# the solenoid's start delay is not recovered: 10 ms later (the tuner within 1 ms)
d = j["t_abcde_solenoid_s"][1] - j["t_abcde_solenoid_s"][0]
assert abs(d - 0.01) < 1e-3, d
PY
for l in "0:20" "5,x" "0:200:5" "-1"; do
  refused "--valve-delays $l" 2 valve-delays "$BIN" optimal "$CFG" --valve-delays "$l" &&
    ok "--valve-delays $l refused"
done

bad "target outside the stroke" --target 500mm
bad "accuracy zero" --accuracy 0mm
bad "drive too weak" --set carriage.F_ext=700N

finish "all optimal cases passed"
