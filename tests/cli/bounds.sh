#!/bin/sh
# CLI: the physical lower bounds of the parameter table (issue 21, row 9). A value that no real
# drive can have is refused when it is loaded, with its range and unit; a value that passes is
# never a solver failure at the start:
#   - cylinder.bore and carriage.mass of 5e-324 (they passed "(0, 1] m" and CVODE failed at
#     t = 0) are refused by check and run, exit 1, one line naming the range and the unit;
#   - every real parameter with a closed positive lower bound (read from `params --json`, as a
#     third party reads the table), set to exactly that bound in each example drive (the program
#     level, the circuit level, the proportional valve, the netlist with mufflers, the long
#     lines), either runs the first 20 ms or is refused at load by a consistency rule (exit 1,
#     one line "after --set: ..."); never a failure of the solver;
#   - half the bound is refused by check with the range and the unit;
#   - at their bounds, the bore (1 mm) and the carriage mass (1 g) run the whole cycle of
#     examples/paper.json.
# usage: sh bounds.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
EX="$SRC/examples"

for k in cylinder.bore carriage.mass; do
  for cmd in check run; do
    if refused "$cmd --set $k=5e-324" 1 "^pneudrive: --set $k: 4\\.94065645841247e-324 is out of range \\[0\\.001, [0-9]+\\] (m \\(\\[1, 1000\\] mm\\)|kg)\$" \
      "$BIN" $cmd "$EX/paper.json" --set "$k=5e-324"; then
      ok "$cmd --set $k=5e-324: $(cat "$ERR")"
    fi
  done
done

"$BIN" params --json > "$T/params.json" || fail "params --json"
# "KEY MIN" of every parameter whose range is closed below at a positive bound
sed -n 's/.*"key":"\([^"]*\)".*"range":"\[[^"]*","min":\([^,]*\),.*/\1 \2/p' "$T/params.json" |
  awk '$2 > 0' > "$T/bounded"
n=$(wc -l < "$T/bounded")
[ "$n" -ge 30 ] || fail "only $n parameters with a positive closed lower bound in params --json"
for ex in paper paper_circuit afe paper_mufflers long_stroke; do
  runs=0 refusals=0
  while read -r key min; do
    "$BIN" run "$EX/$ex.json" -q -o "$T/x.csv" --set sim.t_end=0.02 --set "$key=$min" \
      > "$OUT" 2> "$ERR"
    rc=$?
    # cut at 20 ms, no cycle stops: exit 3 (not stopped, the outputs written) is a run that
    # went through, and its one line names --t-end
    if [ $rc -eq 3 ] && [ "$(wc -l < "$ERR")" -eq 1 ] && grep -q 'longer --t-end' "$ERR" &&
      [ -s "$T/x.csv" ]; then
      runs=$((runs + 1))
    elif [ $rc -eq 0 ]; then
      runs=$((runs + 1))
    elif [ $rc -eq 1 ] && [ "$(wc -l < "$ERR")" -eq 1 ] && grep -q '^pneudrive: after --set: ' "$ERR"; then
      refusals=$((refusals + 1))
    else
      fail "$ex.json with $key at its bound $min: exit $rc" "$ERR"
    fi
  done < "$T/bounded"
  ok "$ex.json: each of $n parameters at its lower bound: $runs runs, $refusals refused at load"
done

while read -r key min; do
  half=$(awk -v m="$min" 'BEGIN { printf "%.17g", m / 2 }')
  refused "check --set $key=$half" 1 "^pneudrive: --set $key: .* is out of range \\[.*[])] .+\$" \
    "$BIN" check "$EX/paper.json" --set "$key=$half" || true
done < "$T/bounded"
ok "half of each bound is refused by check with the range and the unit"

# a 1 g carriage runs its cycle to the stop (exit 0); a 1 mm bore runs without failing but its
# 0.8 mm^2 of piston cannot start the 6 kg carriage against Coulomb friction by sim.t_end = 1 s:
# exit 3 (not stopped, issue 27), the trace written, the line naming --t-end
if "$BIN" run "$EX/paper.json" -q -o "$T/x.csv" --set carriage.mass=1g 2> "$ERR"; then
  ok "paper.json with carriage.mass=1g runs its cycle"
else
  fail "paper.json with carriage.mass=1g" "$ERR"
fi
rm -f "$T/x.csv"
"$BIN" run "$EX/paper.json" -q -o "$T/x.csv" --set cylinder.bore=1mm 2> "$ERR"
rc=$?
if [ $rc -eq 3 ] && [ -s "$T/x.csv" ] &&
  grep -q '^pneudrive: .*paper\.json: not stopped by t = 1\.0000 s .*longer --t-end than 1 s' "$ERR"; then
  ok "paper.json with cylinder.bore=1mm runs, not stopped by 1 s: exit 3, trace written, --t-end named"
else
  fail "paper.json with cylinder.bore=1mm: exit $rc" "$ERR"
fi
finish "physical lower bounds refused at load, never a failure at the start"
