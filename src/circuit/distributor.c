/*
 * Component types "sensor_valve" (Р1), "main_valve" (Р2) and "brake_valve"
 * (Р3): the on/off distributors of Fig. 2 as port maps (parts.h). A port's opening follows, at
 * the program level, the PLC's command of the listing (0/1), at the circuit level the position
 * of the distributor's spool over its stroke, u = x_s/h_s (eqs. 17-20; the spools are bodies of
 * the circuit, circuit.c). A netlist names one as a component, {"name": "V2", "type":
 * "main_valve"}, and a restriction its port, "open": "V2.supply"; a netlist that declares
 * none gets each under the article's name R1, R2, R3.
 */
#include "circuit/parts.h"
#include "control/plc.h"

#define PLC_(o, inv) {PNEU_PF_PLC, PNEU_PLC_OUT_##o, inv, PNEU_VIA_SELF}
#define PLC_BY_PLC_(o, inv) {PNEU_PF_PLC, PNEU_PLC_OUT_##o, inv, PNEU_VIA_PLC}
#define SPOOL_(i, inv) {PNEU_PF_SPOOL, i, inv, PNEU_VIA_SELF}
#define SPOOL_BY_SPOOL_(i, inv) {PNEU_PF_SPOOL, i, inv, PNEU_VIA_SPOOL}

/* Р1, eq. (17): the jet sensor's supply (spool 1); the listing's f5 opens at B, by the PLC */
static const pneu_part_port r1_ports[] = {
    {"feed", {PLC_(SENSOR, 0)}, {SPOOL_(0, 0)}, 0, "jet sensor feed f3: chamber 1 -> P3 (eq. 14)"},
    {"feed2", {PLC_BY_PLC_(FEED2, 0)}, {SPOOL_(0, 0)}, 0,
     "jet sensor feed f5: chamber 1 -> P4 (eq. 15)"},
};
static const size_t r1_nports = sizeof r1_ports / sizeof r1_ports[0];

/* Р2, eq. (18): supply and drain (spool 2); the drain bypass through Р2 and not closed by
 * spool 4, u2·(1 - u4), eq. (20) */
static const pneu_part_port r2_ports[] = {
    {"supply", {PLC_(SUPPLY, 0)}, {SPOOL_(1, 0)}, 0, "Р2 port: supply -> chamber 1, f1 (eq. 12)"},
    {"drain", {PLC_(DRAIN, 0)}, {SPOOL_(1, 0)}, 0, "ДР drain throttle (eq. 13)"},
    {"drain_fast", {PLC_(DRAIN_FAST, 0), PLC_(DRAIN, 0)}, {SPOOL_(1, 0), SPOOL_BY_SPOOL_(3, 1)}, 0,
     "Р2 drain path, open while fast (eq. 13)"},
};
static const size_t r2_nports = sizeof r2_ports / sizeof r2_ports[0];

/* Р3, eq. (19): pressure-applied brake, braking fills P5; spring-applied, braking vents it */
static const pneu_part_port r3_ports[] = {
    {"fill", {PLC_(BRAKE, 0)}, {SPOOL_(2, 0)}, 1, "Р3 port: supply -> P5 (eq. 16)"},
    {"vent", {PLC_(BRAKE, 1)}, {SPOOL_(2, 1)}, 1, "Р3 port: P5 -> atmosphere (eq. 16)"},
};
static const size_t r3_nports = sizeof r3_ports / sizeof r3_ports[0];

const pneu_part_desc pneu_sensor_distributor_part = {
    PNEU_PART_DISTRIBUTOR, "R1", "Р1 jet sensor supply distributor (eq. 17)",
    PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT, 0, "jet sensor supply distributor R1", "", 0,
    r1_ports, &r1_nports};
const pneu_part_desc pneu_main_distributor_part = {
    PNEU_PART_DISTRIBUTOR, "R2", "Р2 main distributor (eq. 18)",
    PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT, -1, "on/off R2",
    "needs control.strategy abcde (afe and profile drive the proportional R2)", 1, r2_ports,
    &r2_nports};
const pneu_part_desc pneu_brake_distributor_part = {
    PNEU_PART_DISTRIBUTOR, "R3", "Р3 pilot-operated brake distributor (eq. 19)",
    PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT, 0, "brake distributor R3", "", 2, r3_ports,
    &r3_nports};
