#!/bin/sh
# CLI: `pneudrive bench` runs, writes the JSON it documents, and rejects bad options. No timing is
# checked here (speed is measured by `make bench`, docs/performance.md), only that the report is
# complete and its accuracy figures are sane.
# usage: sh bench.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"

if "$BIN" bench --repeat 3 --solver all --json -o "$T/b.json" "$SRC/examples/paper.json" \
    >"$T/stdout" 2>"$T/stderr"; then ok "bench runs"; else fail "bench exit $?" "$T/stderr"; fi
cmp -s "$T/stdout" "$T/b.json" && ok "--json on stdout equals -o file" || fail "--json vs -o differ"
for key in config model solver rtol us_per_cycle_median us_per_cycle_min realtime_factor steps \
    rhs_evals jac_evals events max_dx_m max_dp1_Pa; do
  n=$(grep -o "\"$key\":" "$T/b.json" | wc -l)
  [ "$n" -eq 2 ] && ok "key $key in both runs" || fail "key $key found $n times, expected 2"
done
grep -q '"solver":"bdf"' "$T/b.json" && grep -q '"solver":"rk45"' "$T/b.json" \
  && ok "both solvers" || fail "solver rows missing"
# BDF at the default rtol 1e-6 stays within 1e-4 m of the rtol-1e-10 reference (it is ~4e-6)
dx=$(sed -n 's/.*"solver":"bdf".*"max_dx_m":\([^,]*\),.*/\1/p' "$T/b.json")
awk -v d="$dx" 'BEGIN { exit !(d >= 0 && d < 1e-4) }' && ok "bdf max|dx| $dx m" \
  || fail "bdf max|dx| '$dx' not in [0, 1e-4)"
# the table form
"$BIN" bench --repeat 2 --solver bdf "$SRC/examples/paper.json" >"$T/table" 2>&1 \
  && grep -q 'median_us' "$T/table" && ok "table output" || fail "table output"
# usage errors: exit 2
"$BIN" bench --repeat 0 "$SRC/examples/paper.json" >/dev/null 2>&1; [ $? -eq 2 ] \
  && ok "--repeat 0 is a usage error" || fail "--repeat 0 not rejected with 2"
"$BIN" bench --solver euler "$SRC/examples/paper.json" >/dev/null 2>&1; [ $? -eq 2 ] \
  && ok "unknown solver is a usage error" || fail "unknown solver not rejected with 2"
"$BIN" bench >/dev/null 2>&1; [ $? -eq 2 ] && ok "missing CONFIG" || fail "missing CONFIG"
"$BIN" bench --help | grep -q '^  pneudrive bench' && ok "--help has an example" \
  || fail "--help: no example"

finish
