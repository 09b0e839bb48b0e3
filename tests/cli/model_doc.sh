#!/bin/sh
# docs/model.md states the steady-stage mean speed of the reference cycle with the energy model
# and with the article's model ("mean speed A m/s, against B m/s with the article's model");
# fail if the program's five-stage report (the steady row's v_mean, to 3 decimals) says
# otherwise, so the document stays true.
# usage: sh model_doc.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"

# steady_mean ARGS...: v_mean [m/s] of the steady row, to 3 decimals
steady_mean() {
  "$BIN" run "$SRC/examples/paper.json" --report "$@" | awk '$1 == "steady" { printf "%.3f", $4 }'
}
energy=$(steady_mean --set gas.thermal=energy)
article=$(steady_mean)
[ -n "$energy" ] && [ -n "$article" ] || { fail "no steady stage in the report"; finish; }
text=$(tr '\n' ' ' < "$SRC/docs/model.md" | tr -s ' ')
claim="mean speed $energy m/s, against $article m/s with the article's model"
case $text in
  *"$claim"*) ok "docs/model.md: $claim" ;;
  *)
    fail "docs/model.md does not say \"$claim\" (the program's report); it says:"
    printf '%s\n' "$text" | grep -o 'mean speed [0-9.]* m/s, against [0-9.]* m/s' || echo "  (nothing)"
    ;;
esac
finish
