/*
 * Component type "plc": the logic controller ПЛК of Fig. 2 as a part of the netlist (its
 * switching logic is src/control/plc.c). It commands the distributors (their ports follow its
 * commands at the program level, parts.h) and sets openings itself through the pilot solenoid
 * of Р3 (circuit level, eq. 19): port pilot opens with the brake command, pilot_release with
 * its complement. A netlist that declares none gets the article's, under the name its netlist
 * gives it (sources.c).
 */
#include "circuit/parts.h"
#include "circuit/signals.h"
#include "control/plc.h"

#define PLC_(o, inv) {PNEU_PF_PLC, PNEU_PLC_OUT_##o, inv, PNEU_VIA_SELF}

static const pneu_part_port ports[] = {
    {"pilot", {PLC_(BRAKE, 0)}, {PLC_(BRAKE, 0)}, 0, "pilot solenoid: supply -> P_y (eq. 19)"},
    {"pilot_release", {PLC_(BRAKE, 1)}, {PLC_(BRAKE, 1)}, 0,
     "pilot solenoid: P_y -> atmosphere (eq. 19)"},
};
static const size_t nports = sizeof ports / sizeof ports[0];

/* Its inputs (signals.h), in the order of pneu_plc_output: bound to signals (a step program's
 * outputs, "in": {"supply": "SEQ.supply", ...}), its valve commands follow them and it has no
 * thresholds of its own (pneu_plc_follow); unbound, its own logic of plc.c. */
static const char *const inputs[] = {"supply", "drain_fast", "drain", "feed2", "sensor", "brake",
                                     NULL};
_Static_assert(sizeof inputs / sizeof inputs[0] == PNEU_PLC_OUT_COUNT + 1,
               "an input per PLC valve command");
const pneu_signal_ops pneu_controller_signal_ops = {.inputs = inputs, .inputs_optional = 1};

const pneu_part_desc pneu_controller_part = {
    PNEU_PART_CONTROLLER, "ПЛК logic controller", PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT,
    0, "logic controller (plc)", "", NULL, ports, &nports};
