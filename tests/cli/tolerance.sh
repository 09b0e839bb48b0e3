#!/bin/sh
# A tolerance option gives a result converged to it: `run --rtol R` alone sets atol = R too (as
# bench does), so the time of command D (brake) converges as R tightens. Both examples:
#   |D(1e-8) - D(1e-10)| <= 1 µs and |D(1e-10) - D(1e-12)| <= 20 ns
# (measured 0.07 / 0.57 µs and 2 / 6 ns; with atol left at 1e-6 the differences were 0.35 /
# 3.4 µs and 1.0 / 1.3 µs). An explicit --atol or --set sim.atol is kept.
# D is read from the CSV (%.9g: 1 ns at 0.5 s): the first row in stage 4.
# usage: sh tolerance.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"

# d_time CONFIG ARGS...: prints the time of D
d_time() {
  cfg=$1
  shift
  "$BIN" run "$SRC/examples/$cfg" -q -o "$T/o.csv" "$@" || { echo "run $cfg $* failed" >&2; return 1; }
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "stage") c = i; next }
           $c == 4 { printf "%.12f\n", $1; exit }' "$T/o.csv"
}
# within A B BOUND: |A - B| <= BOUND
within() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }
diff_ns() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; printf "%.0f", d * 1e9 }'; }

for cfg in paper.json paper_circuit.json; do
  d8=$(d_time $cfg --rtol 1e-8) && d10=$(d_time $cfg --rtol 1e-10) && d12=$(d_time $cfg --rtol 1e-12) ||
    { fail "$cfg: a run failed"; continue; }
  [ -n "$d8" ] && [ -n "$d10" ] && [ -n "$d12" ] || { fail "$cfg: no D in the trace"; continue; }
  within "$d8" "$d10" 1e-6 && ok "$cfg: D(1e-8) - D(1e-10) = $(diff_ns "$d8" "$d10") ns <= 1000 ns" ||
    fail "$cfg: D(1e-8) = $d8 s, D(1e-10) = $d10 s differ by more than 1 µs"
  within "$d10" "$d12" 2e-8 && ok "$cfg: D(1e-10) - D(1e-12) = $(diff_ns "$d10" "$d12") ns <= 20 ns" ||
    fail "$cfg: D(1e-10) = $d10 s, D(1e-12) = $d12 s differ by more than 20 ns"
  # an explicit atol is not replaced: with atol 1e-6, D moves away from the converged value
  da=$(d_time $cfg --rtol 1e-10 --atol 1e-6) && ds=$(d_time $cfg --set sim.atol=1e-6 --rtol 1e-10) ||
    { fail "$cfg: a run failed"; continue; }
  [ "$da" = "$ds" ] && ! within "$da" "$d10" 1e-7 &&
    ok "$cfg: --atol 1e-6 and --set sim.atol=1e-6 are kept (D $(diff_ns "$da" "$d10") ns off)" ||
    fail "$cfg: explicit atol: D = $da s (--atol), $ds s (--set), converged $d10 s"
done

finish
