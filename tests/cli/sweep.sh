#!/bin/sh
# CLI: pneudrive sweep writes one CSV row per grid point (header with the axes and their units,
# the last axis fastest), reports an invalid combination in its row, and for bad options gives
# one located line on stderr, the documented exit status and no output file (an existing one
# stays as it was).
# usage: sh sweep.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
CFG=$SRC/examples/paper.json

"$BIN" sweep "$CFG" --vary "control.x_slow:300mm:370mm:3" --vary "valve.supply.d:5mm:8mm:2" \
  --jobs 2 -o "$T/s.csv" >"$T/out" 2>"$T/err" || fail "sweep: exit $?: $(cat "$T/err")"
[ "$(head -1 "$T/s.csv")" = "control.x_slow[m],valve.supply.d[m],status,stopped,t_B_s,t_D_s,t_stop_s,x_stop_m,error_m,steps,message" ] &&
  ok "header" || fail "header: $(head -1 "$T/s.csv")"
[ "$(wc -l < "$T/s.csv")" -eq 7 ] && ok "one row per point" || fail "rows: $(wc -l < "$T/s.csv")"
# order: x_slow outer, d inner
[ "$(sed -n 2p "$T/s.csv" | cut -d, -f1,2)" = "0.3,0.005" ] &&
  [ "$(sed -n 3p "$T/s.csv" | cut -d, -f1,2)" = "0.3,0.008" ] &&
  [ "$(sed -n 4p "$T/s.csv" | cut -d, -f1,2)" = "0.335,0.005" ] && ok "last axis fastest" ||
  fail "order: $(cut -d, -f1,2 "$T/s.csv" | tr '\n' ' ')"
# x_slow = 0.37 m lies past x_brake: those rows carry the reason, the others ran
[ "$(grep -c ',ok,' "$T/s.csv")" -eq 4 ] && ok "four points ran" || fail "ok rows"
grep '^0.37,' "$T/s.csv" | grep -q 'inconsistent parameters,.*"control.x_slow: ' &&
  ok "invalid point has its reason" || fail "invalid rows: $(grep '^0.37,' "$T/s.csv")"
grep -q 'points' "$T/out" && grep -q 'cycles/s' "$T/out" && ok "summary" || fail "summary"
[ ! -s "$T/err" ] && ok "nothing on stderr" || fail "stderr: $(cat "$T/err")"

# --feature: stage features as columns, before the message
"$BIN" sweep "$CFG" --vary "control.x_brake:359mm:363mm:2" --feature steady.v_mean_m_s \
  --feature positioning.t_end_s -q -o "$T/f.csv" 2>"$T/err" || fail "--feature: $(cat "$T/err")"
head -1 "$T/f.csv" | grep -q ',steps,steady.v_mean_m_s,positioning.t_end_s,message$' &&
  ok "--feature columns" || fail "--feature header: $(head -1 "$T/f.csv")"
# the positioning stage ends at D: the feature equals the t_D_s column
awk -F, 'NR > 1 { if ($5 != $11) bad = 1 } END { exit bad }' "$T/f.csv" &&
  ok "positioning.t_end_s = t_D_s" || fail "features: $(cat "$T/f.csv")"

# a parameter without effect at the level (x_slow at the circuit level, where the jet sensor
# issues B) gives identical rows, and the summary says so
"$BIN" sweep "$SRC/examples/paper_circuit.json" --vary control.x_slow:300mm:320mm:3 >"$T/out" 2>&1
grep -q 'every point gave the same cycle' "$T/out" && ok "no-effect note" || fail "no note: $(cat "$T/out")"
"$BIN" sweep "$CFG" --vary control.x_slow:300mm:320mm:3 >"$T/out" 2>&1
! grep -q 'same cycle' "$T/out" && ok "no note when the axis acts" || fail "spurious note"

# --accuracy: the shortest cycle is picked among the points within it
# (the close point at 362.8 mm, shut before these stop: each can be positioned)
"$BIN" sweep "$CFG" --set control.x_brake=0.355 --set control.x_close=0.3628 \
  --vary "control.x_brake:355mm:362.8mm:5" --accuracy 0.5mm >"$T/out" 2>&1
err=$(sed -n 's/.*shortest cycle within the accuracy [0-9.]* s (error \([-+0-9.]*\) mm).*/\1/p' "$T/out")
awk -v e="$err" 'BEGIN { exit !(e != "" && e <= 0.5 && e >= -0.5) }' &&
  ok "--accuracy: shortest cycle within it (error $err mm)" || fail "--accuracy: $(cat "$T/out")"

# --plot: the design chart, written after the CSV; 2 axes (4 x 3) as PNG, 1 axis as SVG
"$BIN" sweep "$CFG" --vary "control.x_slow:280mm:345mm:4" --vary "control.x_brake:346mm:366mm:3" \
  --accuracy 0.5mm -o "$T/p.csv" --plot "$T/p.png" >"$T/out" 2>"$T/err" || fail "--plot: exit $?: $(cat "$T/err")"
png_size "$T/p.png" > /dev/null &&
  ok "--plot, 2 axes: a PNG ($(wc -c < "$T/p.png") bytes)" || fail "--plot: no PNG"
grep -q "wrote $T/p.png (plot)" "$T/out" && [ "$(wc -l < "$T/p.csv")" -eq 13 ] && [ ! -s "$T/err" ] &&
  ok "--plot with -o: CSV and plot, nothing on stderr" || fail "--plot: $(cat "$T/out" "$T/err")"
"$BIN" sweep "$CFG" --vary "control.x_slow:300mm:370mm:4" --plot "$T/p1.svg" --plot-size 900x600 -q \
  2>"$T/err" && grep -q '<svg' "$T/p1.svg" && grep -q 'width="900pt"' "$T/p1.svg" &&
  grep -q 'height="600pt"' "$T/p1.svg" &&
  ok "--plot, 1 axis: an SVG of --plot-size" || fail "--plot 1 axis: $(cat "$T/err")"
# 3 axes cannot be drawn: refused before the sweep runs (exit 2, one line, no CSV, no plot)
if refused "3 axes" 2 'plot draws 1 or 2 --vary axes, not 3' "$BIN" sweep "$CFG" --vary control.x_slow:0.3:0.31:2 \
    --vary control.x_brake:0.35:0.363:2 --vary valve.supply.d:5mm:8mm:2 -o "$T/three.csv" --plot "$T/three.png"; then
  [ ! -e "$T/three.csv" ] && [ ! -e "$T/three.png" ] && [ ! -s "$T/out" ] &&
    ok "--plot with 3 axes refused: $(cat "$T/err")" || fail "3 axes: an output or stdout: $(cat "$T/out")"
fi

# bad CASE STATUS REGEX ARGS...: exit status, one stderr line matching, out.csv untouched
echo precious > "$T/keep.csv"
bad() {
  name=$1; want=$2; re=$3; shift 3
  refused "$name" "$want" "$re" "$BIN" sweep "$@" -o "$T/keep.csv" || return
  [ "$(cat "$T/keep.csv")" = precious ] || { fail "$name: output clobbered"; return; }
  ok "$name: $(cat "$T/err")"
}
bad no_vary 2 'need CONFIG and at least one --vary' "$CFG"
bad no_count 2 '^pneudrive: --vary: ".*" is not KEY:LO:HI:N' "$CFG" --vary control.x_slow:0.3:0.31
bad zero_count 2 '^pneudrive: --vary N: "0" is not an integer' "$CFG" --vary control.x_slow:0.3:0.31:0
bad unknown_key 1 '^pneudrive: --vary control\.nothing: unknown' "$CFG" --vary control.nothing:0:1:2
bad bad_unit 1 '^pneudrive: --vary control\.x_slow: ' "$CFG" --vary "control.x_slow:3 bar:4 bar:2"
bad twice 1 'control\.x_slow: given twice' "$CFG" --vary control.x_slow:0.3:0.31:2 \
  --vary control.x_slow:0.3:0.31:2
bad out_of_range 1 'control\.x_slow: bounds' "$CFG" --vary control.x_slow:0.3:20:2
bad too_many 2 'more than 100000 points' "$CFG" --vary control.x_slow:0.3:0.31:1000 \
  --vary valve.supply.d:5mm:6mm:1000
bad bad_jobs 2 '^pneudrive: --jobs: "0" is not an integer' "$CFG" --vary control.x_slow:0.3:0.31:2 --jobs 0
bad bad_accuracy 2 '^pneudrive: --accuracy: "-1mm" is not a positive length' "$CFG" \
  --vary control.x_slow:0.3:0.31:2 --accuracy -1mm
bad bad_feature 1 'unknown cycle feature "steady.speed"' "$CFG" \
  --vary control.x_slow:0.3:0.31:2 --feature steady.speed
bad bad_config 1 'in\.json' "$T/in.json" --vary control.x_slow:0.3:0.31:2
bad plot_format 2 'x\.jpg: unknown plot format' "$CFG" --vary control.x_slow:0.3:0.31:2 --plot "$T/x.jpg"
bad plot_size 2 'plot-size 10x10: expected WxH' "$CFG" --vary control.x_slow:0.3:0.31:2 \
  --plot "$T/s.png" --plot-size 10x10
bad plot_size_alone 2 'plot-size needs --plot' "$CFG" --vary control.x_slow:0.3:0.31:2 --plot-size 800x600
if refused unwritable 1 'cannot write' "$BIN" sweep "$CFG" --vary control.x_slow:0.3:0.31:2 -o "$T/no/such/dir/s.csv"; then
  [ ! -s "$T/out" ] && ok "unwritable output refused before the sweep: $(cat "$T/err")" ||
    fail "unwritable: stdout: $(cat "$T/out")"
fi
if refused "unwritable plot" 1 'p\.png: cannot write' \
    "$BIN" sweep "$CFG" --vary control.x_slow:0.3:0.31:2 -o "$T/np.csv" --plot "$T/no/dir/p.png"; then
  [ ! -s "$T/out" ] && [ ! -e "$T/np.csv" ] && ok "unwritable plot refused before the sweep: $(cat "$T/err")" ||
    fail "unwritable plot: np.csv or stdout: $(cat "$T/out")"
fi
cp "$CFG" "$T/same.json"
if refused "output = input" 1 '' "$BIN" sweep "$T/same.json" --vary control.x_slow:0.3:0.31:2 -o "$T/same.json"; then
  cmp -s "$CFG" "$T/same.json" && ok "output = input refused: $(cat "$T/err")" || fail "output = input: the input was changed"
fi

finish "all sweep cases passed"
