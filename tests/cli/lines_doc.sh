#!/bin/sh
# docs/lines.md and docs/validation.md §5 quote the five-stage reports of examples/long_stroke.json
# and examples/paper_timeline.json; fail if the program's report says otherwise (the report's
# summary line, with both solvers for the 3 m drive), so the documents stay true.
# usage: sh lines_doc.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"

# at_rest CONFIG ARGS...: the report's "at rest braked at t = ..." summary line
at_rest() {
  cfg=$1
  shift
  "$BIN" run "$SRC/examples/$cfg" --report -o "$T/out.csv" "$@" |
    sed -n 's/^  pressures absolute; //p'
}

# claim DOC TEXT: DOC must contain TEXT
claim() {
  if tr '\n' ' ' < "$SRC/docs/$1" | tr -s ' ' | grep -qF -- "$2"; then
    ok "docs/$1: $2"
  else
    fail "docs/$1 does not say \"$2\" (the program's report)"
  fi
}

for solver in bdf rk45; do
  line=$(at_rest long_stroke.json --solver "$solver")
  [ -n "$line" ] || { fail "long_stroke.json ($solver): no report"; continue; }
  claim lines.md "$line"
done
t=$(at_rest paper_timeline.json | sed -n 's/.*at t = \([0-9.]*\) s, x = \([0-9.]*\) mm.*/at \1 s, x = \2 mm/p')
[ -n "$t" ] || { fail "paper_timeline.json: no report"; finish; }
# the table writes "yes, at 0.651 s, x = 363.18 mm": t to 3 decimals
t3=$(printf '%s\n' "$t" | awk '{ printf "at %.3f s, x = %s mm", $2, $6 }')
claim validation.md "$t3"
finish
