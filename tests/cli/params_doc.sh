#!/bin/sh
# docs/parameters.md is generated from the parameter table; fail if it is out of date.
# usage: sh params_doc.sh PNEUDRIVE SOURCE_DIR
. "$2/tests/cli/lib.sh"
"$BIN" params --markdown > "$T/parameters.md" || { fail "params --markdown"; # the ports of the parts that set openings, from the registry's descriptors (parts.h): every
# part type's ports, in the listing and in --json's "sources"
"$BIN" params > "$T/list" || fail "params"
for port in "<sensor_valve>.feed2 " "<main_valve>.drain_fast " "<brake_valve>.vent " \
    "<prop_valve>.AT " "<jet_sensor>.nozzle2 " "<plc>.pilot_release " "<valve_2_2>.P_A " \
    "<valve_3_2>.A_R " "<valve_5_2>.B_S " "<valve_5_3>.P_B " "<regulator>.A_R " "<quick_exhaust>.P_A " "<pilot_check>.pilot "; do
  grep -qF "$port" "$T/list" || fail "params: no port $port"
done
"$BIN" params --json > "$T/list.json" || fail "params --json"
n=$(grep -o '"port":' "$T/list.json" | wc -l)
[ "$n" -eq 32 ] && ok "params: the 32 ports of the 13 part types listed" || fail "params --json: $n ports, expected 32"
finish; }
if cmp -s "$T/parameters.md" "$SRC/docs/parameters.md"; then
  ok "docs/parameters.md matches the parameter table"
else
  diff "$SRC/docs/parameters.md" "$T/parameters.md" | head -20
  fail "docs/parameters.md is out of date: run build/pneudrive params --markdown > docs/parameters.md"
fi
# the ports of the parts that set openings, from the registry's descriptors (parts.h): every
# part type's ports, in the listing and in --json's "sources"
"$BIN" params > "$T/list" || fail "params"
for port in "<sensor_valve>.feed2 " "<main_valve>.drain_fast " "<brake_valve>.vent " \
    "<prop_valve>.AT " "<jet_sensor>.nozzle2 " "<plc>.pilot_release " "<valve_2_2>.P_A " \
    "<valve_3_2>.A_R " "<valve_5_2>.B_S " "<valve_5_3>.P_B " "<regulator>.A_R " "<quick_exhaust>.P_A " "<pilot_check>.pilot "; do
  grep -qF "$port" "$T/list" || fail "params: no port $port"
done
"$BIN" params --json > "$T/list.json" || fail "params --json"
n=$(grep -o '"port":' "$T/list.json" | wc -l)
[ "$n" -eq 32 ] && ok "params: the 32 ports of the 13 part types listed" || fail "params --json: $n ports, expected 32"
finish
