#!/bin/sh
# A component type defined in one file under tests/ (tests/extending/relief_like.c: a relief
# valve, event-located cracking, any number of instances), loaded by the program from
# PNEUDRIVE_TYPES with nothing else of pneudrive edited, appears wherever the registry is read
# (issue 23 item 2, docs/extending.md):
#   - without the module, tests/extending/relief.json is one located error naming the type and
#     the known ones; with it, check is ok;
#   - params lists its fragment (netlist.<relief_like>.p_crack, K) with unit and range;
#   - run: rv1 on chamber 2 (cracking at 1.5 bar above the atmosphere) caps chamber 2's peak
#     pressure: above p_a + p_crack (it opened) and over 1 bar below the peak without the
#     valves (examples/paper_mufflers.json, the same drive); rv2 (50 bar) never opens;
#   - the CSV header has each instance's flow column (G_rv1_kg_s, G_rv2_kg_s): rv2's is 0
#     throughout, rv1's positive somewhere (from chamber 2 to the atmosphere);
#   - graph draws rv1 and rv2 with the type's look (shape house, its fill) and legend row;
#   - the FMU's modelDescription has their parameters (netlist.rv1.p_crack, start 150000 Pa,
#     min/max of the type) and their event indicators ("rv1: relief valve");
#   - plant --map has an input register per instance flow (rv1, rv2 in mg/s).
# usage: extending.sh PNEUDRIVE SOURCE_DIR RELIEF_LIKE.so
MOD=${3:?usage: extending.sh PNEUDRIVE SOURCE_DIR RELIEF_LIKE.so}
. "$2/tests/cli/lib.sh"
case $MOD in /*) ;; *) MOD=$(pwd)/$MOD ;; esac
CFG=$SRC/tests/extending/relief.json

# without the module: one located line naming the unknown type
if "$BIN" check "$CFG" > "$OUT" 2> "$ERR"; then
  fail "check without the module accepted relief_like"
elif [ "$(wc -l < "$ERR")" -eq 1 ] && grep -q 'relief\.json:[0-9]*:[0-9]*: .*relief_like.*known: ' "$ERR" &&
  ! grep -q 'known: .*relief_like' "$ERR"; then
  ok "without the module: $(cat "$ERR")"
else
  fail "check without the module: not one located line naming relief_like" "$ERR"
fi

PNEUDRIVE_TYPES=$MOD
export PNEUDRIVE_TYPES
if "$BIN" check "$CFG" > "$OUT" 2> "$ERR"; then ok "check with the module: $(cat "$OUT")"
else fail "check with the module" "$ERR"; fi

# params: the type's fragment
"$BIN" params > "$OUT" 2> "$ERR" || fail "params" "$ERR"
if grep -q '^netlist\.<relief_like>\.p_crack  *200000  *Pa  *(0, 1e+07\] Pa' "$OUT" &&
  grep -q '^netlist\.<relief_like>\.K .*kg/(s\.Pa)' "$OUT"; then
  ok "params lists netlist.<relief_like>.p_crack and .K"
else
  fail "params: no netlist.<relief_like>.p_crack / .K rows" "$OUT"
fi

# run: the relief valve caps chamber 2, its flow has a column
if "$BIN" run "$CFG" -o "$T/rl.csv" -q > "$OUT" 2> "$ERR" &&
  "$BIN" run "$SRC/examples/paper_mufflers.json" -o "$T/pm.csv" -q > "$OUT" 2> "$ERR"; then
  peak() { # the largest value of column $2 of CSV $1
    awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == name) c = i; next }
      c && ($c + 0 > m || m == "") { m = $c + 0 } END { printf "%.6g\n", c ? m : -1 }' "$1"
  }
  low() { # the smallest value of column $2 of CSV $1
    awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == name) c = i; next }
      c && ($c + 0 < m || m == "") { m = $c + 0 } END { printf "%.6g\n", c ? m : -1 }' "$1"
  }
  with=$(peak "$T/rl.csv" p2_Pa)
  without=$(peak "$T/pm.csv" p2_Pa)
  crack=$(awk 'BEGIN { printf "%.6g\n", 101325 + 1.5e5 }')
  if awk -v w="$with" -v o="$without" -v c="$crack" 'BEGIN { exit !(w > c && w < o - 1e5) }'; then
    ok "rv1 caps chamber 2: peak p2 $with Pa (cracking at $crack Pa), $without Pa without it"
  else
    fail "rv1: peak p2 $with Pa with the valves, $without Pa without, cracking at $crack Pa"
  fi
  head -1 "$T/rl.csv" > "$T/head"
  if grep -q ',G_rv1_kg_s' "$T/head" && grep -q ',G_rv2_kg_s' "$T/head"; then
    g1=$(peak "$T/rl.csv" G_rv1_kg_s)
    g2lo=$(low "$T/rl.csv" G_rv2_kg_s)
    g2hi=$(peak "$T/rl.csv" G_rv2_kg_s)
    if awk -v a="$g1" -v b="$g2lo" -v c="$g2hi" 'BEGIN { exit !(a > 0 && b == 0 && c == 0) }'; then
      ok "CSV columns G_rv1_kg_s (peak $g1 kg/s) and G_rv2_kg_s (0 throughout: 50 bar never cracks)"
    else
      fail "CSV flows: rv1 peak $g1, rv2 from $g2lo to $g2hi kg/s"
    fi
  else
    fail "CSV header without G_rv1_kg_s and G_rv2_kg_s" "$T/head"
  fi
else
  fail "run" "$ERR"
fi

# graph: the type's look
if "$BIN" graph "$CFG" -o "$T/rl.dot" > "$OUT" 2> "$ERR"; then
  n=$(grep -c 'shape=house, style="filled", fillcolor="#ffd6d6".*<B>rv[12]</B>' "$T/rl.dot")
  if [ "$n" -eq 2 ] && grep -q 'relief valve (test type)' "$T/rl.dot"; then
    ok "graph draws rv1 and rv2 with the type's look and legend"
  else
    fail "graph: $n of rv1, rv2 drawn with the type's look" "$T/rl.dot"
  fi
else
  fail "graph" "$ERR"
fi

# FMU: parameters and indicators
if ! command -v unzip >/dev/null 2>&1; then
  echo "skip FMU part: unzip not found"
elif "$BIN" fmu "$CFG" -o "$T/rl.fmu" -q > "$OUT" 2> "$ERR"; then
  (cd "$T" && unzip -q -o rl.fmu modelDescription.xml) || fail "unzip"
  md=$T/modelDescription.xml
  if grep -q '<Float64 name="netlist\.rv1\.p_crack" [^>]*causality="parameter" [^>]*unit="Pa" min="0" max="10000000" start="150000"' "$md" &&
    grep -q '<Float64 name="netlist\.rv2\.K" [^>]*unit="kg/(s\.Pa)"' "$md"; then
    ok "modelDescription: netlist.rv1.p_crack (Pa, [0, 1e7], start 150000), netlist.rv2.K"
  else
    fail "modelDescription: no netlist.rv1.p_crack / netlist.rv2.K parameter" "$md"
  fi
  if grep -q 'name="event_indicator\[[0-9]*\]" [^>]*description="rv1: relief valve"' "$md" &&
    grep -q 'description="rv2: relief valve"' "$md"; then
    ok "modelDescription: the indicators rv1: relief valve, rv2: relief valve"
  else
    fail "modelDescription: no relief valve indicators" "$md"
  fi
else
  fail "fmu" "$ERR"
fi

# plant --map: its flows
if "$BIN" plant --map "$CFG" > "$OUT" 2> "$ERR"; then
  if grep -q '| input register | [0-9-]* | int32 | `rv1` | mg/s | 1e+06 | mass flow' "$OUT" &&
    grep -q '| input register | [0-9-]* | int32 | `rv2` | mg/s |' "$OUT"; then
    ok "plant --map: input registers rv1, rv2 (their flows, mg/s)"
  else
    fail "plant --map: no register of rv1's and rv2's flows" "$OUT"
  fi
else
  fail "plant --map" "$ERR"
fi
finish
