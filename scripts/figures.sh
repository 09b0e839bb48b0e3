#!/bin/sh
# The figures of docs/img, made by the commands the docs show (run from the source directory,
# so that their titles name the examples as the docs do).
# usage: sh scripts/figures.sh [PNEUDRIVE [OUTDIR [LABELSDIR]]]
#   PNEUDRIVE  the program (default build/pneudrive)
#   OUTDIR     where the figures go (default docs/img)
#   LABELSDIR  if given, each figure's text boxes go to LABELSDIR/NAME.tsv
#              (PNEUDRIVE_PLOT_LABELS; tests/cli/plot_layout.sh checks them)
set -eu
cd "$(dirname "$0")/.."
BIN=${1:-build/pneudrive}
OUT=${2:-docs/img}
LAB=${3:-}
mkdir -p "$OUT"
[ -z "$LAB" ] || mkdir -p "$LAB"
fig() { # fig NAME COMMAND...: COMMAND draws NAME
  name=$1
  shift
  if [ -n "$LAB" ]; then
    PNEUDRIVE_PLOT_LABELS=$LAB/$name.tsv "$@" > /dev/null
  else
    "$@" > /dev/null
  fi
}
D="--disturb carriage.mass:4kg:9kg --disturb gas.p_supply:5.4bar:6.6bar --disturb carriage.F_ext:0N:60N"
fig paper_cycle "$BIN" run examples/paper.json -q --plot "$OUT/paper_cycle.png"
fig long_stroke "$BIN" run examples/long_stroke.json -q --plot "$OUT/long_stroke.png"
fig fig1_afe_abcde "$BIN" optimal examples/afe.json --switches 2 --json --plot "$OUT/fig1_afe_abcde.png"
# and beside it fig1_direct_sigma.png (its labels: LAB/fig1_direct_sigma.tsv)
fig fig1_direct "$BIN" optimal examples/afe.json --method direct --switches 3 --plot "$OUT/fig1_direct.png"
fig optimal_valve_delay "$BIN" optimal examples/afe.json --switches 2 --valve-delays 0:20:5 \
  --plot "$OUT/optimal_valve_delay.png"
fig sweep_map "$BIN" sweep examples/paper.json --vary control.x_slow:280mm:345mm:14 \
  --vary control.x_brake:346mm:366mm:11 --accuracy 0.5mm -q --plot "$OUT/sweep_map.png"
fig sweep_drain_line "$BIN" sweep examples/long_stroke.json --vary "line.drain.length:0m:5m:11" \
  --accuracy 0.5mm -q --plot "$OUT/sweep_drain_line.png"
# shellcheck disable=SC2086 # $D is three options
fig robust "$BIN" robust examples/paper.json $D --samples 512 --seed 7 -q --plot "$OUT/robust.png"
# shellcheck disable=SC2086
fig robust_servo "$BIN" robust examples/afe.json --set control.strategy=servo $D --samples 512 \
  --seed 7 -q --plot "$OUT/robust_servo.png"
"$BIN" graph examples/paper_circuit.json -o "$OUT/circuit.png" > /dev/null
