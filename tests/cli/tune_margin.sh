#!/bin/sh
# CLI: tune says what margin its optimum keeps to the band ±ΔL and when a tuned value ends on a
# bound of its --free, and --margin M demands a margin (issue 27 item 3). On the reference drive
# (paper.json, C at 363 mm) the shortest cycle pushes B as late as the band allows, so without
# --margin the stop ends at the band's edge (margin below 0.05 mm); with --margin 0.3mm the
# tuned file's own run must stop within ±0.2 mm (+0.005 mm: run prints 0.01 mm); with the
# upper bound at 305 mm (below the free optimum 314 mm) the tuned B sits on it and is named.
# usage: sh tune_margin.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
EX="$SRC/examples"
TUNE="$BIN tune $EX/paper.json --set control.x_close=0.363 --starts 1 --max-evals 10 -q"

# margin MM: the "margin to the band" of $OUT, in mm
margin_of() { sed -n 's/^  margin to the band ±0\.5 mm: \([0-9.]*\) mm .*/\1/p' "$OUT"; }
# stop_error FILE: |error| in mm of FILE's own run
stop_error() {
  "$BIN" run "$1" | sed -n 's/.*stopped at t = .*error \([-+][0-9.]*\) mm).*/\1/p' | tr -d '+-'
}

# shellcheck disable=SC2086
if $TUNE --free control.x_slow:250mm:355mm -o "$T/free.json" > "$OUT" 2> "$ERR"; then
  m=$(margin_of)
  if [ -n "$m" ] && awk -v m="$m" 'BEGIN { exit !(m < 0.05) }'; then
    ok "no --margin: the optimum keeps $m mm to the band (at its edge), said"
  else
    fail "no --margin: margin line missing or not at the band's edge ($m)" "$OUT"
  fi
else
  fail "tune without --margin" "$ERR"
fi

# shellcheck disable=SC2086
if $TUNE --free control.x_slow:250mm:355mm --margin 0.3mm -o "$T/m.json" > "$OUT" 2> "$ERR"; then
  m=$(margin_of) e=$(stop_error "$T/m.json")
  if [ -n "$m" ] && [ -n "$e" ] &&
    awk -v m="$m" -v e="$e" 'BEGIN { exit !(m >= 0.3 - 0.001 && e <= 0.2 + 0.005) }' &&
    grep -q 'the search held ±0\.2 mm' "$OUT"; then
    ok "--margin 0.3mm: margin $m mm printed, the tuned file stops at |error| $e mm <= 0.2 mm"
  else
    fail "--margin 0.3mm: margin $m mm, tuned file's |error| $e mm" "$OUT"
  fi
else
  fail "tune --margin 0.3mm" "$ERR"
fi

# shellcheck disable=SC2086
if $TUNE --free control.x_slow:250mm:305mm > "$OUT" 2> "$ERR" &&
  grep -q '^  control\.x_slow .*  on its upper bound 305 mm of --free: the optimum may lie beyond it$' "$OUT"; then
  ok "an optimum on the upper bound 305 mm is named"
else
  fail "an optimum on a bound is not named" "$OUT"
fi

if "$BIN" fit "$EX/paper.json" --targets "$EX/paper_targets.json" --free carriage.F_coulomb:0:40 \
  --starts 1 --max-evals 10 -q > "$OUT" 2> "$ERR" &&
  grep -Eq '^fitted drive: stops at error [-+][0-9.]+ mm, margin -?[0-9.]+ mm to the band ±0\.5 mm \(control\.accuracy\)' "$OUT"; then
  ok "fit states the fitted drive's margin to the band"
else
  fail "fit: no margin line" "$OUT"
fi
if "$BIN" fit "$EX/paper.json" --targets "$EX/paper_targets.json" --free carriage.F_coulomb:0:5 \
  --starts 1 --max-evals 10 -q > "$OUT" 2> "$ERR"; then :; fi
if grep -q '^carriage\.F_coulomb .*(on its upper bound 5 N of --free: the optimum may lie beyond it)$' "$OUT"; then
  ok "fit names a value on its bound (F_coulomb 0:5 N, the fit wants more)"
else
  fail "fit: a value on its bound not named" "$OUT"
fi
# -o edits the user's file (issue 27 item 2): comments, layout and units kept, only the tuned
# key's value replaced in its unit; the edited file reproduces the tuned cycle
printf '{\n  "_note": "my drive",\n  "control": {\n    "x_close": "363 mm",\n    "x_slow":  "310 mm"\n  }\n}\n' > "$T/mine.json"
if "$BIN" tune "$T/mine.json" --free control.x_slow:250mm:355mm --starts 1 --max-evals 10 \
  -o "$T/mine_tuned.json" > "$OUT" 2> "$ERR"; then
  if grep -v '"x_slow"' "$T/mine.json" > "$T/a" && grep -v '"x_slow"' "$T/mine_tuned.json" > "$T/b" &&
    cmp -s "$T/a" "$T/b" && grep -Eq '^    "x_slow":  "3[0-9]{2}\.[0-9]+ mm"$' "$T/mine_tuned.json" &&
    "$BIN" run "$T/mine_tuned.json" | grep -q "stopped at t = $(sed -n 's/.*->  \([0-9.]*\) s.*/\1/p' "$OUT")"; then
    ok "tune -o: the file kept byte for byte but x_slow, now $(grep x_slow "$T/mine_tuned.json" | tr -s ' '), the tuned cycle"
  else
    fail "tune -o did not edit only x_slow in mm" "$T/mine_tuned.json"
  fi
else
  fail "tune -o on a file with comments" "$ERR"
fi
finish "tune and fit state the margin to the band and values on a bound; --margin demands one"
