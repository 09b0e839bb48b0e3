#!/bin/sh
# CLI: the figures of docs/img are laid out for publication (issue 27, item 4). Each figure is
# drawn by scripts/figures.sh (the commands the docs show) with PNEUDRIVE_PLOT_LABELS, and the
# boxes of its text are checked by tests/cli/plot_layout.py: no two labels or legends overlap,
# a label inside a plot stays inside it, one outside crosses no plot, all on the page. The
# checker itself is shown to refuse the overlaps of the figures before (the stage names
# "braking" and "stop" on Fig. 6, Fig. 1's letters A/A and E/D, a sweep's two heading lines).
# Every figure the docs show is checked, the direct method's Fig. 1 and its switching function,
# the valve-delay curves and the servo's robustness map included (scripts/figures.sh).
# Then: Fig. 6 names each stage once and letters the commands A, B, D, E (the reference cycle
# reaches no C); a long stroke gets a zoom view beside each panel (8 plot frames) and a short
# the reference cycle without its dwell none (4); `plot --with` overlays a second trace on Fig. 6 with the same rules; an SVG
# keeps its text as <text> elements (PLplot's svg device), one per label at least, no glyph
# outlines; robust.png labels its band's lines (−ΔL, +ΔL) and titles the file's name alone; the
# sweep map's colour scale is clipped at the 95th percentile and its colour bar says so.
# usage: sh plot_layout.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
command -v python3 > /dev/null 2>&1 || { echo "FAIL python3 is needed (scripts/setup.sh installs it)"; exit 1; }
CHECK="python3 $SRC/tests/cli/plot_layout.py"

# the checker refuses what the figures had before
printf '# pneudrive plot labels: page 1600 1200\nframe\t-1\t0.08\t0.7385\t0.75\t0.945\t\nin\t0\t0.43445\t0.87253\t0.44788\t0.93880\tbraking\nin\t0\t0.44069\t0.90098\t0.45412\t0.93880\tstop\n' > "$T/old_fig6.tsv"
printf '# pneudrive plot labels: page 1600 1200\nframe\t-1\t0.07\t0.555\t0.47\t0.925\t\nin\t0\t0.4416\t0.6256\t0.4509\t0.6457\tE\nin\t0\t0.4477\t0.6256\t0.4590\t0.6457\tD\n' > "$T/old_fig1.tsv"
printf '# pneudrive plot labels: page 1600 1200\nframe\t-1\t0.085\t0.10\t0.64\t0.85\t\nout\t-1\t0.1436\t0.8667\t0.5815\t0.8846\t154 points\nout\t-1\t0.2568\t0.8497\t0.4682\t0.8676\tno cycle at rest\n' > "$T/old_sweep.tsv"
for old in old_fig6 old_fig1 old_sweep; do
  if $CHECK "$T/$old.tsv" "$old" > "$T/$old.out" 2>&1; then
    fail "the checker accepts the overlapping labels of $old" "$T/$old.out"
  else
    ok "the checker refuses $old: $(head -1 "$T/$old.out")"
  fi
done

# every figure of docs/img (circuit.png is Graphviz's layout, not PLplot's)
if sh "$SRC/scripts/figures.sh" "$BIN" "$T/img" "$T/lab" > "$T/figs.out" 2>&1; then
  ok "scripts/figures.sh drew the figures"
else
  fail "scripts/figures.sh" "$T/figs.out"
fi
for fig in paper_cycle long_stroke fig1_afe_abcde fig1_direct fig1_direct_sigma optimal_valve_delay \
  sweep_map sweep_drain_line robust robust_servo; do
  if [ ! -s "$T/lab/$fig.tsv" ] || [ ! -s "$T/img/$fig.png" ]; then
    fail "$fig: no figure or no labels"
  elif $CHECK "$T/lab/$fig.tsv" "$fig" > "$T/$fig.out" 2>&1; then
    ok "$(cat "$T/$fig.out")"
  else
    fail "$fig breaks the layout rules" "$T/$fig.out"
  fi
done

# Fig. 6: each stage named once, the commands lettered, the zoom only for the long stroke
labels_of() { awk -F'\t' '$1 != "frame" && $1 != "legend" { print $7 }' "$1"; }
frames_of() { awk -F'\t' '$1 == "frame"' "$1" | wc -l; }
f6=$T/lab/paper_cycle.tsv
for stage in acceleration steady deceleration positioning braking; do
  n=$(labels_of "$f6" | grep -cx "$stage")
  [ "$n" = 1 ] && ok "paper_cycle names $stage once" || fail "paper_cycle names $stage $n times"
done
letters=$(labels_of "$f6" | grep -x '[A-F]' | tr -d '\n')
[ "$letters" = ABDE ] && ok "paper_cycle letters the commands $letters" || fail "paper_cycle letters: '$letters', expected ABDE"
n=$(frames_of "$T/lab/long_stroke.tsv")
[ "$n" = 8 ] && ok "long_stroke: 4 panels, each with its zoom (8 frames)" || fail "long_stroke: $n frames, expected 8"
"$BIN" run "$SRC/examples/paper.json" -q -o "$T/paper.csv" --set control.dwell=0 2> "$ERR" || fail "run without the dwell" "$ERR"
PNEUDRIVE_PLOT_LABELS=$T/short.tsv "$BIN" plot "$T/paper.csv" -q --plot "$T/short.png" 2> "$ERR" || fail "plot of the short trace" "$ERR"
n=$(frames_of "$T/short.tsv")
[ "$n" = 4 ] && ok "the reference cycle without its dwell: no zoom (4 frames)" || fail "the short trace: $n frames, expected 4"

# --with on Fig. 6
"$BIN" run "$SRC/examples/afe.json" -q -o "$T/afe.csv" 2> "$ERR" || fail "run afe" "$ERR"
if PNEUDRIVE_PLOT_LABELS=$T/with.tsv "$BIN" plot "$T/paper.csv" --with "$T/afe.csv" -q --plot "$T/with.png" 2> "$ERR" &&
  $CHECK "$T/with.tsv" with > "$T/with.out" 2>&1; then
  note=$(labels_of "$T/with.tsv" | grep -c '^solid: .*paper\.csv    dashed: .*afe\.csv$')
  [ "$note" = 1 ] && ok "plot --with on Fig. 6: $(cat "$T/with.out")" || fail "plot --with: no line naming the traces"
else
  fail "plot --with on Fig. 6" "$T/with.out"
fi

# SVG: text as <text>, not glyph outlines
PNEUDRIVE_PLOT_LABELS=$T/svg.tsv "$BIN" plot "$T/paper.csv" -q --plot "$T/p.svg" 2> "$ERR" || fail "plot to SVG" "$ERR"
texts=$(grep -c '<text' "$T/p.svg")
labels=$(labels_of "$T/svg.tsv" | wc -l)
glyphs=$(grep -c '<symbol\|<use ' "$T/p.svg")
# the stage name "deceleration" as the svg device writes it: one character reference each
decel=$(grep -c '&#x64;&#x65;&#x63;&#x65;&#x6c;&#x65;&#x72;&#x61;&#x74;&#x69;&#x6f;&#x6e;' "$T/p.svg")
if [ "$texts" -ge "$labels" ] && [ "$labels" -gt 10 ] && [ "$glyphs" = 0 ] && [ "$decel" = 1 ]; then
  ok "SVG: $texts <text> elements for $labels labels (and the tick labels), no glyph outlines"
else
  fail "SVG: $texts <text>, $labels labels, $glyphs glyph uses, 'deceleration' $decel times"
fi

# robust.png: the band's edges labelled, the title naming the file alone (not a relative path)
r=$T/lab/robust.tsv
if [ "$(labels_of "$r" | grep -cx '−ΔL = -0.5 mm')" = 1 ] && [ "$(labels_of "$r" | grep -cx '+ΔL = +0.5 mm')" = 1 ] &&
  [ "$(labels_of "$r" | grep -cx 'pneudrive robust paper.json')" = 1 ]; then
  ok "robust: the band's lines labelled −ΔL, +ΔL; the title 'pneudrive robust paper.json'"
else
  fail "robust: band labels or title" "$r"
fi
# sweep_map: a few long cycles (0.938 s) would stretch the colour scale: it is clipped at the
# 95th percentile and the colour bar's label says so (the SVG's text, as a reader sees it)
(cd "$SRC" && "$BIN" sweep examples/paper.json --vary control.x_slow:280mm:345mm:14 \
  --vary control.x_brake:346mm:366mm:11 --accuracy 0.5mm -q --plot "$T/map.svg") > /dev/null 2> "$ERR" ||
  fail "sweep map to SVG" "$ERR"
if python3 - "$T/map.svg" <<'PYEOF' > "$T/map.out" 2>&1; then
import html, re, sys
t = open(sys.argv[1]).read()
texts = [html.unescape(re.sub("<[^>]+>", "", m)) for m in re.findall(r"<text[^>]*>(.*?)</text>", t, re.S)]
bar = [x for x in texts if x.startswith("cycle time at rest t_stop [s]")]
assert len(bar) == 1, texts
m = re.fullmatch(r"cycle time at rest t_stop \[s\]; top colour: ≥ ([0-9.]+) s \(95th percentile; max ([0-9.]+) s\)", bar[0])
assert m and float(m.group(1)) < float(m.group(2)), bar[0]
print(bar[0])
PYEOF
  ok "sweep_map: the colour scale clipped and said: $(cat "$T/map.out")"
else
  fail "sweep_map: the colour bar does not state its clip" "$T/map.out"
fi
finish
