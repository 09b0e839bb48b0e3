#!/bin/sh
# CLI: inputs and outputs of every command compared by identity, not spelling; -o on a symbolic
# link; readers and writers refuse non-regular files without blocking; the bound on trace rows
# (sim.max_rows); the stale temporary files of a killed process. Every refusal exits with the
# expected status and ONE line on stderr, and leaves the inputs and the old outputs byte for
# byte, with no temporary file.
# usage: sh outputs.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
W="$T/w"
mkdir "$W" "$W/sub"

cp "$SRC/examples/paper.json" "$W/c.json"
cp "$SRC/examples/paper.json" "$W/c2.json"
cp "$SRC/examples/paper_targets.json" "$W/t.json"
"$BIN" run "$W/c.json" -o "$W/tr.csv" -q || fail "reference run"
for f in c.json c2.json t.json tr.csv; do cp "$W/$f" "$T/$f.orig"; done

# every input as it was, no temporary file anywhere under $W
unchanged() {
  for f in c.json c2.json t.json tr.csv; do
    cmp -s "$W/$f" "$T/$f.orig" || { fail "$1: $f was changed"; return 1; }
  done
  left=$(find "$W" -name '*.pneudrive-*')
  [ -z "$left" ] || { fail "$1: temporary files left: $left"; return 1; }
  return 0
}

# expect NAME EXIT REGEX COMMAND...: run in $W; exit status, one stderr line matching REGEX
expect() {
  name=$1 want=$2 regex=$3
  shift 3
  refused "$name" "$want" "$regex" in_dir "$W" timeout 60 "$@" || return 1
  unchanged "$name" && ok "$name: $(cat "$ERR")"
}

FREE="--free carriage.F_coulomb:0:40 --starts 1 --max-evals 10 -q"
SAME='output file is the input file'

# ---- an output that is an input (item 2) ----------------------------------------------------
expect "bench -o CONFIG" 1 "^pneudrive: c\.json: $SAME" "$BIN" bench --repeat 1 -o c.json c.json
expect "bench -o ./CONFIG" 1 "^pneudrive: \./c\.json: $SAME c\.json" "$BIN" bench --repeat 1 -o ./c.json c.json
expect "bench -o /abs/CONFIG" 1 "^pneudrive: /.*/c\.json: $SAME c\.json" "$BIN" bench --repeat 1 -o "$W/c.json" c.json
expect "bench -o the second CONFIG" 1 "^pneudrive: c2\.json: $SAME" "$BIN" bench --repeat 1 -o c2.json c.json c2.json
expect "bench -o sub/../CONFIG" 1 "^pneudrive: sub/\.\./c2\.json: $SAME c2\.json" "$BIN" bench --repeat 1 -o sub/../c2.json c.json c2.json
# shellcheck disable=SC2086
expect "fit --targets T -o T" 1 "^pneudrive: t\.json: $SAME" "$BIN" fit c.json --targets t.json $FREE -o t.json
# shellcheck disable=SC2086
expect "fit --trace TR -o TR" 1 "^pneudrive: tr\.csv: $SAME" "$BIN" fit c.json --trace tr.csv $FREE -o tr.csv
# (tune -o CONFIG and fit -o CONFIG edit CONFIG in place, issue 27 item 2: edit_config.sh)
expect "optimal -o ./CONFIG" 1 "^pneudrive: \./c\.json: $SAME c\.json" "$BIN" optimal c.json -q -o ./c.json
expect "robust -o /abs/CONFIG" 1 "^pneudrive: /.*c\.json: $SAME c\.json" "$BIN" robust c.json --disturb carriage.mass:4kg:9kg --samples 4 -q -o "$W/c.json"
expect "sweep -o CONFIG" 1 "^pneudrive: \./c\.json: $SAME c\.json" "$BIN" sweep c.json --vary control.x_slow:300mm:310mm:2 -q -o ./c.json
expect "run -o sub/../CONFIG" 1 "^pneudrive: sub/\.\./c\.json: $SAME c\.json" "$BIN" run c.json -q -o sub/../c.json
expect "run --report-json CONFIG" 1 "^pneudrive: \./c\.json: $SAME c\.json" "$BIN" run c.json -q --report-json ./c.json
ln -s c.json "$W/link.json"
ln "$W/c2.json" "$W/hard.json"
expect "run -o a link to CONFIG" 1 "^pneudrive: link\.json: $SAME c\.json" "$BIN" run c.json -q -o link.json
expect "run -o a hard link of CONFIG" 1 "^pneudrive: hard\.json: $SAME c2\.json" "$BIN" run c2.json -q -o hard.json
expect "convert -o ./CONFIG" 1 "^pneudrive: \./c\.json: $SAME c\.json" "$BIN" convert c.json -o ./c.json
ln -s c.json "$W/c.svg"
expect "graph -o a link to CONFIG" 1 "^pneudrive: c\.svg: $SAME c\.json" "$BIN" graph c.json -o c.svg
rm -f "$W/c.svg"
ln -s tr.csv "$W/tr.png"
expect "plot --plot a link to the CSV" 1 "^pneudrive: tr\.png: $SAME tr\.csv" "$BIN" plot tr.csv --plot tr.png
rm -f "$W/link.json" "$W/hard.json" "$W/tr.png"

# ---- two outputs, one file (item 3): exit 1 before any work -------------------------
TWO='are one file, given for two outputs$'
expect "run -o X --report-json ./X" 1 "^pneudrive: run: out\.csv and \./out\.csv $TWO" "$BIN" run c.json -q -o out.csv --report-json ./out.csv
expect "run -o X --plot /abs/X" 1 "^pneudrive: run: p\.png and /.*/p\.png $TWO" "$BIN" run c.json -q -o p.png --plot "$W/p.png"
expect "run -o sub/../X --report-json X" 1 "^pneudrive: run: sub/\.\./r\.json and r\.json $TWO" "$BIN" run c.json -q -o sub/../r.json --report-json r.json
ln -s out.csv "$W/olink.csv"
expect "run -o LINK --report-json its target" 1 "^pneudrive: run: olink\.csv and out\.csv $TWO" "$BIN" run c.json -q -o olink.csv --report-json out.csv
rm -f "$W/olink.csv"
expect "sweep -o ./X --plot X" 1 "^pneudrive: sweep: \./s\.png and s\.png $TWO" "$BIN" sweep c.json --vary control.x_slow:300mm:310mm:2 -q -o ./s.png --plot s.png
for f in out.csv p.png r.json s.png; do
  [ -e "$W/$f" ] && fail "two outputs: $f was written"
done

# ---- -o on a symbolic link: the link is kept, the file it names is replaced ------------------
printf 'old\n' > "$W/sub/target.csv"
ln -s sub/target.csv "$W/link.csv"
ln -s sub/new.csv "$W/dangling.csv"
(cd "$W" && "$BIN" run c.json -q -o link.csv && "$BIN" run c.json -q -o dangling.csv) || fail "run -o LINK"
if [ -L "$W/link.csv" ] && [ -L "$W/dangling.csv" ] && head -1 "$W/sub/target.csv" | grep -q '^time_s,' &&
   head -1 "$W/sub/new.csv" | grep -q '^time_s,' && unchanged "run -o LINK"; then
  ok "run -o LINK: the links are kept, their targets (existing and new) written"
else
  fail "run -o LINK: $(ls -l "$W" "$W/sub" | tr '\n' ' ')"
fi
ln -s loop1.csv "$W/loop2.csv"
ln -s loop2.csv "$W/loop1.csv"
expect "run -o a link loop" 1 "^pneudrive: loop1\.csv: cannot write: Too many levels of symbolic links$" "$BIN" run c.json -q -o loop1.csv
rm -f "$W/link.csv" "$W/dangling.csv" "$W/loop1.csv" "$W/loop2.csv" "$W/sub/target.csv" "$W/sub/new.csv"

# ---- non-regular files: refused at once, a FIFO without a writer does not block (item 12) ---
mkfifo "$W/fifo.json" "$W/fifo.csv"
NOTREG='cannot read: it is a FIFO, not a regular file$'
expect "check FIFO" 1 "^pneudrive: fifo\.json: $NOTREG" "$BIN" check fifo.json
expect "run FIFO" 1 "^pneudrive: fifo\.json: $NOTREG" "$BIN" run fifo.json -q
expect "bench c.json FIFO" 1 "^pneudrive: fifo\.json: $NOTREG" "$BIN" bench --repeat 1 c.json fifo.json
expect "plot FIFO" 1 "^pneudrive: fifo\.csv: $NOTREG" "$BIN" plot fifo.csv --plot p.png
# shellcheck disable=SC2086
expect "fit --targets FIFO" 1 "^pneudrive: fifo\.json: $NOTREG" "$BIN" fit c.json --targets fifo.json $FREE
# shellcheck disable=SC2086
expect "fit --trace FIFO" 1 "^pneudrive: fifo\.csv: $NOTREG" "$BIN" fit c.json --trace fifo.csv $FREE
expect "check /dev/null" 1 "^pneudrive: /dev/null: cannot read: it is a character device, not a regular file$" "$BIN" check /dev/null
expect "check a directory" 1 "^pneudrive: sub: cannot read: it is a directory, not a regular file$" "$BIN" check sub
expect "run -o FIFO" 1 "^pneudrive: fifo\.csv: cannot write: it exists and is not a regular file$" "$BIN" run c.json -q -o fifo.csv
expect "graph FIFO" 1 "^pneudrive: fifo\.json: $NOTREG" "$BIN" graph fifo.json -o g.svg
expect "convert FIFO" 1 "^pneudrive: fifo\.json: $NOTREG" "$BIN" convert fifo.json -o new.json
expect "params --example FIFO" 1 "^pneudrive: fifo\.json: cannot write: it exists and is not a regular file$" "$BIN" params --example fifo.json
ln -s fifo.csv "$W/fifolink.csv"
expect "run -o a link to a FIFO" 1 "^pneudrive: fifolink\.csv: cannot write: it exists and is not a regular file$" "$BIN" run c.json -q -o fifolink.csv
rm -f "$W/fifo.json" "$W/fifo.csv" "$W/fifolink.csv" "$W/p.png"

# ---- the bound on trace rows (item 6): refused before the run, at once ---------------------
ROWS='gives [0-9e+.]+ trace rows over sim\.t_end = 1 s, more than sim\.max_rows = 1000000$'
expect "run --dt-out 1e-20" 1 "^pneudrive: after --set: sim\.dt_out: 1e-20 s $ROWS" "$BIN" run c.json -q -o out.csv --dt-out 1e-20
expect "run --dt-out 1e-7" 1 "^pneudrive: after --set: sim\.dt_out: 1e-07 s $ROWS" "$BIN" run c.json -q -o out.csv --dt-out 1e-7
expect "check --set sim.dt_out=1e-9" 1 "^pneudrive: after --set: sim\.dt_out: 1e-09 s $ROWS" "$BIN" check c.json --set sim.dt_out=1e-9
expect "bench --dt-cmp 1e-20" 1 "^pneudrive: c\.json: bench --dt-cmp 1e-20 s $ROWS" "$BIN" bench --repeat 1 --dt-cmp 1e-20 c.json
expect "run sim.max_rows=2000 at 5e-4 s" 1 "^pneudrive: after --set: sim\.dt_out: 0\.0005 s gives 2001 trace rows over sim\.t_end = 1 s, more than sim\.max_rows = 2000$" "$BIN" run c.json -q --dt-out 5e-4 --set sim.max_rows=2000
expect "sim.max_rows not whole" 1 "^pneudrive: after --set: sim\.max_rows: 10\.5 is not a whole number of rows$" "$BIN" check c.json --set sim.max_rows=10.5
[ -e "$W/out.csv" ] && fail "a refused run wrote out.csv"
# (without the dwell: the rows of a dwell past sim.t_end are counted as they come)
if (cd "$W" && "$BIN" run c.json -q --dt-out 5e-4 --set sim.max_rows=2001 --set control.dwell=0 -o out.csv); then
  ok "sim.max_rows=2001 at 5e-4 s runs ($(wc -l < "$W/out.csv") lines)"
else
  fail "sim.max_rows=2001 at 5e-4 s"
fi
start=$(date +%s)
if (cd "$W" && timeout 60 "$BIN" sweep c.json --vary sim.dt_out:1e-12:1e-11:2 -q -o s.csv) &&
   [ "$(grep -c 'more than sim\.max_rows = 1000000' "$W/s.csv")" -eq 2 ] &&
   [ $(($(date +%s) - start)) -lt 20 ]; then
  ok "sweep --vary sim.dt_out:1e-12:1e-11:2: both points fail at once, naming sim.max_rows"
else
  fail "sweep --vary sim.dt_out:1e-12:1e-11:2: $(cat "$W/s.csv" 2>/dev/null)"
fi
rm -f "$W/out.csv" "$W/s.csv"

# ---- stale temporary files: those of a dead pneudrive go, others stay (item 5) -------------
sh -c 'exit 0' &
dead=$!
wait $dead
printf 'partial' > "$W/.out.csv.pneudrive-$dead.AbCdEf"
printf 'partial' > "$W/.out.csv.pneudrive-$$.AbCdEf"
printf 'other' > "$W/.out.csv.XyZ123"
(cd "$W" && "$BIN" run c.json -q -o out.csv) || fail "run after a killed one"
if [ ! -e "$W/.out.csv.pneudrive-$dead.AbCdEf" ] && [ -e "$W/.out.csv.pneudrive-$$.AbCdEf" ] &&
   [ -e "$W/.out.csv.XyZ123" ]; then
  ok "stale temporary of dead pid $dead removed; that of live pid $$ and a foreign file kept"
else
  fail "stale temporaries: $(ls -A "$W" | tr '\n' ' ')"
fi
rm -f "$W/.out.csv.pneudrive-$$.AbCdEf" "$W/.out.csv.XyZ123" "$W/out.csv"

finish "all output and input identity cases passed"
