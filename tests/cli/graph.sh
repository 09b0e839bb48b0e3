#!/bin/sh
# CLI: pneudrive graph draws the netlist of both reference examples and of paper_mufflers.json
# (check valves and mufflers).
#   - .dot: one node line "c<i> [" per component and one edge line "c<i> -> c<j> [" per link, as
#     many as the "wrote FILE (N components, M links)" line counts from the netlist API, plus
#     one legend node;
#   - .svg: a well-formed XML document (python3's parser) with one node group per component
#     (+ the legend) and one edge group per link, every component's name a text of it;
#   - .png: the PNG signature and a width and height between 400 and 10000 pixels;
#   - --set changes what is drawn (the level in the title); an existing file is replaced;
#   - bad cases (unknown extension, unwritable directory, the output is the input, a bad
#     --set, Graphviz unable to lay out (no plugins: GVBINDIR of an empty directory), no -o):
#     the documented exit status, one line on stderr, nothing on stdout, no file created, an
#     existing one left byte for byte, no temporary file left.
# usage: sh graph.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"

for ex in paper paper_circuit paper_mufflers; do
  CFG=$SRC/examples/$ex.json
  # DOT: counted against the netlist API's counts in the "wrote" line
  if "$BIN" graph "$CFG" -o "$T/$ex.dot" >"$T/out" 2>"$T/err" && [ ! -s "$T/err" ]; then
    n=$(sed -n 's/.*wrote .* (\([0-9]*\) components, \([0-9]*\) links).*/\1/p' "$T/out")
    m=$(sed -n 's/.*wrote .* (\([0-9]*\) components, \([0-9]*\) links).*/\2/p' "$T/out")
    nodes=$(grep -c '^  c[0-9][0-9]* \[' "$T/$ex.dot")
    edges=$(grep -c '^  c[0-9][0-9]* -> c[0-9][0-9]* \[' "$T/$ex.dot")
    legend=$(grep -c 'legend \[shape=plain' "$T/$ex.dot")
    [ -n "$n" ] && [ "$n" -gt 10 ] && [ "$nodes" -eq "$n" ] && [ "$legend" -eq 1 ] &&
      ok "$ex.dot: $nodes nodes for $n components, and a legend" ||
      fail "$ex.dot: $nodes nodes, $legend legends for '$n' components: $(cat "$T/out")"
    [ -n "$m" ] && [ "$edges" -eq "$m" ] && ok "$ex.dot: $edges edges for $m links" ||
      fail "$ex.dot: $edges edges for '$m' links"
    # node ids are c0 .. c(n-1), each once
    ids=$(sed -n 's/^  c\([0-9][0-9]*\) \[.*/\1/p' "$T/$ex.dot" | sort -n | uniq | tr '\n' ' ')
    want=$(awk -v n="$n" 'BEGIN { for (i = 0; i < n; i++) printf "%d ", i }')
    [ "$ids" = "$want" ] && ok "$ex.dot: node ids c0..c$((n - 1)) once each" ||
      fail "$ex.dot: node ids $ids"
    grep -q 'class=gas' "$T/$ex.dot" && grep -q 'class=mech, color="[^"]*:invis:' "$T/$ex.dot" &&
      grep -q 'class=signal, constraint=false, style=dashed' "$T/$ex.dot" &&
      ok "$ex.dot: gas solid, mechanical double, signal dashed" || fail "$ex.dot: link styles"
  else
    fail "$ex.dot: exit or stderr: $(cat "$T/err")"; n=0; m=0
  fi
  # SVG: well-formed, one group per node and edge, every name drawn
  sed -n 's/^  c[0-9][0-9]* \[.*<B>\([^<]*\)<\/B>.*/\1/p' "$T/$ex.dot" > "$T/names"
  if "$BIN" graph "$CFG" -o "$T/$ex.svg" -q >"$T/out" 2>"$T/err" && [ ! -s "$T/err" ] &&
     [ ! -s "$T/out" ]; then
    if python3 - "$T/$ex.svg" "$T/names" "$n" "$m" >"$T/py" 2>&1 <<'EOF'
import sys
import xml.etree.ElementTree as ET
svg, names, n, m = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
root = ET.parse(svg).getroot()  # raises on malformed XML
ns = "{http://www.w3.org/2000/svg}"
assert root.tag == ns + "svg", root.tag
ids = [g.get("id", "") for g in root.iter(ns + "g")]  # node1.., edge1.. (the class is the link's)
nodes = sum(1 for i in ids if i.startswith("node"))
edges = sum(1 for i in ids if i.startswith("edge"))
assert nodes == n + 1, ("nodes", nodes, n + 1)
assert edges == m, ("edges", edges, m)
texts = {t.text for t in root.iter(ns + "text")}
missing = [x for x in open(names).read().split("\n") if x and x not in texts]
assert not missing, ("names not drawn", missing)
print(len(texts), "texts")
EOF
    then ok "$ex.svg: well-formed XML, $((n + 1)) node and $m edge groups, all $(wc -l < "$T/names") names"
    else fail "$ex.svg: $(tr '\n' ' ' < "$T/py" | tail -c 300)"; fi
  else
    fail "$ex.svg: exit, stdout or stderr: $(cat "$T/out" "$T/err")"
  fi
  # PNG: signature and a sane size (IHDR width and height, big-endian at bytes 16..23)
  if "$BIN" graph "$CFG" -o "$T/$ex.png" -q 2>"$T/err" && [ ! -s "$T/err" ]; then
    size=$(png_size "$T/$ex.png") || size="0 0"
    w=${size% *} h=${size#* }
    [ "$w" -ge 400 ] && [ "$w" -le 10000 ] && [ "$h" -ge 400 ] && [ "$h" -le 10000 ] &&
      ok "$ex.png: PNG, ${w}x${h} px" ||
      fail "$ex.png: signature $(head -c 8 "$T/$ex.png" | od -An -tx1 | tr -d ' \n'), ${w}x${h}"
  else
    fail "$ex.png: $(cat "$T/err")"
  fi
done

# --set changes the drawing: paper.json at the circuit level; an existing file is replaced
printf 'old\n' > "$T/set.dot"
"$BIN" graph "$SRC/examples/paper.json" --set control.level=circuit -o "$T/set.dot" -q 2>"$T/err" &&
  grep -q '(circuit level)' "$T/set.dot" && ! grep -q '^old$' "$T/set.dot" &&
  [ "$(grep -c '^  c[0-9][0-9]* \[' "$T/set.dot")" -gt "$(grep -c '^  c[0-9][0-9]* \[' "$T/paper.dot")" ] &&
  ok "--set control.level=circuit: the circuit-level netlist, the old file replaced" ||
  fail "--set: $(cat "$T/err")"

# Bad cases: $1 name, $2 expected exit, $3 ERE for the one stderr line, $4 output file name
# (inside the case directory), then the arguments after "graph"; run with no output file and
# with an existing one. GVB, if set, is the GVBINDIR of the run.
bad() {
  name=$1 want=$2 regex=$3 target=$4
  shift 4
  for mode in fresh existing; do
    D=$T/bad
    rm -rf "$D"
    mkdir -p "$D"
    cp "$SRC/examples/paper.json" "$D/in.json"
    [ "$mode" = existing ] && printf 'precious\n' > "$D/$target"
    refused "$name ($mode)" "$want" "$regex" in_dir "$D" env ${GVB:+GVBINDIR="$GVB"} "$BIN" graph "$@" ||
      continue
    if [ -s "$OUT" ]; then fail "$name ($mode): stdout: $(cat "$OUT")"
    elif [ "$mode" = fresh ] && [ -e "$D/$target" ]; then fail "$name: $target was created"
    elif [ "$mode" = existing ] && [ "$(cat "$D/$target")" != precious ]; then
      fail "$name: the existing $target was changed"
    elif ! cmp -s "$D/in.json" "$SRC/examples/paper.json"; then fail "$name: in.json changed"
    elif [ -n "$(cd "$D" && ls -A | grep -v -x -e in.json -e "$target")" ]; then
      fail "$name ($mode): left behind: $(cd "$D" && ls -A | tr '\n' ' ')"
    else [ "$mode" = fresh ] && ok "$name: exit $want: $(cat "$ERR")"
    fi
  done
}
mkdir -p "$T/empty"
bad unknown_extension 1 '^pneudrive: graph: out\.pdf: unknown drawing format; the name must end in \.svg, \.png or \.dot$' \
  out.pdf in.json -o out.pdf
bad no_extension 1 '^pneudrive: graph: out: unknown drawing format' out in.json -o out
bad unwritable_dir 1 '^pneudrive: nodir/out\.svg: cannot write: nodir: No such file or directory$' \
  out.svg in.json -o nodir/out.svg
bad bad_set 1 '^pneudrive: --set carriage\.mass: -1 is out of range .* kg$' out.svg \
  in.json -o out.svg --set carriage.mass=-1
bad missing_output 2 '^pneudrive: graph: need CONFIG and -o FILE' out.svg in.json
bad bad_dpi 2 '^pneudrive: --dpi: "5" is not an integer in \[36, 600\]$' out.png in.json -o out.png --dpi 5
GVB=$T/empty
bad render_failure_svg 1 '^pneudrive: out\.svg: cannot draw the circuit: graphviz: .*"dot" not recognized\.?$' \
  out.svg in.json -o out.svg
bad render_failure_png 1 '^pneudrive: out\.png: cannot draw the circuit: graphviz: .*"dot" not recognized\.?$' \
  out.png in.json -o out.png
GVB=
# the output is the input, by another name (a symbolic link with a drawing's extension)
D=$T/same
mkdir -p "$D"
cp "$SRC/examples/paper.json" "$D/in.json"
ln -s in.json "$D/link.dot"
if refused "output is the input" 1 'output file is the input file in\.json; refusing to overwrite it' \
    in_dir "$D" "$BIN" graph in.json -o link.dot; then
  cmp -s "$D/in.json" "$SRC/examples/paper.json" && ok "output is the input: $(cat "$ERR")" ||
    fail "output is the input: in.json was changed"
fi

finish
