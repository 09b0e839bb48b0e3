#!/bin/sh
# CLI: the table of bad inputs in bad_inputs.tsv (its header explains the columns). For every
# case, run twice in a fresh directory -- once with no out.csv, once with an existing out.csv:
#   - the exit status is the expected one (1 input error, 2 usage error);
#   - stderr is exactly one line and matches the case's regex; stdout is empty;
#   - no out.csv appears (first run), an existing out.csv is left byte for byte (second run);
#   - in.json is unchanged, and nothing else is left in the directory (no temporary files).
# usage: sh bad_inputs.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
TABLE="$SRC/tests/cli/bad_inputs.tsv"
TAB=$(printf '\t')
cases=0

# (the cases run in subshells: their failures are counted from their reports, below)
fail_() { fail "$name ($mode): $1" "$ERR"; }

# Prepare $D for a case: in.json from the config column, an output directory, a reference copy.
prepare() {
  rm -rf "$D"
  mkdir -p "$D/outdir"
  case $config in
    @none) ;;
    @dir) mkdir "$D/in.json" ;;
    @empty) : > "$D/in.json" ;;
    @fifo) mkfifo "$D/in.json" ;;
    @deep) python3 -c "print('{\"_x\": ' + '['*3000 + ']'*3000 + '}')" > "$D/in.json" 2>/dev/null ||
             awk 'BEGIN { s = "{\"_x\": "; for (i = 0; i < 3000; i++) s = s "["; for (i = 0; i < 3000; i++) s = s "]"; print s "}" }' > "$D/in.json" ;;
    @py:*) python3 -c "import sys; sys.stdout.write(${config#@py:})" > "$D/in.json" ;;
    @*) cp "$SRC/${config#@}" "$D/in.json" ;;
    *) printf '%b' "$config" > "$D/in.json" ;;
  esac
  if [ -f "$D/in.json" ]; then cp "$D/in.json" "$D.reference.json"; fi
}

# One run; $1: "fresh" (no out.csv) or "existing" (out.csv holds a known text).
run_once() {
  mode=$1
  prepare
  if [ "$mode" = existing ]; then printf 'precious\n' > "$D/out.csv"; fi
  cmd=run rest=$args # "@cmd=NAME ARGS...": the case runs `pneudrive NAME in.json -o out.csv ARGS`
  case $rest in @cmd=*) cmd=${rest%% *}; cmd=${cmd#@cmd=}; rest=${rest#* } ;; esac
  if [ "$rest" = @check ]; then # "@check": the case runs `pneudrive check in.json`
    refused "$name ($mode)" "$want" "$regex" in_dir "$D" "$BIN" check in.json || return
  else
    if [ "$rest" = - ]; then set --; else eval "set -- $rest"; fi
    refused "$name ($mode)" "$want" "$regex" in_dir "$D" "$BIN" "$cmd" in.json -o out.csv "$@" || return
  fi
  if [ -s "$OUT" ]; then fail_ "stdout is not empty: $(head -c 200 "$OUT")"; return; fi
  if [ "$want" = 3 ]; then # not stopped: the run went through, its trace is written
    if ! head -1 "$D/out.csv" | grep -q '^time_s,'; then fail_ "out.csv is not the trace"; return; fi
    rm -f "$D/out.csv"
  fi
  if [ "$mode" = fresh ] && [ -e "$D/out.csv" ]; then fail_ "out.csv was created"; return; fi
  if [ "$want" != 3 ] && [ "$mode" = existing ] && [ "$(cat "$D/out.csv")" != precious ]; then
    fail_ "the existing out.csv was changed"; return
  fi
  if [ -f "$D/in.json" ] && ! cmp -s "$D/in.json" "$D.reference.json"; then
    fail_ "in.json was changed"; return
  fi
  left=$(cd "$D" && ls -A | grep -v -x -e .stdout -e .stderr -e outdir -e in.json -e out.csv)
  if [ -n "$left" ] || [ -n "$(ls -A "$D/outdir")" ]; then
    fail_ "left behind: $left $(ls -A "$D/outdir")"; return
  fi
  [ "$mode" = fresh ] && ok "$name: $(cat "$ERR")"
}

# The cases run JOBS at a time (PNEU_TEST_JOBS, default 3), each in its own directory, its
# report in a file; the reports are printed in table order.
JOBS=${PNEU_TEST_JOBS:-3}
running=0
while IFS="$TAB" read -r name want regex config args; do
  case $name in '' | '#'*) continue ;; esac
  if [ -z "${args:-}" ]; then
    fail "$name: malformed table line (5 tab-separated columns expected)"; continue
  fi
  cases=$((cases + 1))
  D="$T/case$cases"
  (OUT=$D/.stdout ERR=$D/.stderr; run_once fresh; run_once existing; rm -rf "$D" "$D.reference.json") \
    > "$T/report.$cases" 2>&1 < /dev/null &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then wait; running=0; fi
done < "$TABLE"
wait
i=1
while [ "$i" -le "$cases" ]; do
  cat "$T/report.$i"
  fails=$((fails + $(grep -c '^FAIL' "$T/report.$i")))
  i=$((i + 1))
done

if [ "$cases" -lt 30 ]; then
  fail "only $cases cases in $TABLE, expected at least 30"
fi
finish "all $cases bad-input cases passed (each run twice)"
