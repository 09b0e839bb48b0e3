#!/bin/sh
# CLI: signals during the write of a large output. run (a trace of 100,000 rows, dt_out 3 us)
# and sweep (a 100,000-point grid, CSV and plot) are sent SIGTERM, SIGINT or SIGHUP once their
# temporary file exists: the process ends by that signal (exit 128 + n), says so in one line on
# stderr, removes its temporary files and leaves the old output byte for byte. After SIGKILL
# the temporary file stays, and the next run in that directory removes it.
# usage: sh signals.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
W="$T/w"
mkdir "$W"
CFG="$SRC/examples/paper.json"
# a background job of a non-interactive shell ignores SIGINT; env restores its default action
DEFAULT_INT=
if env --default-signal=INT true 2>/dev/null; then DEFAULT_INT=--default-signal=INT; fi

# start WHAT: the command in the background, in $W, stderr to $T/stderr; sets pid
start() {
  case $1 in
    run) (cd "$W" && exec env $DEFAULT_INT "$BIN" run "$CFG" -q -o out.csv --t-end 0.3 --dt-out 3e-6 \
           > /dev/null 2> "$T/stderr") & ;;
    sweep) (cd "$W" && exec env $DEFAULT_INT "$BIN" sweep "$CFG" -q -o out.csv --plot out.png \
             --vary control.x_slow:370mm:380mm:1000 --vary control.x_brake:364mm:365mm:100 \
             > /dev/null 2> "$T/stderr") & ;;
  esac
  pid=$!
}

# wait_temp: until a temporary file of out.csv exists (30 s at most); 0 if seen
wait_temp() {
  i=0
  while [ $i -lt 3000 ]; do
    ls -A "$W" | grep -q '^\.out\.csv\.pneudrive-' && return 0
    kill -0 "$pid" 2>/dev/null || return 1
    sleep 0.01
    i=$((i + 1))
  done
  return 1
}

for what in run sweep; do
  for sig in TERM INT HUP; do
    case $sig in TERM) n=15 ;; INT) n=2 ;; HUP) n=1 ;; esac
    if [ $sig = INT ] && [ -z "$DEFAULT_INT" ]; then
      echo "skip $what SIGINT: env --default-signal is not available"
      continue
    fi
    printf 'precious\n' > "$W/out.csv"
    rm -f "$W/out.png"
    start $what
    if ! wait_temp; then
      wait "$pid"
      fail "$what SIG$sig: no temporary file seen before the end (exit $?)"
      continue
    fi
    kill -s $sig "$pid"
    wait "$pid"
    got=$?
    lines=$(wc -l < "$T/stderr")
    left=$(ls -A "$W" | grep pneudrive-)
    if [ $got -ne $((128 + n)) ]; then
      fail "$what SIG$sig: exit $got, expected $((128 + n))"
    elif [ "$lines" -ne 1 ] ||
         ! grep -Eq "^pneudrive: interrupted by SIG$sig; removed [12] temporary files?, the outputs not yet replaced are as they were$" "$T/stderr"; then
      fail "$what SIG$sig: stderr: $(cat "$T/stderr")"
    elif [ "$(cat "$W/out.csv")" != precious ] || [ -e "$W/out.png" ]; then
      fail "$what SIG$sig: an old output was changed or a new one appeared"
    elif [ -n "$left" ]; then
      fail "$what SIG$sig: temporary files left: $left"
    else
      ok "$what SIG$sig: $(cat "$T/stderr")"
    fi
  done
done

# SIGKILL cannot be caught: the temporary file stays, and the next run here removes it
printf 'precious\n' > "$W/out.csv"
start run
if wait_temp; then
  kill -s KILL "$pid"
  wait "$pid"
  stale=$(ls -A "$W" | grep '^\.out\.csv\.pneudrive-')
  [ "$(cat "$W/out.csv")" = precious ] || fail "SIGKILL: out.csv was changed"
  if [ -z "$stale" ]; then
    fail "SIGKILL: no temporary file left to clean up (was the write over?)"
  elif (cd "$W" && "$BIN" run "$CFG" -q -o other.csv) && [ -z "$(ls -A "$W" | grep pneudrive-)" ]; then
    ok "SIGKILL: the next run removed the stale $stale"
  else
    fail "SIGKILL: the stale $stale is still there after the next run"
  fi
else
  wait "$pid"
  fail "SIGKILL: no temporary file seen"
fi

finish "every signal left the old outputs and no temporary file"
