#!/bin/sh
# CLI: `pneudrive convert OLD -o NEW` (issue 10). An old-form file (no netlist section) gets the
# reference netlist of its level written out: NEW loads, names every chamber and restriction of
# that level, and simulates exactly as OLD does (byte-identical traces); a file that has a
# netlist gets the instance form (issue 23: components of the groups kept for old files carry
# their parameters inline), with identical traces, and converts to itself; a part's port (a
# spool's face) is kept; -o OLD itself is refused (exit 1, one line, OLD
# unchanged); a bad OLD gives its located error and writes nothing; nothing else is left behind.
# usage: sh convert.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"

for level in program circuit; do
  old=$T/old_$level.json
  new=$T/new_$level.json
  printf '{\n  "_comment": "an old-form file",\n  "control": {"level": "%s"},\n  "cylinder": {"bore": "40 mm"}\n}\n' "$level" > "$old"
  if ! "$BIN" convert "$old" -o "$new" > "$T/out" 2> "$T/err"; then
    fail "$level: convert failed: $(cat "$T/err")"
    continue
  fi
  grep -q "reference netlist" "$T/out" || fail "$level: no message: $(cat "$T/out")"
  n=$(grep -c '"name":' "$new")
  want=21; [ $level = circuit ] && want=25 # with the reservoirs Pm and Pa, the parts R1, R2, R3, SA, PLC (and DD)
  if [ $level = circuit ]; then # the pressure sensor ДД, reading the chambers its ports name
    grep -q '"name": "DD", "type": "pressure_sensor", "a": "P3", "b": "P4"' "$new" \
      && ok "circuit: the ДД with its ports" || fail "circuit: no ДД part {DD, P3, P4}"
  fi
  for part in '"name": "R1", "type": "sensor_valve"' '"name": "R2", "type": "main_valve"' \
      '"name": "R3", "type": "brake_valve"' '"name": "SA", "type": "jet_sensor"' '"name": "PLC", "type": "plc"'; do
    grep -q "$part" "$new" || fail "$level: no part {$part}"
  done
  [ "$n" -eq "$want" ] && ok "$level: $n components written out" || fail "$level: $n components, expected $want"
  grep -q '"_comment": "an old-form file"' "$new" && grep -q '"bore": "40 mm"' "$new" \
    && ok "$level: comments and unit strings kept" || fail "$level: content not kept"
  "$BIN" check "$new" > /dev/null 2>&1 || fail "$level: converted file does not check"
  "$BIN" run "$old" -q -o "$T/a.csv" && "$BIN" run "$new" -q -o "$T/b.csv" \
    && cmp -s "$T/a.csv" "$T/b.csv" && ok "$level: identical traces" || fail "$level: traces differ"
done

# a file with a netlist that joins the old built-in reservoirs Pm, Pa without declaring them
# and whose components use the groups kept for old files (valve.muffler1-4, valve.dr1/dr2,
# line.feed ...): rewritten with its netlist, the two reservoirs declared first (the
# compatibility rule, src/circuit/reservoir.c) and those components with their parameters inline
# (the instance form, issue 23), the groups gone from the file; the same traces (both solvers for
# the 3 m drive); converting the result again keeps it as it is
"$BIN" convert "$SRC/examples/paper_mufflers.json" -o "$T/m.json" > "$T/out" 2>&1 || fail "mufflers: convert failed"
cp "$T/out" "$T/out.1"
grep -q "reservoirs Pm, Pa it joins declared" "$T/out" && grep -q "its netlist's components carry their parameters inline" "$T/out" \
  && grep -q '"dr2"' "$T/m.json" && ok "a netlist is kept, in the instance form" \
  || fail "netlist not kept: $(cat "$T/out")"
grep -q '{"name": "Pm", "type": "reservoir"}' "$T/m.json" && grep -q '{"name": "Pa", "type": "atmosphere"}' "$T/m.json" \
  && ok "mufflers: reservoirs Pm, Pa declared" || fail "mufflers: reservoirs not declared: $(grep -n '"P[ma]"' "$T/m.json")"
n=$(grep -c '"params": {' "$T/m.json")
[ "$n" -eq 4 ] && ok "mufflers: 4 components inline (muffler1, muffler2, dr1, dr2)" \
  || fail "mufflers: $n components inline, expected 4"
"$BIN" run "$SRC/examples/paper_mufflers.json" -q -o "$T/a.csv" && "$BIN" run "$T/m.json" -q -o "$T/b.csv" \
  && cmp -s "$T/a.csv" "$T/b.csv" && ok "mufflers: identical traces" || fail "mufflers: traces differ"
"$BIN" convert "$T/m.json" -o "$T/m2.json" > "$T/out" 2>&1 && grep -q "had a netlist section already" "$T/out" \
  && cmp -s "$T/m.json" "$T/m2.json" && ok "mufflers: converting again changes nothing" \
  || fail "mufflers: a second convert changed it: $(cat "$T/out")"
"$BIN" convert "$SRC/examples/long_stroke.json" -o "$T/m.json" > "$T/out" 2>&1 || fail "long stroke: convert failed"
if grep -q '"line": {' "$T/m.json" || grep -q '"feed": {' "$T/m.json"; then
  fail "long stroke: the groups line.feed, line.drain are still in the file"
else
  ok "long stroke: line.feed, line.drain left the file"
fi
for solver in bdf rk45; do
  "$BIN" run "$SRC/examples/long_stroke.json" -q -o "$T/a.csv" --set sim.solver=$solver \
    && "$BIN" run "$T/m.json" -q -o "$T/b.csv" --set sim.solver=$solver \
    && cmp -s "$T/a.csv" "$T/b.csv" && ok "long stroke ($solver): identical traces" \
    || fail "long stroke ($solver): traces differ"
done
grep -q "the parts it had implicitly written out" "$T/out.1" && grep -q '"name": "R2", "type": "main_valve"' "$T/m.json" \
  && ok "mufflers: its parts written out" || fail "mufflers: parts not written out: $(cat "$T/out.1")"
for ex in paper_mufflers paper_circuit afe long_stroke; do
  "$BIN" convert "$SRC/examples/$ex.json" -o "$T/m.json" -q || fail "$ex: convert failed"
  "$BIN" run "$SRC/examples/$ex.json" -q -o "$T/a.csv" && "$BIN" run "$T/m.json" -q -o "$T/b.csv" \
    && cmp -s "$T/a.csv" "$T/b.csv" && ok "$ex: identical traces with its reservoirs and parts declared" || fail "$ex: traces differ"
done

# a part whose spool's face is a port of it (Р3's pilot face "a", the circuit level): convert
# keeps the port, and the drive is the example's (the port names the chamber its role gives)
python3 - "$SRC/examples/paper_circuit.json" "$T/m.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["netlist"].append({"name": "R3", "type": "brake_valve", "a": "Py"})
json.dump(d, open(sys.argv[2], "w"), indent=2)
PY
"$BIN" convert "$T/m.json" -o "$T/m2.json" -q && grep -q '"name": "R3", "type": "brake_valve", "a": "Py"' "$T/m2.json" \
  && ok "a part's port kept" || fail "a part's port not kept: $(grep -n R3 "$T/m2.json")"
"$BIN" run "$SRC/examples/paper_circuit.json" -q -o "$T/a.csv" && "$BIN" run "$T/m2.json" -q -o "$T/b.csv" \
  && cmp -s "$T/a.csv" "$T/b.csv" && ok "R3 with its pilot face named: identical traces" \
  || fail "R3 with its pilot face named: traces differ"

# a body carrying its own cylinder (bore, rod, stroke, dead lengths: issue 23 item 2) beside the
# article's carriage, whose geometry stays the drive's cylinder.* (the old files' names): convert
# keeps the sled's cylinder as written, the traces are identical (the sled's columns included),
# and converting again changes nothing
"$BIN" convert "$SRC/examples/paper.json" -o "$T/m2.json" -q || fail "own cylinder: paper.json: convert failed"
python3 - "$T/m2.json" "$T/m.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["cylinder"] = {"bore": "40 mm"}
d["netlist"] += [
    {"name": "Q1", "type": "chamber", "volume": "sled.side1"},
    {"name": "Q2", "type": "chamber", "volume": "sled.side2"},
    {"name": "fill", "type": "restriction", "a": "Pm", "b": "Q1", "params": "valve.supply", "open": "open"},
    {"name": "carriage", "type": "body", "a": "P1", "b": "P2", "params": "carriage"},
    {"name": "sled", "type": "body", "a": "Q1", "b": "Q2",
     "params": {"mass": "2 kg", "F_coulomb": "1 N", "F_static": "1 N", "k_visc": "400 N.s/m",
                "bore": "32 mm", "rod": "12 mm", "stroke": "0.25 m", "x01": "5 mm", "x02": "12 mm"}}]
json.dump(d, open(sys.argv[2], "w"), indent=2)
PY
"$BIN" convert "$T/m.json" -o "$T/m2.json" -q 2> "$T/err" || fail "own cylinder: convert failed: $(cat "$T/err")"
grep -q '"rod": "12 mm"' "$T/m2.json" && grep -q '"bore": "32 mm"' "$T/m2.json" \
  && ok "own cylinder: the sled's geometry kept" || fail "own cylinder: geometry lost: $(grep -n sled "$T/m2.json")"
"$BIN" run "$T/m.json" -q -o "$T/a.csv" && "$BIN" run "$T/m2.json" -q -o "$T/b.csv" \
  && head -1 "$T/a.csv" | grep -q x_sled_m && cmp -s "$T/a.csv" "$T/b.csv" \
  && ok "own cylinder: identical traces" || fail "own cylinder: traces differ"
"$BIN" convert "$T/m2.json" -o "$T/m.json" -q && "$BIN" run "$T/m.json" -q -o "$T/b.csv" \
  && cmp -s "$T/a.csv" "$T/b.csv" && ok "own cylinder: converted again, identical traces" \
  || fail "own cylinder: a second convert changed the traces"

# a second brake on its own body (channel volume NAME.channel) and a PLC and jet sensor naming
# the body they read by their port a (issue 23 items 3-4): convert keeps both, identical traces
"$BIN" convert "$SRC/examples/paper_circuit.json" -o "$T/m2.json" -q || fail "brakes: convert failed"
python3 - "$T/m2.json" "$T/m.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for c in d["netlist"]:
    if c["type"] in ("plc", "jet_sensor"):
        c["a"] = "carriage"
d["netlist"] += [
    {"name": "Q1", "type": "chamber", "volume": "sled.side1"},
    {"name": "Q2", "type": "chamber", "volume": "sled.side2"},
    {"name": "Q5", "type": "chamber", "volume": "pads.channel"},
    {"name": "fill", "type": "restriction", "a": "Pm", "b": "Q1", "params": "valve.supply", "open": "open"},
    {"name": "q5", "type": "restriction", "a": "Pm", "b": "Q5", "params": "valve.supply", "open": "open"},
    {"name": "carriage", "type": "body", "a": "P1", "b": "P2", "params": "carriage"},
    {"name": "sled", "type": "body", "a": "Q1", "b": "Q2", "params": {"mass": "2 kg", "bore": "20 mm"}},
    {"name": "brake", "type": "brake", "a": "P5", "b": "carriage", "params": "brake"},
    {"name": "pads", "type": "brake", "a": "Q5", "b": "sled", "params": {"k_t": "0.3"}}]
json.dump(d, open(sys.argv[2], "w"), indent=2)
PY
"$BIN" convert "$T/m.json" -o "$T/m2.json" -q 2> "$T/err" || fail "brakes: convert failed: $(cat "$T/err")"
grep -q '"name": "pads", "type": "brake", "a": "Q5", "b": "sled"' "$T/m2.json" \
  && grep -q '"type": "plc", "a": "carriage"' "$T/m2.json" \
  && ok "brakes: the second brake and the PLC's body kept" \
  || fail "brakes: lost: $(grep -n 'pads\|plc' "$T/m2.json")"
"$BIN" run "$T/m.json" -q -o "$T/a.csv" && "$BIN" run "$T/m2.json" -q -o "$T/b.csv" \
  && head -1 "$T/a.csv" | grep -q F_brake_pads_N && cmp -s "$T/a.csv" "$T/b.csv" \
  && ok "brakes: identical traces" || fail "brakes: traces differ"

# -o the input itself: refused, input unchanged
cp "$T/old_program.json" "$T/same.json"
cp "$T/same.json" "$T/same.ref"
if refused "onto its input" 1 '' "$BIN" convert "$T/same.json" -o "$T/same.json"; then
  if [ -s "$T/out" ]; then fail "onto its input: stdout: $(cat "$T/out")"
  elif ! cmp -s "$T/same.json" "$T/same.ref"; then fail "onto its input: the input was changed"
  else ok "convert onto its input refused: $(cat "$T/err")"; fi
fi

# a bad input: its located error, nothing written
printf '{"netlist": [{"name": "P1", "type": "chamber"}]}\n' > "$T/bad.json"
if refused "bad input" 1 'bad\.json:1:14: netlist\.P1: chamber without a volume' \
    "$BIN" convert "$T/bad.json" -o "$T/bad_new.json"; then
  [ ! -e "$T/bad_new.json" ] && ok "bad input: $(cat "$T/err")" || fail "bad input: bad_new.json was written"
fi

# no temporary files left
left=$(ls -A "$T" | grep -v -E '^(old_|new_|a\.csv|b\.csv|m2?\.json|same\.|bad\.json|out|out\.1|err)' || true)
[ -z "$left" ] && ok "nothing else left" || fail "left behind: $left"
finish
