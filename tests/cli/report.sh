#!/bin/sh
# CLI: `pneudrive report` (issue 27, item 5): a design report of one drive in one file.
#   HTML: one self-contained file (no src=, href= or url() to anything outside it; the two
#   figures inline as <svg>), rendered by a real browser (headless Chromium): --dump-dom is
#   parsed (the DOM the browser built) and its tables are checked: the parameters in datasheet
#   units as examples/paper.json gives them (cylinder.bore 40 mm, gas.p_supply 6 bar (abs.),
#   carriage.mass 6 kg, source the file), a default's source the table's (article, listing,
#   ...), every number of the five-stage table equal to `run --report-json`'s value at the
#   digits printed, the study given with --with (robust --json) as rows; a screenshot of the
#   page shows the figures (pixels of the curves' blue, 31 119 180, and of the schematic).
#   PDF: pdftotext finds the same parameter rows, every stage row's numbers equal to the JSON's,
#   the study's rows, and pdfinfo counts the pages (result, parameters, schematic, Fig. 6,
#   stages, study); the schematic's page holds, as text, every text of `pneudrive graph`'s SVG.
#   Bad uses: no -o, an unknown extension, a study that is not JSON.
# Chromium and poppler-utils come from scripts/setup.sh; without them the test says which is
# missing and exits 77 (ctest: skipped).
# usage: sh report.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
command -v python3 > /dev/null 2>&1 || { echo "FAIL python3 is needed (scripts/setup.sh)"; exit 1; }
CHROMIUM=$(command -v chromium || command -v chromium-browser || true)
missing=
[ -n "$CHROMIUM" ] || missing="chromium"
command -v pdftotext > /dev/null 2>&1 || missing="$missing poppler-utils"
if [ -n "$missing" ]; then
  echo "SKIP: not installed:$missing (scripts/setup.sh installs them: the report is checked in a real browser and by pdftotext)"
  exit 77
fi
cd "$T" || exit 1
"$BIN" run "$SRC/examples/paper.json" -q --report-json rep.json 2> "$ERR" || fail "run --report-json" "$ERR"
"$BIN" robust "$SRC/examples/paper.json" --disturb carriage.mass:4kg:9kg --samples 16 --json \
  > rb.json 2> "$ERR" || fail "robust --json" "$ERR"

# ---- HTML ----------------------------------------------------------------------------------
if "$BIN" report "$SRC/examples/paper.json" --with rb.json -o r.html > "$OUT" 2> "$ERR"; then
  grep -q "wrote r.html (design report)" "$OUT" && [ ! -s "$ERR" ] &&
    ok "report -o r.html: $(wc -c < r.html) bytes" || fail "report: output" "$OUT"
else
  fail "report -o r.html" "$ERR"
fi
ext=$(grep -o 'src="[^"]*"\|href="[^"]*"\|url([^#][^)]*)' r.html | grep -v 'href="#' | head -3)
svgs=$(grep -c '^<svg' r.html)
[ -z "$ext" ] && [ "$svgs" = 2 ] && ok "self-contained: 2 inline <svg>, no outside reference" ||
  fail "not self-contained: $svgs <svg>, references: $ext"
HOME=$T "$CHROMIUM" --headless --no-sandbox --disable-gpu --no-first-run --dump-dom \
  "file://$T/r.html" > dom.html 2> chromium.err || fail "chromium --dump-dom" chromium.err
HOME=$T "$CHROMIUM" --headless --no-sandbox --disable-gpu --no-first-run --hide-scrollbars \
  --window-size=1400,9000 --screenshot="$T/shot.png" "file://$T/r.html" > /dev/null 2>> chromium.err ||
  fail "chromium --screenshot" chromium.err
if python3 "$SRC/tests/cli/report_check.py" html dom.html rep.json shot.png > check.out 2>&1; then
  ok "the browser's DOM and screenshot: $(tail -1 check.out)"
else
  fail "the HTML report as the browser rendered it" check.out
fi

# ---- PDF -----------------------------------------------------------------------------------
if "$BIN" report "$SRC/examples/paper.json" --with rb.json -o r.pdf -q 2> "$ERR"; then
  pages=$(pdfinfo r.pdf 2> /dev/null | awk '/^Pages:/ { print $2 }')
  pdftotext -layout r.pdf r.txt 2> "$ERR" || fail "pdftotext" "$ERR"
  if python3 "$SRC/tests/cli/report_check.py" pdf r.txt rep.json > pcheck.out 2>&1 &&
    [ "${pages:-0}" -ge 5 ]; then
    ok "the PDF report ($pages pages) as pdftotext reads it: $(tail -1 pcheck.out)"
  else
    fail "the PDF report ($pages pages)" pcheck.out
  fi
  # the schematic: a page of its own whose texts are Graphviz's (those of `pneudrive graph`'s
  # SVG, its title aside: the report names the file, graph the path), in drawing order
  "$BIN" graph "$SRC/examples/paper.json" -o g.svg > /dev/null 2> "$ERR" || fail "graph -o g.svg" "$ERR"
  sp=$(i=1; while [ "$i" -le "${pages:-0}" ]; do
         pdftotext -f "$i" -l "$i" r.pdf - 2> /dev/null | head -1 | grep -q '^Schematic' && echo "$i"
         i=$((i + 1)); done | head -1)
  if [ -n "$sp" ] && pdftotext -raw -f "$sp" -l "$sp" r.pdf s.txt 2> "$ERR" &&
    python3 - g.svg s.txt > scheck.out 2>&1 <<'PYEOF'
import html, re, sys
svg = open(sys.argv[1]).read()
texts = [html.unescape(t) for t in re.findall(r"<text[^>]*>([^<]*)</text>", svg)]
texts = [t for t in texts if "level)" not in t]  # the title
page = re.sub(r"\s+", "", open(sys.argv[2]).read())  # pdftotext splits words at kerning
missing = [t for t in texts if re.sub(r"\s+", "", t) not in page]
assert len(texts) >= 100 and not missing, (len(texts), missing[:8])
for name in ("carriage", "P1", "P2", "R1", "SA", "supply"):  # components of paper.json
    assert name in page, name
print(f"{len(texts)} texts of graph's drawing on page", end=" ")
PYEOF
  then
    ok "the PDF's schematic: $(cat scheck.out)$sp, every name as text"
  else
    fail "the PDF's schematic (page '${sp:-none}')" scheck.out
  fi
else
  fail "report -o r.pdf" "$ERR"
fi

# ---- bad uses ------------------------------------------------------------------------------
refused "no -o" 2 '^pneudrive: report: need CONFIG and -o REPORT\.html\|REPORT\.pdf' \
  "$BIN" report "$SRC/examples/paper.json" && ok "no -o: $(cat "$ERR")"
refused "unknown extension" 2 '^pneudrive: report: r\.txt: the name must end in \.html or \.pdf$' \
  "$BIN" report "$SRC/examples/paper.json" -o r.txt && ok "unknown extension: $(cat "$ERR")"
echo 'not json' > bad.json
refused "a study that is not JSON" 1 'report: --with bad\.json: not a JSON document' \
  "$BIN" report "$SRC/examples/paper.json" --with bad.json -o bad.html && [ ! -e bad.html ] &&
  ok "a study that is not JSON: $(cat "$ERR")"
finish
