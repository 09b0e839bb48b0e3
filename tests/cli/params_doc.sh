#!/bin/sh
# docs/parameters.md is generated from the parameter table; fail if it is out of date.
# usage: sh params_doc.sh PNEUDRIVE SOURCE_DIR
set -u
"$1" params --markdown > "${TMPDIR:-/tmp}/pneu_params_$$.md" || exit 1
if ! cmp -s "${TMPDIR:-/tmp}/pneu_params_$$.md" "$2/docs/parameters.md"; then
  diff "$2/docs/parameters.md" "${TMPDIR:-/tmp}/pneu_params_$$.md" | head -20
  echo "docs/parameters.md is out of date: run build/pneudrive params --markdown > docs/parameters.md"
  rm -f "${TMPDIR:-/tmp}/pneu_params_$$.md"
  exit 1
fi
rm -f "${TMPDIR:-/tmp}/pneu_params_$$.md"
echo "docs/parameters.md matches the parameter table"
