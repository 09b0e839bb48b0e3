#!/bin/sh
# docs/plant.md carries the register maps `pneudrive plant CONFIG --map` prints for
# examples/paper.json, examples/paper_circuit.json and examples/afe.json, each between the lines
# "<!-- pneudrive plant examples/NAME --map -->" and "<!-- end of map -->"; fail if either is
# out of date.
# usage: sh plant_map.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
for name in paper.json paper_circuit.json afe.json; do
  "$BIN" plant "$SRC/examples/$name" --map > "$T/map.md" || { fail "plant --map $name"; finish; }
  awk -v m="<!-- pneudrive plant examples/$name --map -->" '
    $0 == m { on = 1; next } on && $0 == "<!-- end of map -->" { on = 0 } on' \
    "$SRC/docs/plant.md" > "$T/doc.md"
  if cmp -s "$T/map.md" "$T/doc.md"; then
    ok "docs/plant.md has the map of examples/$name"
  else
    diff "$T/doc.md" "$T/map.md" | head -20
    fail "docs/plant.md: the map of examples/$name is out of date: replace it with the output of build/pneudrive plant examples/$name --map"
  fi
done
finish
