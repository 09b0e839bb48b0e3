#!/bin/sh
# CLI: tune -o, fit -o and optimal --write-config edit the user's file (issue 27 item 2): only
# the keys whose values changed are replaced, each in the unit it was written in; comments
# ("_" keys), layout and every other byte are kept; -o CONFIG edits CONFIG itself in place
# (the file is read before it is replaced atomically). Each edited file, run again, gives the
# result the command reported.
# usage: sh edit_config.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"

# only_changed A B KEY UNIT: B is A byte for byte but the line of KEY, which is now a value
# with UNIT ("KEY": "<number> UNIT") and different from A's
only_changed() {
  grep -v "\"$3\"" "$1" >"$T/a" && grep -v "\"$3\"" "$2" >"$T/b" && cmp -s "$T/a" "$T/b" &&
    grep -Eq "^ *\"$3\": *\"-?[0-9.]+(e[-+]?[0-9]+)? $4\",?$" "$2" &&
    ! cmp -s "$1" "$2" && [ "$(wc -l <"$1")" -eq "$(wc -l <"$2")" ]
}

# tune -o CONFIG: in place, x_slow in mm; the edited file runs to the tuned cycle time
printf '{\n  "_note": "my drive, x in mm",\n  "control": {\n    "x_close": "363 mm",\n    "x_slow":  "310 mm"\n  }\n}\n' >"$T/mine.json"
cp "$T/mine.json" "$T/mine0.json"
if "$BIN" tune "$T/mine.json" --free control.x_slow:250mm:355mm --starts 1 --max-evals 10 \
  -o "$T/mine.json" >"$OUT" 2>"$ERR"; then
  t=$(sed -n 's/.*->  \([0-9.]*\) s.*/\1/p' "$OUT")
  if only_changed "$T/mine0.json" "$T/mine.json" x_slow mm && [ -n "$t" ] &&
    "$BIN" run "$T/mine.json" | grep -q "stopped at t = $t s"; then
    ok "tune -o CONFIG: edited in place, only x_slow (now $(grep x_slow "$T/mine.json" | tr -s ' ')), the tuned cycle $t s"
  else
    fail "tune -o CONFIG did not edit only x_slow in mm in place" "$T/mine.json"
  fi
else
  fail "tune -o CONFIG refused" "$ERR"
fi

# fit -o: a copy of paper.json with F_coulomb changed in N, the rest as written; then in place
EX=$SRC/examples
cp "$EX/paper.json" "$T/p.json"
FIT="--targets $EX/paper_targets.json --free carriage.F_coulomb:10:40 --starts 1 --max-evals 12 -q"
# shellcheck disable=SC2086
if "$BIN" fit "$T/p.json" $FIT -o "$T/fitted.json" >"$OUT" 2>"$ERR" &&
  only_changed "$T/p.json" "$T/fitted.json" F_coulomb N; then
  f=$(sed -n 's/^carriage\.F_coulomb  *[0-9.e+-]*  *\([0-9.e+-]*\) .*/\1/p' "$OUT")
  g=$(sed -n 's/^ *"F_coulomb": *"\([0-9.e+-]*\) N",*$/\1/p' "$T/fitted.json")
  if [ -n "$f" ] && awk -v f="$f" -v g="$g" 'BEGIN { d = f - g; exit !(d < 5e-6 * f && d > -5e-6 * f) }'; then
    ok "fit -o: only F_coulomb changed, in N ($g N, the fit's $f to its 6 digits); comments and layout kept"
  else
    fail "fit -o: F_coulomb $g N in the file, $f in the table" "$OUT"
  fi
else
  fail "fit -o did not edit only F_coulomb in N" "$ERR"
fi
cp "$T/p.json" "$T/p0.json"
# shellcheck disable=SC2086
"$BIN" fit "$T/p.json" $FIT -o "$T/p.json" >"$OUT" 2>"$ERR" && cmp -s "$T/p.json" "$T/fitted.json" &&
  ok "fit -o CONFIG: edited in place, the same file as fit -o COPY" || fail "fit -o CONFIG" "$ERR"
# an output onto the targets is still refused, and leaves them as they were
cp "$EX/paper_targets.json" "$T/t.json"
# shellcheck disable=SC2086
"$BIN" fit "$T/p0.json" --targets "$T/t.json" --free carriage.F_coulomb:10:40 -q -o "$T/t.json" >"$OUT" 2>"$ERR"
rc=$?
[ $rc -eq 1 ] && grep -q 'output file is the input file' "$ERR" && cmp -s "$T/t.json" "$EX/paper_targets.json" &&
  ok "fit -o TARGETS: still refused" || fail "fit -o TARGETS: status $rc" "$ERR"

# optimal --write-config CONFIG: the AFE's switch F in mm, in place; the edited file's run is
# the AFE cycle optimal reported (t_afe_s, to the run summary's 4 digits; x_switch_m to its 9)
cp "$EX/afe.json" "$T/afe.json"
if "$BIN" optimal "$T/afe.json" -q -o "$T/opt.json" --write-config "$T/afe.json" >"$OUT" 2>"$ERR" &&
  only_changed "$EX/afe.json" "$T/afe.json" x_switch mm; then
  t=$(sed -n 's/^ *"t_afe_s": \([0-9.]*\),$/\1/p' "$T/opt.json")
  x=$(sed -n 's/^ *"x_switch_m": \([0-9.]*\),$/\1/p' "$T/opt.json")
  y=$(sed -n 's/^ *"x_switch": "\([0-9.]*\) mm",*$/\1/p' "$T/afe.json")
  s=$("$BIN" run "$T/afe.json" | sed -n 's/^  stopped at t = \([0-9.]*\) s.*/\1/p')
  if awk -v t="$t" -v s="$s" -v x="$x" -v y="$y" \
    'BEGIN { d = t - s; e = y / 1e3 - x; exit !(s != "" && d < 5.1e-5 && d > -5.1e-5 && e < 6e-10 && e > -6e-10) }'; then
    ok "optimal --write-config CONFIG: only x_switch, $y mm (x_switch_m $x), runs to $s s (t_afe_s $t)"
  else
    fail "optimal --write-config: run $s s, t_afe_s $t; x_switch $y mm, $x m" "$T/afe.json"
  fi
else
  fail "optimal --write-config did not edit only x_switch in mm" "$ERR"
fi
# -o CONFIG stays refused for optimal (its -o is the comparison JSON)
"$BIN" optimal "$T/afe.json" -q -o "$T/afe.json" >"$OUT" 2>"$ERR"
rc=$?
[ $rc -eq 1 ] && grep -q 'output file is the input file' "$ERR" &&
  ok "optimal -o CONFIG (the comparison JSON): refused" || fail "optimal -o CONFIG: status $rc" "$ERR"
finish "tune -o, fit -o and optimal --write-config edit the user's file, in place too"
