#!/bin/sh
# CLI: step programs and switches as a user writes them (docs/parts.md §3-4).
#   - examples/paper_sequence.json, the article's A/B/C/D program as a step program driving the
#     PLC's inputs, gives the report of examples/paper.json line for line (its events, its five
#     stages, its stop and judgement; the first line names the file) and the same trace
#     (every column of paper.json's CSV byte for byte; the program's own sig_SEQ_* columns are
#     extra);
#   - `convert` keeps the program: the converted file runs to the same trace byte for byte;
#   - tests/data/switches.json: the trace has a column per signal (sig_LS1_out, sig_PS1_out,
#     sig_SEQ_Y1), and PS1's column switches 0 -> 1 -> 0 (on at 3 bar, off at 2 bar).
# usage: sh sequence.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"

in_dir "$T" "$BIN" run "$SRC/examples/paper.json" --report -o "$T/a.csv" > "$T/a.txt" 2> "$ERR" \
  || fail "run paper.json" "$ERR"
in_dir "$T" "$BIN" run "$SRC/examples/paper_sequence.json" --report -o "$T/b.csv" > "$T/b.txt" \
  2> "$ERR" || fail "run paper_sequence.json" "$ERR"
tail -n +2 "$T/a.txt" | grep -v '^  wrote' > "$T/a.rep"
tail -n +2 "$T/b.txt" | grep -v '^  wrote' > "$T/b.rep"
if cmp -s "$T/a.rep" "$T/b.rep" && [ -s "$T/a.rep" ]; then
  ok "paper_sequence.json: the report of paper.json ($(wc -l < "$T/a.rep") lines)"
else
  diff "$T/a.rep" "$T/b.rep" | head -10
  fail "paper_sequence.json: its report differs from paper.json's"
fi
# the columns of paper.json's trace, taken by name from the program's
ncol=$(head -1 "$T/a.csv" | tr ',' '\n' | wc -l)
cut -d, -f1-"$ncol" "$T/b.csv" > "$T/b.cut"
if cmp -s "$T/a.csv" "$T/b.cut"; then
  ok "paper_sequence.json: paper.json's $ncol columns byte for byte"
else
  fail "paper_sequence.json: its trace differs from paper.json's"
fi
head -1 "$T/b.csv" | grep -q ',sig_SEQ_supply,sig_SEQ_drain_fast,' \
  && ok "the program's outputs are columns" || fail "no sig_SEQ_* columns: $(head -1 "$T/b.csv")"

# convert keeps the program
in_dir "$T" "$BIN" convert "$SRC/examples/paper_sequence.json" -o "$T/conv.json" 2> "$ERR" \
  || fail "convert paper_sequence.json" "$ERR"
in_dir "$T" "$BIN" run "$T/conv.json" -q -o "$T/c.csv" 2> "$ERR" || fail "run converted" "$ERR"
cmp -s "$T/b.csv" "$T/c.csv" && ok "convert: the same program, the same trace" \
  || fail "convert: the converted program runs differently"

# the switches' columns
in_dir "$T" "$BIN" run "$SRC/tests/data/switches.json" -q -o "$T/s.csv" 2> "$ERR"
rc=$?
[ "$rc" -eq 3 ] || fail "switches.json: exit $rc, expected 3 (the program shuts the supply: not stopped braked)" "$ERR"
hdr=$(head -1 "$T/s.csv")
for c in sig_LS1_out sig_PS1_out sig_SEQ_Y1; do
  case ",$hdr," in *",$c,"*) ok "switches.json: column $c" ;; *) fail "switches.json: no column $c" ;; esac
done
col=$(printf '%s\n' "$hdr" | tr ',' '\n' | grep -n '^sig_PS1_out$' | cut -d: -f1)
seq=$(tail -n +2 "$T/s.csv" | cut -d, -f"$col" | uniq | tr '\n' ' ')
[ "$seq" = "0 1 0 " ] && ok "switches.json: PS1 switches on and off again ($seq)" \
  || fail "switches.json: PS1's column runs $seq, expected 0 1 0"
finish
