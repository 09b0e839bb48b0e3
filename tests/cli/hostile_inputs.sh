#!/bin/sh
# CLI: hostile inputs beyond `run in.json` (bad_inputs.tsv covers those), issue 11 items 7-10, 12:
#   - file names and option values with newlines, control characters or bytes that are not
#     UTF-8 are echoed escaped: every error is ONE line;
#   - a config name or --title that is not UTF-8 (or holds PLplot's escape '#') still plots, and
#     nothing of PLplot's own output reaches stdout or stderr;
#   - plot refuses nan/inf in a trace, fit --trace a header with a column twice, a targets file
#     a reciprocal unit: one located line each;
#   - a 60 MB configuration of 20 million "[]" in a comment (and a 4 MiB one just below the size
#     limit, all values) is refused fast and within bounded memory (ulimit -v);
#   - --keep-partial on a full file system prints one line (tmpfs, when run as root).
# usage: sh hostile_inputs.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
MNT=
at_exit 'if [ -n "$MNT" ]; then umount "$MNT" 2>/dev/null; fi'
cd "$T" || exit 1
NL='
'

# expect NAME STATUS REGEX COMMAND...: exit STATUS, stderr exactly one line matching REGEX.
expect() { refused "$@" && ok "$1: $(cat "$ERR")"; }

# expect_quiet NAME COMMAND...: exit 0, nothing on stderr (PLplot's output kept to itself).
expect_quiet() {
  name=$1
  shift
  "$@" > out 2> err
  got=$?
  if [ "$got" -ne 0 ]; then fail "$name: exit $got, expected 0" err; return; fi
  if [ -s err ]; then fail "$name: stderr is not empty" err; return; fi
  if grep -q PLPLOT out; then fail "$name: PLplot printed on stdout: $(head -c 200 out)" err; return; fi
  ok "$name"
}

cp "$SRC/examples/paper.json" paper.json

# ---- item 8: escaped echoes -------------------------------------------------------------
expect "run_name_with_newline" 1 '^pneudrive: a\\nb\.json: cannot open: No such file or directory$' \
  "$BIN" run "a${NL}b.json" -o o.csv
expect "check_name_with_newline" 1 '^pneudrive: a\\nb\.json: cannot open: No such file or directory$' \
  "$BIN" check "a${NL}b.json"
expect "check_name_not_utf8" 1 '^pneudrive: a\\xFF\\xFEb\.json: cannot open: No such file or directory$' \
  "$BIN" check "$(printf 'a\377\376b.json')"
expect "check_name_with_escape_and_cr" 1 '^pneudrive: a\\x1B\[2Jb\\r\.json: cannot open: No such file or directory$' \
  "$BIN" check "$(printf 'a\033[2Jb\r.json')"
expect "solver_with_newline" 2 '^pneudrive: --solver: "bd\\nf" is not one of bdf\|rk45$' \
  "$BIN" run paper.json -o o.csv --solver "bd${NL}f"
expect "output_with_newline" 1 '^pneudrive: no\\ndir/x\.csv: cannot write: no\\ndir: No such file or directory$' \
  "$BIN" run paper.json -o "no${NL}dir/x.csv"
expect "plot_output_with_newline" 1 '^pneudrive: no\\ndir/p\.png: cannot write: no\\ndir: No such file or directory$' \
  "$BIN" run paper.json -o o.csv --plot "no${NL}dir/p.png"
expect "set_with_newline" 1 '^pneudrive: --set a\\nb: unknown key$' \
  "$BIN" check paper.json --set "a${NL}b=1"
expect "unknown_option_with_newline" 2 '^pneudrive: run: unknown option "--x\\ny" \(try pneudrive run --help\)$' \
  "$BIN" run paper.json "--x${NL}y"

# ---- item 8: PLplot's output stays to itself ----------------------------------------------
bad=$(printf 'p\377\376#x%s.json' "$NL")
cp paper.json "$bad"
expect_quiet "plot_config_name_not_utf8" "$BIN" run "$bad" -o t.csv --plot t.png -q
[ -s t.png ] && ok "plot_config_name_not_utf8 wrote the PNG" || fail "plot_config_name_not_utf8: no PNG" err
expect_quiet "plot_title_not_utf8" "$BIN" plot t.csv --plot t2.svg -q --title "$(printf 'bad\377 #u #[0x41] %s' "$NL")"
[ -s t2.svg ] && ok "plot_title_not_utf8 wrote the SVG" || fail "plot_title_not_utf8: no SVG" err
expect_quiet "plot_csv_name_not_utf8" "$BIN" plot t.csv --plot t3.pdf -q

# ---- item 10: accepted bad input -----------------------------------------------------------
printf 'time_s,x_m,v_m_s\n0,0,0\n0.1,nan,1\n0.2,0.1,1\n' > nan.csv
expect "plot_nan" 1 '^pneudrive: nan\.csv:3:5: column x_m: "nan" is not a finite number$' \
  "$BIN" plot nan.csv --plot n.png
printf 'time_s,x_m,v_m_s\n0,0,0\n0.1,0.1,1\n0.2,0.1,-Infinity\n' > inf.csv
expect "plot_inf" 1 '^pneudrive: inf\.csv:4:9: column v_m_s: "-Infinity" is not a finite number$' \
  "$BIN" plot inf.csv --plot n.png
printf 'time_s,x_m,v_m_s\n0,0,0\n0.1,1e999,1\n' > ovf.csv
expect "plot_overflow" 1 '^pneudrive: ovf\.csv:3:5: column x_m: "1e999" is not a finite number$' \
  "$BIN" plot ovf.csv --plot n.png
printf 'time_s,x_m,x_m\n0,0,0\n0.1,0.1,0.1\n0.2,0.2,0.2\n' > dup.csv
expect "fit_trace_duplicate_column" 1 '^pneudrive: dup\.csv:1:12: column "x_m" appears twice \(first at 8\)$' \
  "$BIN" fit paper.json --free valve.supply.d:5mm:7mm --trace dup.csv -o f.json
printf 'time_s,p1_Pa,x_m,p1_Pa\n0,1e5,0,1e5\n0.1,2e5,0.1,2e5\n' > dup2.csv
expect "fit_trace_duplicate_column_apart" 1 '^pneudrive: dup2\.csv:1:18: column "p1_Pa" appears twice \(first at 8\)$' \
  "$BIN" fit paper.json --free valve.supply.d:5mm:7mm --trace dup2.csv -o f.json
expect "plot_duplicate_column" 1 '^pneudrive: dup\.csv:1:12: column "x_m" appears twice$' \
  "$BIN" plot dup.csv --plot n.png

# ---- item 7: reciprocal units in a targets file ------------------------------------------
printf '{"targets": [\n  {"feature": "steady.v_mean_m_s", "value": "2 s/m", "tol": "0.05 m/s"}]}\n' > tg.json
expect "targets_reciprocal_speed" 1 '^pneudrive: tg\.json:2:36: targets\[0\]\.value \(m/s\): unit "s/m" is the reciprocal of m/s \(a speed\); expected a unit convertible to m/s$' \
  "$BIN" fit paper.json --free valve.supply.d:5mm:7mm --targets tg.json -o f.json
expect "free_range_reciprocal" 1 'unit "mm\^-1" is the reciprocal of m' \
  "$BIN" fit paper.json --free valve.supply.d:5mm^-1:7mm --targets tg.json -o f.json

# ---- item 12: bounded parse cost -----------------------------------------------------------
# 60 MB: 20 million "[]" in a comment; refused by size without reading it all. The ulimit is
# far below what parsing it took (2.7 GB) and above the program's own needs (~30 MB mapped).
{ printf '{"_c": ['; yes '[],' | head -c 80000000 | tr -d '\n'; printf '[]]}\n'; } > big.json
limit=300000
# A sanitizer build (ASan reserves terabytes of shadow address space) cannot start at all under
# ulimit -v: there the memory bound is not checked, only the exit status, message and time.
LIM="ulimit -v $limit"
# limited COMMAND...: COMMAND under the memory limit $LIM
limited() { ( $LIM 2>/dev/null; exec "$@" ); }
if ! limited "$BIN" --version >/dev/null 2>&1; then
  echo "note: this build cannot run under ulimit -v $limit (sanitizer?); memory bound not checked"
  LIM=":"
fi
# parse_cost NAME ERE FILE: `check FILE` under the limit is refused (exit 1, one line matching
# ERE) within 5 s
parse_cost() {
  start=$(date +%s)
  refused "$1" 1 "$2" limited "$BIN" check "$3" || return
  secs=$(( $(date +%s) - start ))
  if [ "$secs" -gt 5 ]; then fail "$1: took $secs s" err
  else ok "$1 ($(wc -c < "$3") bytes, ${secs} s, limit: $LIM): $(cat err)"; fi
}
parse_cost parse_cost_60MB '^pneudrive: big\.json: larger than 4 MiB; not a parameter file$' big.json
# 4 MiB less a little, all values: refused by the value count before jansson allocates them
{ printf '{"_c": ['; yes '[],' | head -c 5600000 | tr -d '\n' | head -c 4190000; printf '[]]}\n'; } > many.json
parse_cost parse_cost_4MiB_values '^pneudrive: many\.json:1:150003: more than 100000 values' many.json
# a targets file of many values: the same bound
{ printf '{"targets": ['; yes '[],' | head -c 3000000 | tr -d '\n'; printf '[]]}\n'; } > tmany.json
limited "$BIN" fit paper.json --free valve.supply.d:5mm:7mm --targets tmany.json -o f.json > out 2> err
if [ "$(wc -l < err)" -eq 1 ] && grep -Eq '^pneudrive: tmany\.json:1:[0-9]+: more than 100000 values; not a targets file$' err; then
  ok "parse_cost_targets: $(cat err)"
else fail "parse_cost_targets" err; fi
rm -f big.json many.json tmany.json

# ---- item 8: --keep-partial on a full file system: one line -------------------------------
if [ "$(id -u)" -eq 0 ] && mkdir full && mount -t tmpfs -o size=16k tmpfs full 2>/dev/null; then
  # shellcheck disable=SC2034 # read by the at_exit command
  MNT=$T/full
  expect "keep_partial_full_disk" 1 'the step budget sim\.max_steps = 300 is used up.*; the partial trace was not kept: .*No space left on device$' \
    "$BIN" run paper.json -o full/o.csv --keep-partial --set sim.max_steps=300
  left=$(ls -A full)
  [ -z "$left" ] && ok "keep_partial_full_disk left nothing" || fail "keep_partial_full_disk left: $left" err
else
  echo "skip keep_partial_full_disk: needs root to mount a small tmpfs"
fi

finish "all hostile-input checks passed"
