#!/bin/sh
# docs/lines.md and docs/validation.md §5 quote the five-stage reports of examples/long_stroke.json
# and examples/paper_timeline.json; fail if the program's report says otherwise (the report's
# summary line, with both solvers for the 3 m drive), so the documents stay true.
# usage: sh lines_doc.sh PNEUDRIVE SOURCE_DIR
set -u
PNEU=$1
SRC=$2
fails=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# at_rest CONFIG ARGS...: the report's "at rest braked at t = ..." summary line
at_rest() {
  cfg=$1
  shift
  "$PNEU" run "$SRC/examples/$cfg" --report -o "$tmp/out.csv" "$@" |
    sed -n 's/^  pressures absolute; //p'
}

# claim DOC TEXT: DOC must contain TEXT
claim() {
  if tr '\n' ' ' < "$SRC/docs/$1" | tr -s ' ' | grep -qF -- "$2"; then
    echo "ok   docs/$1: $2"
  else
    echo "FAIL docs/$1 does not say \"$2\" (the program's report)"
    fails=1
  fi
}

for solver in bdf rk45; do
  line=$(at_rest long_stroke.json --solver "$solver")
  [ -n "$line" ] || { echo "FAIL long_stroke.json ($solver): no report"; fails=1; continue; }
  claim lines.md "$line"
done
t=$(at_rest paper_timeline.json | sed -n 's/.*at t = \([0-9.]*\) s, x = \([0-9.]*\) mm.*/at \1 s, x = \2 mm/p')
[ -n "$t" ] || { echo "FAIL paper_timeline.json: no report"; exit 1; }
# the table writes "yes, at 0.651 s, x = 363.18 mm": t to 3 decimals
t3=$(printf '%s\n' "$t" | awk '{ printf "at %.3f s, x = %s mm", $2, $6 }')
claim validation.md "$t3"
exit $fails
