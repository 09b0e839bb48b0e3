#!/bin/sh
# docs/plant.md carries the register maps `pneudrive plant CONFIG --map` prints for
# examples/paper.json, examples/paper_circuit.json and examples/afe.json, each between the lines
# "<!-- pneudrive plant examples/NAME --map -->" and "<!-- end of map -->"; fail if either is
# out of date.
# usage: sh plant_map.sh PNEUDRIVE SOURCE_DIR
set -u
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
for name in paper.json paper_circuit.json afe.json; do
  "$1" plant "$2/examples/$name" --map > "$T/map.md" || { echo "FAIL plant --map $name"; exit 1; }
  awk -v m="<!-- pneudrive plant examples/$name --map -->" '
    $0 == m { on = 1; next } on && $0 == "<!-- end of map -->" { on = 0 } on' \
    "$2/docs/plant.md" > "$T/doc.md"
  if cmp -s "$T/map.md" "$T/doc.md"; then
    echo "ok   docs/plant.md has the map of examples/$name"
  else
    diff "$T/doc.md" "$T/map.md" | head -20
    echo "FAIL docs/plant.md: the map of examples/$name is out of date: replace it with the" \
         "output of build/pneudrive plant examples/$name --map"
    fails=$((fails + 1))
  fi
done
exit $fails
