#!/bin/sh
# docs/parameters.md is generated from the parameter table; fail if it is out of date.
# usage: sh params_doc.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
"$BIN" params --markdown > "$T/parameters.md" || { fail "params --markdown"; finish; }
if cmp -s "$T/parameters.md" "$SRC/docs/parameters.md"; then
  ok "docs/parameters.md matches the parameter table"
else
  diff "$SRC/docs/parameters.md" "$T/parameters.md" | head -20
  fail "docs/parameters.md is out of date: run build/pneudrive params --markdown > docs/parameters.md"
fi
finish
