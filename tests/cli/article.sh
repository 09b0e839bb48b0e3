#!/bin/sh
# The article's drive is data (issue 23 item 3, docs/model.md "The article's drive as data"):
# data/netlist/program.json, circuit.json and proportional.json, compiled into the library.
#   - each is a parameter file that checks, and runs with the traces of a file without a netlist
#     of its level and strategy, byte for byte (the defaults are the article's drive);
#   - `pneudrive convert` of such a file writes exactly the data file's netlist;
#   - the program reads no data file at run time (run from a directory without data/, the
#     library holds the netlist text);
#   - the engine (src/circuit, src/solve) names none of the article's chambers, reservoirs or
#     parts: no string "P1".."P5", "Py", "Pm", "R1".."R3", "SA", "PLC" ("Pa" is the pascal's
#     unit string too, so the grep cannot tell the atmosphere's name from it).
# usage: sh article.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"

for v in program circuit proportional; do
  data=$SRC/data/netlist/$v.json
  case $v in
    program) ctl='' ;;
    circuit) ctl='"control": {"level": "circuit"},' ;;
    proportional) ctl='"control": {"strategy": "afe"},' ;;
  esac
  printf '{%s "_comment": "no netlist: the article'\''s drive of its level"}\n' "$ctl" > "$T/old.json"
  "$BIN" check "$data" > "$OUT" 2> "$ERR" && ok "$v: data/netlist/$v.json checks" \
    || fail "$v: data/netlist/$v.json does not check" "$ERR"
  if in_dir "$T" "$BIN" run "$T/old.json" -q -o "$T/a.csv" 2> "$ERR" \
      && in_dir "$T" "$BIN" run "$data" -q -o "$T/b.csv" 2>> "$ERR"; then
    cmp -s "$T/a.csv" "$T/b.csv" && ok "$v: the data file and a file without a netlist: identical traces" \
      || fail "$v: traces differ"
  else
    fail "$v: run failed" "$ERR"
  fi
  "$BIN" convert "$T/old.json" -o "$T/new.json" -q 2> "$ERR" || fail "$v: convert failed" "$ERR"
  grep '^ *{"name":' "$data" > "$T/want"
  grep '^ *{"name":' "$T/new.json" > "$T/got"
  if [ -s "$T/want" ] && cmp -s "$T/want" "$T/got"; then
    ok "$v: convert writes the data file's netlist ($(wc -l < "$T/want") components)"
  else
    fail "$v: convert's netlist is not data/netlist/$v.json's"
    diff "$T/want" "$T/got" | head -10
  fi
  "$BIN" run "$T/new.json" -q -o "$T/c.csv" 2> "$ERR" && cmp -s "$T/a.csv" "$T/c.csv" \
    && ok "$v: the converted file: identical traces" || fail "$v: converted traces differ" "$ERR"
done

# compiled in: the library's bytes hold the netlist text (and the runs above were made from a
# directory without data/)
lib=$(ls "$(dirname "$BIN")"/libpneudrive_core.so* 2>/dev/null | head -1)
if [ -n "$lib" ]; then
  grep -q '"name": "brake_vent", "type": "restriction"' "$lib" && ok "the netlists are in $(basename "$lib")" \
    || fail "no netlist text in $lib"
fi

hits=$(grep -rnE '"(P[1-5]|Py|Pm|R[1-3]|SA|PLC)"' "$SRC/src/circuit" "$SRC/src/solve")
[ -z "$hits" ] && ok "src/circuit, src/solve name none of the article's components" \
  || fail "the engine names the article's components: $hits"

finish
