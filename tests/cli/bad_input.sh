#!/bin/sh
# CLI: every kind of bad input gives exit status 1 (2 for usage), exactly one located line on
# stderr, and no output file; an existing output file is left untouched.
# usage: sh bad_input.sh PNEUDRIVE SOURCE_DIR
set -u
BIN=$1
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0

# case NAME EXPECTED_STATUS EXPECTED_SUBSTRING CONFIG_TEXT [extra args...]
case_() {
  name=$1; want=$2; pattern=$3; text=$4; shift 4
  printf '%s' "$text" > "$T/in.json"
  rm -f "$T/out.csv"
  "$BIN" run "$T/in.json" -o "$T/out.csv" "$@" >"$T/stdout" 2>"$T/stderr"
  got=$?
  lines=$(wc -l < "$T/stderr")
  if [ "$got" -ne "$want" ]; then
    echo "FAIL $name: exit $got, expected $want"; cat "$T/stderr"; fails=$((fails + 1)); return
  fi
  if [ "$lines" -ne 1 ]; then
    echo "FAIL $name: $lines lines on stderr, expected 1"; cat "$T/stderr"; fails=$((fails + 1)); return
  fi
  if ! grep -q -- "$pattern" "$T/stderr"; then
    echo "FAIL $name: stderr lacks \"$pattern\":"; cat "$T/stderr"; fails=$((fails + 1)); return
  fi
  if [ -e "$T/out.csv" ]; then
    echo "FAIL $name: output file was created"; fails=$((fails + 1)); return
  fi
  echo "ok   $name: $(cat "$T/stderr")"
}

case_ empty 1 "in.json" ""
case_ not_json 1 "in.json:1:" "hello"
case_ bom 1 "in.json:1:" "$(printf '\357\273\277{}')"
case_ unknown_key 1 "in.json:1:.*cylinder.boar" '{"cylinder": {"boar": 0.04}}'
case_ duplicate_key 1 "in.json:1:.*duplicate" '{"cylinder": {"bore": 0.04, "bore": 0.05}}'
case_ zero_bore 1 "cylinder.bore" '{"cylinder": {"bore": 0}}'
case_ negative_mass 1 "carriage.mass" '{"carriage": {"mass": -6}}'
case_ huge_number 1 "in.json:1:" '{"carriage": {"mass": 1e999}}'
case_ wrong_type 1 "carriage.mass" '{"carriage": {"mass": true}}'
case_ wrong_unit 1 "carriage.mass" '{"carriage": {"mass": "6 m"}}'
case_ bad_enum 1 "control.level" '{"control": {"level": "magic"}}'
case_ target_beyond_stroke 1 "control.x_target" '{"control": {"x_target": "500 mm"}}'
case_ switch_beyond_stroke 1 "control.x_close" '{"control": {"x_close": "450 mm"}}'
case_ switches_out_of_order 1 "control.x_slow" '{"control": {"x_slow": "370 mm"}}'
case_ bad_set 1 "--set" '{}' --set cylinder.bore=-1
case_ set_unknown 1 "--set" '{}' --set nothing.here=1
case_ usage_unknown_option 2 "unknown option" '{}' --frobnicate
case_ usage_bad_solver 2 "solver" '{}' --solver euler

# unwritable output path: exit 1, one line, no file
printf '{}' > "$T/in.json"
"$BIN" run "$T/in.json" -o "$T/no/such/dir/out.csv" >/dev/null 2>"$T/stderr"
if [ $? -ne 1 ] || [ "$(wc -l < "$T/stderr")" -ne 1 ]; then
  echo "FAIL unwritable: $(cat "$T/stderr")"; fails=$((fails + 1))
else echo "ok   unwritable: $(cat "$T/stderr")"; fi

# output equal to the input: refused, input untouched
cp "$SRC/examples/paper.json" "$T/same.json"
"$BIN" run "$T/same.json" -o "$T/same.json" >/dev/null 2>"$T/stderr"
if [ $? -ne 1 ] || ! cmp -s "$SRC/examples/paper.json" "$T/same.json"; then
  echo "FAIL output=input"; fails=$((fails + 1))
else echo "ok   output=input: $(cat "$T/stderr")"; fi

# an existing output survives a failing run
echo "precious" > "$T/keep.csv"
printf '{"carriage": {"mass": 0}}' > "$T/in.json"
"$BIN" run "$T/in.json" -o "$T/keep.csv" >/dev/null 2>&1
if [ "$(cat "$T/keep.csv")" != "precious" ]; then
  echo "FAIL existing output clobbered"; fails=$((fails + 1))
else echo "ok   existing output untouched"; fi

# a good run writes a CSV with the documented header
"$BIN" run "$SRC/examples/paper.json" -o "$T/good.csv" -q || { echo "FAIL good run"; fails=$((fails + 1)); }
head -1 "$T/good.csv" | grep -q '^time_s,x_m,v_m_s,a_m_s2,p1_Pa,p2_Pa,p3_Pa,p4_Pa,p5_Pa,' ||
  { echo "FAIL csv header: $(head -1 "$T/good.csv")"; fails=$((fails + 1)); }
for col in T1_K T2_K F_brake_N stage; do
  head -1 "$T/good.csv" | grep -q "$col" || { echo "FAIL csv lacks $col"; fails=$((fails + 1)); }
done

[ $fails -eq 0 ] && echo "all bad-input cases passed"
exit $fails
