/*
 * The parameter table: the one place where every parameter's key, default, unit, range,
 * description, article symbol, equation and the origin of its default are written down.
 * Parsing (src/io/config_*.c), validation (below), `pneudrive params` and docs/parameters.md
 * are all driven by this table, so they cannot disagree.
 *
 * Origins ("source"):
 *   article    printed in the article's text or equations
 *   listing    printed in the SimInTech listing (Fig. 5)
 *   corrected  printed with a misprint, corrected as documented in docs/model.md
 *   identified not printed; identified so that the reference cycle matches the article (§ validation)
 *   assumed    not printed; a physically plausible value, documented in docs/model.md
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pneudrive/params.h"
#include "circuit/frag.h"
#include "circuit/netlist.h"
#include "circuit/types.h"

#define PNEU_DEAD_LENGTH_MIN_BORE 0.01 /* cylinder.x01, x02 >= 1 % of the bore */

/*
 * Physical lower bounds (issue 21): a value that no real drive can have is refused when it is
 * loaded, with its range and unit, instead of failing in the solver (a bore or a volume of
 * 5e-324 passed "(0, 1] m" and CVODE failed at t = 0). Each bound lies far below any part that
 * is made; each was checked to run: every example with the one parameter at its bound runs
 * its cycle (tests/cli/bounds.sh). The reasons:
 *   gas.R >= 20 J/(kg.K)          a gas of molar mass 416 g/mol; the heaviest gas used in
 *                                 practice, SF6, has 57 (air 287, CO2 189)
 *   a length of a body, >= 1 mm   the smallest pneumatic cylinders made have a 2.5 mm bore
 *                                 and a few mm of stroke (cylinder.bore, .stroke, brake.bore,
 *                                 sensor.line_length)
 *   a mass, >= 1 g (carriage), >= 0.1 g (spool, brake piston): a carriage carries at least
 *                                 its piston; a spool of a miniature valve weighs a few grams
 *   a volume, >= 1 mm^3           a drilled channel 1 mm across and 1.3 mm long (brake.volume,
 *                                 sensor.pilot_volume, valve.exhaust_volume)
 *   a line's inner diameter, >= 0.1 mm (line.*.d) and >= 0.5 mm (sensor.line_d1, d2, whose
 *                                 short line is the nozzle chamber itself): tubing starts at
 *                                 about 1 mm inside
 *   a travel, >= 10 µm            spools and brake pads (control.spool*.stroke, brake.gap): the
 *                                 smallest travels made are tenths of a millimetre
 *   ξ >= 1                        a restriction discharging into a volume loses at least the
 *                                 jet's dynamic pressure (the exit loss, ξ = 1); orifices are
 *                                 2-3, the listing's throttles 65-100
 *   line.mu >= 1e-6 Pa.s          the least viscous gas, hydrogen, has 8.8e-6 Pa.s
 *   check valves' p_crack >= 100 Pa  the softest check valves crack at about 1 kPa
 *   carriage.stop_stiffness >= 1000 N/m  an end cap or a rubber cushion is stiffer by orders
 */

static const char *const thermal_names[] = {"adiabatic", "isothermal", "energy", NULL};
static const char *const factor_names[] = {"article", "none", NULL};
const char *const pneu_flow_law_names[] = {"quadratic", "iso6358", "nozzle", NULL};
static const char *const level_names[] = {"program", "circuit", NULL};
const char *const pneu_brake_type_names[] = {"pressure", "spring", NULL};
static const char *const solver_names[] = {"bdf", "rk45", NULL};
static const char *const reference_names[] = {"absolute", "gauge", NULL};
static const char *const unit_set_names[] = {"si", "engineering", NULL};
static const char *const strategy_names[] = {"abcde", "afe", "profile", "feedback", "rate",
                                              "servo", NULL};
static const char *const ports_names[] = {"both_ends", "one_end", NULL};
static const char *const switch_names[] = {"position", "time", NULL};
static const char *const r2_names[] = {"solenoid", "stepper", NULL};

#define OFF(field) offsetof(pneu_params, field)
#define REAL(key, field, def, lo, hi, fl, unit, sym, eq, src, desc) \
  {key, PNEU_PARAM_REAL, OFF(field), def, lo, hi, fl, unit, sym, eq, src, desc, NULL, 0, NULL}
/* An absolute pressure [Pa]: may be given as "<number> <unit> gauge" (p_atm added). */
#define PABS(key, field, def, lo, hi, fl, sym, eq, src, desc)                                    \
  {key, PNEU_PARAM_REAL, OFF(field), def, lo, hi, fl, "Pa", sym, eq, src, desc, NULL,           \
   PNEU_PARAM_GAUGE_OK, NULL}
#define ENUM(key, field, def, names, sym, eq, src, desc) \
  {key, PNEU_PARAM_ENUM, OFF(field), def, 0, 0, 0, "", sym, eq, src, desc, names, 0, NULL}
#define TABLE(key, field, unit, sym, eq, src, desc) \
  {key, PNEU_PARAM_TABLE, OFF(field), 0, 0, 1, 0, unit, sym, eq, src, desc, NULL, 0, "m"}
/* A table over time t [s] with ordinates in [lo, hi]. */
#define TABLE_T(key, field, lo, hi, unit, sym, eq, src, desc) \
  {key, PNEU_PARAM_TABLE, OFF(field), 0, lo, hi, 0, unit, sym, eq, src, desc, NULL, 0, "s"}

enum { MINO = PNEU_RANGE_MIN_OPEN, MAXO = PNEU_RANGE_MAX_OPEN, BOTHO = MINO | MAXO };

/* A restriction: law, nominal diameter, ξ, ISO C and b, discharge coefficient, laminar ratio
 * (the rows of src/circuit/frag.h, which the restriction-like types' fragments use too). */
#define RESTRICTION(name, field, d_, dsym, dsrc, xi_, xisym, xisrc, what) \
  PNEU_RESTRICTION_ROWS("valve." name ".", OFF(field), d_, dsym, dsrc, xi_, xisym, xisrc, what)

/* A spool distributor, eqs. (17)-(20). */
#define SPOOL(name, field, eq, m_, c_, pre_, fc_, stroke_, area_, fem_, kv_, what)                        \
  REAL("control." name ".mass", field.mass, m_, 1e-4, 10, 0, "kg", "m_зр", eq, "assumed",        \
       "mass of " what),                                                                       \
  REAL("control." name ".spring", field.spring, c_, 0, 1e7, 0, "N/m", "c_пр.р", eq, "assumed",   \
       "return spring rate of " what),                                                         \
  REAL("control." name ".preload", field.preload, pre_, 0, 1e4, 0, "N", "", eq, "assumed",       \
       "return spring preload of " what " at its rest stop"),                                  \
  REAL("control." name ".F_coulomb", field.F_coulomb, fc_, 0, 1e4, 0, "N", "F_c", eq, "assumed", \
       "Coulomb resistance of " what),                                                         \
  REAL("control." name ".stroke", field.stroke, stroke_, 1e-5, 0.1, 0, "m", "x_зр", eq,          \
       "assumed", "travel of " what " between its stops"),                                     \
  REAL("control." name ".area", field.area, area_, 0, 0.1, 0, "m^2", "S_p", eq, "assumed",       \
       "pressure-driven end-face area of " what),                                              \
  REAL("control." name ".F_em", field.F_em, fem_, 0, 1e4, 0, "N", "F_эм", eq, "assumed",         \
       "electromagnet (stepper) force on " what " when energised"),                           \
  REAL("control." name ".k_visc", field.k_visc, kv_, 0, 1e6, 0, "N.s/m", "", eq, "assumed",      \
       "viscous damping of " what)

/* A pneumatic line (src/circuit/line.c): the rows of src/circuit/frag.h (line.c's fragment). */
#define LINE(name, field, what) PNEU_LINE_ROWS("line." name ".", OFF(field), " " what)

static const pneu_param_info table[] = {
    /* gas and supply */
    REAL("gas.R", gas.R, 287, 20, 1e4, 0, "J/(kg.K)", "R", "(9)-(16)", "listing",
         "specific gas constant"),
    REAL("gas.k", gas.k, 1.4, 1, 1.67, MINO, "1", "k", "(10)-(16)", "listing",
         "adiabatic exponent"),
    REAL("gas.T_supply", gas.T_supply, 293, 200, 400, 0, "K", "T_м", "(12)", "listing",
         "supply (compressor) air temperature"),
    PABS("gas.p_supply", gas.p_supply, 6e5, 1.2e5, 2e6, 0, "p_м", "(12)", "corrected",
         "supply pressure, absolute (listing prints 6*10^-5)"),
    REAL("gas.p_atm", gas.p_atm, 101325, 5e4, 1.2e5, 0, "Pa", "p_a", "(13)-(16)", "listing",
         "atmospheric pressure, absolute"),
    ENUM("gas.thermal", gas.thermal, 0, thermal_names, "", "(10)-(13)", "article",
         "chamber thermal model: adiabatic (article, T from p), isothermal, or energy (T a state)"),
    ENUM("gas.temp_factor", gas.temp_factor, 0, factor_names, "", "(12)-(16)", "article",
         "quadratic law: with the article's factor (pd/pu)^((k-1)/(2k)), or none (T_u only)"),

    REAL("gas.h_wall", gas.h_wall, 0, 0, 1e6, 0, "W/(m^2.K)", "h", "", "assumed",
         "energy model: heat transfer coefficient gas-wall, walls at T_м (0: adiabatic walls, "
         "large: isothermal)"),

    /* cylinder ПЦ1 */
    REAL("cylinder.bore", cylinder.bore, 0.04, 1e-3, 1, 0, "m", "D", "(1)", "listing",
         "piston diameter, S = π D²/4"),
    REAL("cylinder.stroke", cylinder.stroke, 0.4, 1e-3, 10, 0, "m", "L", "(13)", "listing",
         "stroke"),
    REAL("cylinder.x01", cylinder.x01, 0.008, 0, 1, MINO, "m", "x_01", "(12)", "listing",
         "dead length of chamber 1 (dead volume / S), at least 1 % of the bore"),
    REAL("cylinder.x02", cylinder.x02, 0.008, 0, 1, MINO, "m", "x_02", "(13)", "listing",
         "dead length of chamber 2 (dead volume / S), at least 1 % of the bore"),
    ENUM("cylinder.ports", cylinder.ports, 0, ports_names, "", "", "assumed",
         "rodless cylinder's ports: both_ends (each chamber at its own end cap) or one_end (both "
         "at the distributor end, x = 0: a line joined to chamber 2 runs the stroke through the "
         "body, its length + L)"),

    /* carriage, eq. (1), and brake ПЦ2/ПЦ3, eqs. (1)-(3): the rows of src/circuit/frag.h (the
     * fragments of the types body and brake, body.c and brake.c) */
    PNEU_CARRIAGE_ROWS("carriage.", OFF(carriage)),
    PNEU_BRAKE_ROWS("brake.", OFF(brake)),

    /* restrictions */
    RESTRICTION("supply", valve.supply, 0.0064, "d", "identified", 65, "ξ1 (ks1)", "listing",
                "supply port Р2 → chamber 1"),
    RESTRICTION("prop_supply", valve.prop_supply, 0.0064, "d", "assumed", 65, "ξ1", "assumed",
                "proportional Р2 supply ports P → A, P → B at full opening"),
    RESTRICTION("prop_exhaust", valve.prop_exhaust, 0.008, "d2", "assumed", 100, "ξ2", "assumed",
                "proportional Р2 exhaust ports A → T, B → T at full opening"),
    RESTRICTION("drain_fast", valve.drain_fast, 0.008, "d2", "listing", 100, "ξ2 (ks2)",
                "listing", "open drain path chamber 2 → atmosphere"),
    RESTRICTION("drain_slow", valve.drain_slow, 0.0004, "d2", "listing", 100, "ξ2 (ks2)",
                "listing", "drain throttle ДР chamber 2 → atmosphere"),
    RESTRICTION("feed1", valve.feed1, 0.001, "d3", "listing", 70, "ξ3 (ks3)", "listing",
                "jet sensor feed chamber 1 → P3"),
    RESTRICTION("nozzle1", valve.nozzle1, 0.002, "", "assumed", 70, "ξ4 (ks4)", "listing",
                "jet nozzle 1 exhaust P3 → atmosphere"),
    RESTRICTION("feed2", valve.feed2, 0.001, "f3 in G13", "listing", 70, "ξ5", "assumed",
                "jet sensor feed chamber 1 → P4"),
    RESTRICTION("nozzle2", valve.nozzle2, 0.006, "d5", "listing", 70, "ξ6", "assumed",
                "jet nozzle 2 exhaust P4 → atmosphere"),
    RESTRICTION("brake_fill", valve.brake_fill, 0.003, "", "assumed", 65, "ξ7", "assumed",
                "Р3 port supply → brake channel P5"),
    RESTRICTION("brake_vent", valve.brake_vent, 0.003, "", "assumed", 65, "", "assumed",
                "Р3 port brake channel P5 → atmosphere"),
    RESTRICTION("pilot", valve.pilot, 0.002, "", "assumed", 65, "", "assumed",
                "pilot solenoid port supply ↔ pilot channel P_y"),
    REAL("valve.exhaust_volume", valve.exhaust_volume, 2e-6, 1e-9, 0.1, 0, "m^3", "", "",
         "assumed", "volume of a distributor's exhaust port ahead of its muffler (netlist)"),
    TABLE("valve.nozzle1_area", valve.nozzle1_area, "m^2", "f4(x)", "(14)", "assumed",
          "nozzle 1 exhaust area vs carriage position, [[x, area], ...]"),
    TABLE("valve.nozzle2_area", valve.nozzle2_area, "m^2", "f6(x)", "(15)", "assumed",
          "nozzle 2 exhaust area vs carriage position, [[x, area], ...]"),

    /* jet sensor lines */
    REAL("sensor.line_length", sensor.line_length, 0.01, 1e-3, 100, 0, "m", "L_тр", "(14)-(15)",
         "listing", "sensor line length (W = L_тр π d²/4)"),
    REAL("sensor.line_d1", sensor.line_d1, 0.005, 5e-4, 0.1, 0, "m", "d_тр1", "(14)", "listing",
         "sensor line diameter, nozzle 1 chamber (P3)"),
    REAL("sensor.line_d2", sensor.line_d2, 0.005, 5e-4, 0.1, 0, "m", "d_тр2", "(15)", "listing",
         "sensor line diameter, nozzle 2 chamber (P4)"),
    REAL("sensor.pilot_volume", sensor.pilot_volume, 2e-7, 1e-9, 0.1, 0, "m^3", "W_y", "(19)",
         "assumed", "pilot channel volume (circuit level)"),

    /* pneumatic lines (netlist type "line", src/circuit/line.c, docs/lines.md) */
    REAL("line.mu", line.mu, 1.81e-5, 1e-6, 1e-3, 0, "Pa.s", "μ", "", "assumed",
         "dynamic viscosity of the air (20 °C), line friction"),
    LINE("feed", line.feed, "distributor → chamber 1"),
    LINE("drain", line.drain, "chamber 2 → distributor"),
    LINE("line3", line.line3, "a third line"),
    LINE("line4", line.line4, "a fourth line"),

    /* control: PLC and switching points */
    ENUM("control.level", control.level, 0, level_names, "", "Fig. 5 / (1)-(20)", "article",
         "program: the listing's position thresholds; circuit: jet sensor, spools, pilot"),
    REAL("control.x_slow", control.x_slow, 0.31, 0, 10, MINO, "m", "x_к", "Fig. 5", "listing",
         "slow-down point B: drain throttled (program level)"),
    REAL("control.x_brake", control.x_brake, 0.363, 0, 10, MINO, "m", "", "Fig. 5", "listing",
         "brake point D (program level)"),
    REAL("control.x_close", control.x_close, 0.3677, 0, 10, MINO, "m", "x_к + 0.0577",
         "Fig. 5", "listing", "supply and drain closed, C (program level)"),
    REAL("control.x_target", control.x_target, 0.363, 0, 10, 0, "m", "E", "Fig. 1", "assumed",
         "target coordinate E for the positioning error ΔL"),
    REAL("control.accuracy", control.accuracy, 5e-4, 0, 1, MINO, "m", "ΔL_max", "Fig. 1",
         "assumed", "positioning accuracy: positioned means at rest within ±accuracy of the "
         "target and still there after control.dwell"),
    REAL("control.dwell", control.dwell, 0.5, 0, 100, 0, "s", "", "", "assumed",
         "time the carriage must stay within ±control.accuracy after it came to rest braked, "
         "the valves as the controller leaves them (simulated past sim.t_end; 0: no check); "
         "0.5 s shows the creep of a drive the brake cannot hold (docs/optimal.md)"),
    REAL("control.dp_slow", control.dp_slow, 1.0e5, 0, 1e6, MINO, "Pa", "", "(20)", "assumed",
         "ДД signal P3 - P4 read as B (circuit level)"),
    REAL("control.dp_brake", control.dp_brake, 1.0e5, 0, 1e6, MINO, "Pa", "", "(15)", "assumed",
         "ДД signal P4 - p_a read as D (circuit level)"),
    SPOOL("spool1", control.spool1, "(17)", 0.02, 500, 2, 0.5, 0.002, 0, 10, 5,
          "spool 1 (Р1, jet sensor supply)"),
    SPOOL("spool2", control.spool2, "(18)", 0.05, 1000, 5, 1, 0.003, 0, 20, 10,
          "spool 2 (Р2, main distributor)"),
    SPOOL("spool3", control.spool3, "(19)", 0.03, 1000, 5, 0.5, 0.002, 7.853981634e-5, 0, 5,
          "spool 3 (Р3, pilot-operated brake distributor)"),
    SPOOL("spool4", control.spool4, "(20)", 0.03, 2000, 4, 0.3, 0.002, 7.853981634e-5, 0, 5,
          "spool 4 (discrete-proportional drain device)"),
    ENUM("control.strategy", control.strategy, 0, strategy_names, "", "Fig. 1", "article",
         "command of Р2: abcde (trapezoid, PLC thresholds), afe (bang-bang u = +1, switch F, "
         "u = -1 until v = 0, then u = 0 and brake; program level, proportional Р2), profile "
         "(u(t) table), feedback (the trapezoid's valves, B and D from the measured position "
         "and speed: control.fb.*; C with D), rate (the spool rate from the control.profile "
         "table as a fraction of the stepper's maximum; proportional Р2), servo (closed-loop "
         "position control of the proportional Р2: control.servo.*, sensor control.fb.*)"),
    ENUM("control.switch_kind", control.switch_kind, 0, switch_names, "F", "Fig. 1", "article",
         "afe: the switch F is at the position control.x_switch or at the time control.t_switch"),
    REAL("control.x_switch", control.x_switch, 0.2, 0, 10, MINO, "m", "x_F", "Fig. 1",
         "assumed", "afe: switch F from u = +1 to u = -1 at this position"),
    REAL("control.t_switch", control.t_switch, 0.25, 0, 100, MINO, "s", "t_F", "Fig. 1",
         "assumed", "afe: switch F from u = +1 to u = -1 at this time"),
    TABLE_T("control.profile", control.profile, -1, 1, "1", "u(t)", "Fig. 1", "assumed",
            "profile: Р2 command u from each time t on (piecewise constant, rate-limited by the "
            "stepper); rate: the spool rate from each time t on as a fraction of the stepper's "
            "maximum (the spool stops at +-1); the brake is commanded after the last point once "
            "v = 0"),
    REAL("control.t_brake", control.t_brake, 0, 0, 100, 0, "s", "t_D", "Fig. 1", "assumed",
         "afe (after F), profile (after the last point): command the brake D (and u = 0) at this "
         "time if v has not fallen to 0 before; 0: when v falls to 0"),
    REAL("control.prop.deadband", control.prop.deadband, 0.05, 0, 0.9, 0, "1", "", "ds",
         "assumed", "proportional Р2: spool overlap (dead band) as a fraction of the full "
         "opening; ports shut for |u| <= deadband"),
    REAL("control.prop.stroke", control.prop.stroke, 0.002, 0, 0.1, MINO, "m", "", "ds",
         "assumed", "proportional Р2: spool travel from centre to full opening (u = 1)"),
    REAL("control.prop.step", control.prop.step, 2e-5, 0, 0.01, MINO, "m", "", "ds", "assumed",
         "proportional Р2: spool travel per stepper step (50 steps/mm)"),
    REAL("control.prop.step_rate", control.prop.step_rate, 5000, 0, 1e6, MINO, "Hz", "", "ds",
         "assumed", "proportional Р2: the stepper's maximum steps per second (spool rate limit)"),
    REAL("control.valve.delay", control.valve.delay, 0, 0, 0.1, 0, "s", "t_d", "", "assumed",
         "on/off valves (the PLC's commands, program level; the pilot at the circuit level): "
         "switching delay, the opening starts to move this long after the command (catalogue "
         "solenoid valves: 5-30 ms, shifting time measured per ISO 12238); 0: at once"),
    REAL("control.valve.tau", control.valve.tau, 0, 0, 0.1, 0, "s", "T_v", "", "assumed",
         "on/off valves: time constant of the opening after the delay, first order "
         "(1 - exp(-t/tau)); 0: a step"),
    ENUM("control.valve.r2", control.valve.r2, 0, r2_names, "", "Fig. 2", "article",
         "program level's on/off Р2 (supply, drain, fast drain): solenoid (control.valve.delay "
         "and tau) or stepper (moved by the proportional Р2's stepper, control.prop.*: a ramp "
         "of step_rate*step/stroke without the delay and lag, as the proportional Р2; the "
         "article's stepper motor on Р2)"),
    REAL("control.fb.decel", control.fb.decel, 8.0, 0, 1e4, MINO, "m/s^2", "a_B", "Fig. 1",
         "assumed", "feedback: B (slow down) when the distance left < v_m^2/(2 decel) + creep"),
    REAL("control.fb.creep", control.fb.creep, 0.01, 0, 10, 0, "m", "", "Fig. 1", "assumed",
         "feedback: distance planned at the positioning speed after B"),
    REAL("control.fb.brake_time", control.fb.brake_time, 0.005, 0, 10, 0, "s", "T_D", "Fig. 1",
         "assumed", "feedback: D (brake) when the distance left < v_m brake_time"),
    REAL("control.fb.delay", control.fb.delay, 0, 0, 1, 0, "s", "", "", "assumed",
         "feedback: sensor and PLC delay; a command issues this long after its condition "
         "(servo: after its sample, rounded to whole periods)"),
    REAL("control.fb.noise_x", control.fb.noise_x, 0, 0, 0.1, 0, "m", "", "", "assumed",
         "feedback: RMS noise of the measured position (seeded, band-limited)"),
    REAL("control.fb.noise_v", control.fb.noise_v, 0, 0, 10, 0, "m/s", "", "", "assumed",
         "feedback: RMS noise of the measured speed (seeded, band-limited)"),
    REAL("control.fb.noise_bw", control.fb.noise_bw, 200, 0, 1e5, MINO, "Hz", "", "", "assumed",
         "feedback: the noise's highest frequency"),
    REAL("control.fb.seed", control.fb.seed, 1, 0, 4294967295.0, 0, "1", "", "", "assumed",
         "feedback: seed of the noise (its integer part)"),
    REAL("control.servo.kp", control.servo.kp, 100, 0, 1e5, 0, "m^-1", "k_x", "", "assumed",
         "servo: position gain, spool opening per metre of error"),
    REAL("control.servo.kv", control.servo.kv, 3, 0, 1e3, 0, "s/m", "k_v", "", "assumed",
         "servo: speed gain, spool opening per m/s"),
    REAL("control.servo.kf", control.servo.kf, 1e-3, 0, 1, 0, "N^-1", "k_F", "", "assumed",
         "servo: gain on the net pneumatic force S(P1 - P2) - F_ext (acceleration feedback)"),
    REAL("control.servo.fc", control.servo.fc, 0.1, 0, 1, 0, "1", "u_c", "", "assumed",
         "servo: friction compensation, opening added towards the target while the error "
         "exceeds control.servo.band"),
    REAL("control.servo.period", control.servo.period, 1e-3, 0, 0.1, MINO, "s", "T_s", "",
         "assumed", "servo: sampling period of the controller"),
    REAL("control.servo.band", control.servo.band, 3e-4, 0, 0.01, 0, "m", "", "", "assumed",
         "servo: brake D when the measured error is within this and the speed below "
         "control.servo.speed"),
    REAL("control.servo.speed", control.servo.speed, 0.02, 0, 10, 0, "m/s", "", "", "assumed",
         "servo: brake D when the measured speed is below this (and the error within the band)"),

    /* initial state */
    PABS("initial.p1", initial.p1, 101325, 1e4, 2e6, 0, "p1(0)", "Fig. 5", "corrected",
         "initial chamber 1 pressure, absolute (listing prints 1000000)"),
    PABS("initial.p2", initial.p2, 101325, 1e4, 2e6, 0, "p2(0)", "Fig. 5", "corrected",
         "initial chamber 2 pressure, absolute (listing prints 1000000)"),
    PABS("initial.p_sensor", initial.p_sensor, 101325, 1e4, 2e6, 0, "p3(0), p4(0)",
         "Fig. 5", "corrected", "initial jet sensor pressures, absolute"),

    /* simulation */
    ENUM("sim.solver", sim.solver, 0, solver_names, "", "", "assumed",
         "bdf: CVODE BDF (stiff, default); rk45: ARKODE Dormand–Prince 5(4)"),
    REAL("sim.t_end", sim.t_end, 1.0, 0, 1e4, MINO, "s", "", "", "assumed",
         "end of the simulated interval"),
    REAL("sim.dt_out", sim.dt_out, 1e-3, 0, 10, MINO, "s", "", "", "assumed",
         "output interval of the trace"),
    REAL("sim.rtol", sim.rtol, 1e-6, 1e-13, 1e-2, 0, "1", "", "", "assumed",
         "relative tolerance"),
    REAL("sim.atol", sim.atol, 1e-6, 1e-14, 1e-2, 0, "1", "", "", "assumed",
         "absolute tolerance, as a fraction of each state's scale (0.1 L, 0.1 m/s, p_м, ...)"),
    REAL("sim.t_hold", sim.t_hold, 0.02, 0, 100, 0, "s", "", "", "assumed",
         "time simulated after the carriage has come to rest braked"),
    REAL("sim.max_step", sim.max_step, 0, 0, 10, 0, "s", "", "", "assumed",
         "maximum solver step (0: unlimited)"),
    REAL("sim.max_steps", sim.max_steps, 1e6, 0, 1e9, 0, "1", "", "", "assumed",
         "step budget of one run, all solver steps together; a run that needs more fails "
         "(bounds the effort of any run; 0: unlimited)"),
    ENUM("sim.pressure_reference", sim.pressure_reference, 0, reference_names, "", "",
         "article",
         "how a file's absolute pressures are read: absolute (the article's) or gauge, "
         "p_atm added to a bare number or a unit with no gauge/abs mark of its own; applies "
         "to the values after it is read (the file's first, then --set)"),
    ENUM("sim.units", sim.units, 0, unit_set_names, "", "", "assumed",
         "the unit set of every output (summaries, CSV, MAT, JSON, plots' axes): si (m, Pa "
         "absolute, K, kg/s) or engineering (mm, bar, gauge under sim.pressure_reference = "
         "gauge, degC, l/min ANR); the default of --units, which overrides it"),
    REAL("sim.max_rows", sim.max_rows, 1e6, 1, 1e9, 0, "1", "", "", "assumed",
         "most rows of a trace (output instants t_end/dt_out + 1 are checked before the run, "
         "event rows count too; bounds memory and output size, about 185 bytes a row)"),
};

/* The groups of one instance each of the article's netlists that old files name: the mufflers
 * Г1-Г4 and the check throttles ДР1, ДР2 (no field of pneu_params any more: the loader puts an
 * old file's valve.muffler1.* on the instance that uses the group, config_netlist.c) and the
 * lines (still fields, line.*). `pneudrive convert` writes their users' parameters inline. */
int pneu_param_group_compat(const char *group) {
  static const char *const compat[] = {"valve.muffler1", "valve.muffler2", "valve.muffler3",
                                       "valve.muffler4", "valve.dr1",      "valve.dr2",
                                       "line.feed",      "line.drain",     "line.line3",
                                       "line.line4"};
  for (size_t i = 0; i < sizeof compat / sizeof compat[0]; ++i)
    if (strcmp(group, compat[i]) == 0) return 1;
  return 0;
}

const pneu_param_info *pneu_param_table(size_t *count) {
  if (count) *count = sizeof table / sizeof table[0];
  return table;
}

const pneu_param_info *pneu_param_find(const char *key) {
  if (!key) return NULL;
  for (size_t i = 0; i < sizeof table / sizeof table[0]; ++i)
    if (strcmp(table[i].key, key) == 0) return &table[i];
  return NULL;
}

void *pneu_param_ptr(pneu_params *p, const pneu_param_info *info) {
  return (char *)p + info->offset;
}

static const void *param_cptr(const pneu_params *p, const pneu_param_info *info) {
  return (const char *)p + info->offset;
}

static void table_set(pneu_table *t, int n, const double *xy) {
  t->n = n;
  for (int i = 0; i < n; ++i) {
    t->x[i] = xy[2 * i];
    t->y[i] = xy[2 * i + 1];
  }
}

void pneu_params_default(pneu_params *p) {
  memset(p, 0, sizeof *p);
  for (size_t i = 0; i < sizeof table / sizeof table[0]; ++i) {
    const pneu_param_info *in = &table[i];
    void *f = pneu_param_ptr(p, in);
    if (in->kind == PNEU_PARAM_REAL)
      *(double *)f = in->def;
    else if (in->kind == PNEU_PARAM_ENUM)
      *(int *)f = (int)in->def;
  }
  /* Jet nozzles: the carriage's flag covers nozzle 1 around the slow-down point and nozzle 2
   * around the brake point; a covered nozzle keeps 1 % of its area (leakage). Assumed. */
  const double a1 = PNEU_PI * 0.002 * 0.002 / 4, a2 = PNEU_PI * 0.006 * 0.006 / 4;
  const double n1[] = {0, a1, 0.306, a1, 0.310, 0.01 * a1};
  const double n2[] = {0, a2, 0.359, a2, 0.363, 0.01 * a2};
  table_set(&p->valve.nozzle1_area, 3, n1);
  table_set(&p->valve.nozzle2_area, 3, n2);
  /* profile: a bang-bang command with its switch at 0.25 s (the afe default, as a table) */
  const double u[] = {0, 1, 0.25, -1};
  table_set(&p->control.profile, 2, u);
}

double pneu_table_eval_d(const pneu_table *t, double x, double *slope) {
  if (slope) *slope = 0.0;
  if (t->n <= 0) return 0.0;
  if (x <= t->x[0]) return t->y[0];
  for (int i = 1; i < t->n; ++i) {
    if (x < t->x[i]) {
      const double dydx = (t->y[i] - t->y[i - 1]) / (t->x[i] - t->x[i - 1]);
      if (slope) *slope = dydx;
      return t->y[i - 1] + (x - t->x[i - 1]) * dydx;
    }
  }
  return t->y[t->n - 1];
}

double pneu_table_eval(const pneu_table *t, double x) { return pneu_table_eval_d(t, x, NULL); }

int pneu_param_in_range(const pneu_param_info *in, double v) {
  if (!isfinite(v)) return 0;
  if (in->range_flags & PNEU_RANGE_MIN_OPEN ? !(v > in->min) : !(v >= in->min)) return 0;
  if (in->range_flags & PNEU_RANGE_MAX_OPEN ? !(v < in->max) : !(v <= in->max)) return 0;
  return 1;
}

void pneu_param_range_text(const pneu_param_info *in, char *buf, size_t size) {
  if (in->kind == PNEU_PARAM_ENUM) {
    size_t used = 0;
    buf[0] = '\0';
    for (const char *const *n = in->enum_names; *n && used < size; ++n)
      used += (size_t)snprintf(buf + used, size - used, "%s%s", n == in->enum_names ? "" : "|", *n);
    return;
  }
  if (in->kind == PNEU_PARAM_TABLE) {
    if (in->x_unit && strcmp(in->x_unit, "m") != 0)
      snprintf(buf, size, "[[x_%s, y_%s], ...] (1 to %d points, x increasing, %g <= y <= %g)",
               in->x_unit, in->unit, PNEU_TABLE_MAX, in->min, in->max);
    else
      snprintf(buf, size, "[[x_m, y_%s], ...] (1 to %d points, x increasing, y >= 0)", in->unit,
               PNEU_TABLE_MAX);
    return;
  }
  snprintf(buf, size, "%c%g, %g%c %s", in->range_flags & PNEU_RANGE_MIN_OPEN ? '(' : '[',
           in->min, in->max, in->range_flags & PNEU_RANGE_MAX_OPEN ? ')' : ']',
           strcmp(in->unit, "1") == 0 ? "(dimensionless)" : in->unit);
}

/* The error st (already set in err) is about parameter key ("a,b" for a rule between two):
 * recorded in err->key, so that a loader locates it without reading the message. */
static pneu_status keyed(pneu_error *err, const char *key, pneu_status st) {
  pneu_error_set_key(err, key);
  return st;
}

static pneu_status order_error(pneu_error *err, const char *a, double va, const char *rel,
                               const char *b, double vb) {
  const pneu_param_info *in = pneu_param_find(a);
  const char *own = strstr(a, ".params."); /* an instance's own (body.c, brake.c) */
  for (int i = 0; !in && own && pneu_param_fragment(i, NULL, NULL); ++i) {
    size_t nf;
    const pneu_param_info *f = pneu_param_fragment(i, NULL, &nf);
    for (size_t k = 0; !in && k < nf; ++k)
      if (strcmp(f[k].key, own + 8) == 0 && f[k].kind == PNEU_PARAM_REAL) in = &f[k];
  }
  const char *unit = in && strcmp(in->unit, "1") != 0 ? in->unit : "";
  char keys[PNEU_ERROR_KEY_MAX];
  snprintf(keys, sizeof keys, "%s,%s", a, b);
  return keyed(err, keys,
               pneu_error_set(err, PNEU_ECONSIST, "%s: %g %s must be %s %s (%g %s)", a, va, unit,
                              rel, b, vb, unit));
}

/* The key of field f of the engine's body (kind PNEU_COMP_BODY) or brake (PNEU_COMP_BRAKE):
 * netlist.NAME.params.f if the netlist's one carries its own parameters, else carriage.f or
 * brake.f (body.c, brake.c). */
static const char *mech_key(const pneu_params *p, int kind, const char *f, char *buf, size_t n) {
  const pneu_component_def *c = pneu_comp_own_of_kind(&p->netlist, kind);
  if (c)
    snprintf(buf, n, "netlist.%s.params.%s", c->name, f);
  else
    snprintf(buf, n, "%s.%s", kind == PNEU_COMP_BODY ? "carriage" : "brake", f);
  return buf;
}
#define BODY_KEY(f, buf) mech_key(p, PNEU_COMP_BODY, f, buf, sizeof buf)
#define BRAKE_KEY(f, buf) mech_key(p, PNEU_COMP_BRAKE, f, buf, sizeof buf)

/*
 * Parameter combinations that cannot be physical (issue 11); each message starts with the key
 * it is about, and err->key lists the keys involved (the loader locates the first the file
 * gives). docs/model.md, "Physical domain", gives the reasons.
 */
static pneu_status physical_consistency(const pneu_params *p, pneu_error *err) {
  /* dead lengths: the ports and end cushions of a real cylinder leave a dead volume of several
   * millimetres per chamber (the listing: 8 mm on a 40 mm bore); below 1 % of the bore the
   * chamber has next to no gas at the end of the stroke */
  const double D = p->cylinder.bore, x0_min = PNEU_DEAD_LENGTH_MIN_BORE * D;
  const char *const dead_key[2] = {"cylinder.x01", "cylinder.x02"};
  const double dead[2] = {p->cylinder.x01, p->cylinder.x02};
  for (int i = 0; i < 2; ++i)
    if (dead[i] < x0_min)
      return keyed(err, i == 0 ? "cylinder.x01,cylinder.bore" : "cylinder.x02,cylinder.bore",
                   pneu_error_set(err, PNEU_ECONSIST,
                                  "%s: %g m is below the smallest dead length, %g %% of "
                                  "cylinder.bore (%g m); a real cylinder's ports and cushions "
                                  "leave more",
                                  dead_key[i], dead[i], 100 * PNEU_DEAD_LENGTH_MIN_BORE, x0_min));
  /* the carriage resting on the low stop at the start (as pneu_circuit_initial places it) must
   * not press the stop spring beyond the dead length: chamber 1 would start with no volume */
  const double S = PNEU_PI * D * D / 4;
  const pneu_carriage_params *car = pneu_engine_body(p);
  const pneu_brake_params *brk = pneu_engine_brake(p);
  char k1[64], k2[64], keys[PNEU_ERROR_KEY_MAX + 128];
  const double F0 = S * (p->initial.p1 - p->initial.p2) - car->F_ext;
  if (car->x_init == 0.0 && F0 < 0.0 && -F0 / car->stop_stiffness >= p->cylinder.x01) {
    snprintf(keys, sizeof keys, "%s,%s,cylinder.x01,initial.p1,initial.p2",
             BODY_KEY("F_ext", k1), BODY_KEY("stop_stiffness", k2));
    return keyed(err, keys,
                 pneu_error_set(err, PNEU_ECONSIST,
                          "%s: %g N presses the carriage at rest %g m into the low end "
                          "stop (net force %g N on %s %g N/m), beyond the dead "
                          "length cylinder.x01 (%g m): chamber 1 would start with no volume",
                          BODY_KEY("F_ext", k1), car->F_ext, -F0 / car->stop_stiffness, -F0,
                          k2, car->stop_stiffness, p->cylinder.x01));
  }
  /* thresholds on pressures that stay between p_a and p_м (every source is the supply, every
   * sink the atmosphere) must lie inside that span, or they never fire */
  const double span = p->gas.p_supply - p->gas.p_atm;
  if (brk->type == PNEU_BRAKE_PRESSURE && brk->p_engage >= span) {
    snprintf(keys, sizeof keys, "%s,gas.p_supply,gas.p_atm", BRAKE_KEY("p_engage", k1));
    return keyed(err, keys,
                 pneu_error_set(err, PNEU_ECONSIST,
                          "%s: %g Pa must be < gas.p_supply - gas.p_atm (%g Pa): the "
                          "gauge brake pressure P5 - p_a never reaches it, the brake never engages",
                          k1, brk->p_engage, span));
  }
  if (p->control.strategy == PNEU_STRATEGY_FEEDBACK && p->control.level != PNEU_LEVEL_PROGRAM)
    return keyed(err, "control.strategy,control.level",
                 pneu_error_set(err, PNEU_ECONSIST,
                                "control.strategy: feedback needs control.level program (the PLC "
                                "reads the position and speed; the circuit level's ДД switches "
                                "by itself)"));
  if (p->control.strategy == PNEU_STRATEGY_SERVO &&
      p->control.fb.delay > (PNEU_SERVO_QUEUE - 1) * p->control.servo.period)
    return keyed(err, "control.fb.delay,control.servo.period",
                 pneu_error_set(err, PNEU_ECONSIST,
                                "control.fb.delay: %g s must be <= %d control.servo.period "
                                "(%g s) for the servo",
                                p->control.fb.delay, PNEU_SERVO_QUEUE - 1,
                                (PNEU_SERVO_QUEUE - 1) * p->control.servo.period));
  if (pneu_strategy_proportional(p->control.strategy)) {
    if (p->control.level != PNEU_LEVEL_PROGRAM)
      return keyed(err, "control.strategy,control.level",
                   pneu_error_set(err, PNEU_ECONSIST,
                                  "control.strategy: %s needs control.level program (the "
                                  "proportional Р2 is commanded directly, not by the spools)",
                                  strategy_names[p->control.strategy]));
    if (p->control.prop.step > p->control.prop.stroke)
      return order_error(err, "control.prop.step", p->control.prop.step, "<=",
                         "control.prop.stroke", p->control.prop.stroke);
    if (p->control.strategy == PNEU_STRATEGY_AFE &&
        p->control.switch_kind == PNEU_SWITCH_POSITION) {
      if (p->control.x_switch <= car->x_init)
        return order_error(err, "control.x_switch", p->control.x_switch, ">",
                           BODY_KEY("x_init", k1), car->x_init);
      if (p->control.x_switch >= p->cylinder.stroke)
        return order_error(err, "control.x_switch", p->control.x_switch, "<", "cylinder.stroke",
                           p->cylinder.stroke);
    }
  }
  if (p->control.level == PNEU_LEVEL_CIRCUIT) {
    if (p->control.dp_slow >= span)
      return keyed(err, "control.dp_slow,gas.p_supply,gas.p_atm",
                   pneu_error_set(err, PNEU_ECONSIST,
                            "control.dp_slow: %g Pa must be < gas.p_supply - gas.p_atm (%g Pa): "
                            "the jet sensor signal P3 - P4 never reaches it",
                            p->control.dp_slow, span));
    if (p->control.dp_brake >= span)
      return keyed(err, "control.dp_brake,gas.p_supply,gas.p_atm",
                   pneu_error_set(err, PNEU_ECONSIST,
                            "control.dp_brake: %g Pa must be < gas.p_supply - gas.p_atm (%g Pa): "
                            "the jet sensor signal P4 - p_a never reaches it",
                            p->control.dp_brake, span));
  }
  return PNEU_OK;
}

/* A datasheet nominal flow KEY.qn > 0 is used only by the ISO 6358 law: with any other
 * KEY.law it would be ignored silently, so it is refused (issue 27; docs/model.md). */
static pneu_status nominal_flow_law(const pneu_params *p, pneu_error *err) {
  const size_t n = sizeof table / sizeof table[0];
  for (size_t i = 0; i < n; ++i) {
    const pneu_param_info *in = &table[i];
    const size_t len = strlen(in->key);
    if (in->kind != PNEU_PARAM_REAL || len < 3 || strcmp(in->key + len - 3, ".qn") != 0 ||
        !(*(const double *)param_cptr(p, in) > 0))
      continue;
    char law_key[128], keys[300];
    snprintf(law_key, sizeof law_key, "%.*s.law", (int)(len - 3), in->key);
    const pneu_param_info *law = pneu_param_find(law_key);
    if (!law || law->kind != PNEU_PARAM_ENUM) continue;
    const int v = *(const int *)param_cptr(p, law);
    if (strcmp(law->enum_names[v], "iso6358") == 0) continue;
    snprintf(keys, sizeof keys, "%s,%s", in->key, law_key);
    return keyed(err, keys,
                 pneu_error_set(err, PNEU_ECONSIST,
                                "%s: a nominal flow (%g m^3/s = %g l/min) is used only by the ISO "
                                "6358 law, but %s is \"%s\"; add \"law\": \"iso6358\" or remove qn",
                                in->key, *(const double *)param_cptr(p, in),
                                *(const double *)param_cptr(p, in) * 6e4, law_key,
                                law->enum_names[v]));
  }
  return PNEU_OK;
}

pneu_status pneu_params_validate(const pneu_params *p, pneu_error *err) {
  pneu_status st;
  size_t n = sizeof table / sizeof table[0];
  char range[160];
  for (size_t i = 0; i < n; ++i) {
    const pneu_param_info *in = &table[i];
    const void *f = param_cptr(p, in);
    if (in->kind == PNEU_PARAM_REAL) {
      double v = *(const double *)f;
      if (!pneu_param_in_range(in, v)) {
        pneu_param_range_text(in, range, sizeof range);
        return keyed(err, in->key, pneu_error_set(err, PNEU_ERANGE, "%s: %g is out of range %s",
                                                  in->key, v, range));
      }
    } else if (in->kind == PNEU_PARAM_ENUM) {
      int v = *(const int *)f, count = 0;
      while (in->enum_names[count]) ++count;
      if (v < 0 || v >= count) {
        pneu_param_range_text(in, range, sizeof range);
        return keyed(err, in->key, pneu_error_set(err, PNEU_ERANGE, "%s: %d is not one of %s",
                                                  in->key, v, range));
      }
    } else {
      const pneu_table *t = f;
      if (t->n < 1 || t->n > PNEU_TABLE_MAX)
        return keyed(err, in->key,
                     pneu_error_set(err, PNEU_ERANGE, "%s: %d points, expected 1 to %d", in->key,
                                    t->n, PNEU_TABLE_MAX));
      for (int k = 0; k < t->n; ++k) {
        if (!isfinite(t->x[k]) || !isfinite(t->y[k]) || t->y[k] < (in->min < 0 ? in->min : 0))
          return keyed(err, in->key,
                       pneu_error_set(err, PNEU_ERANGE, "%s: point %d (%g, %g) must be finite, y >= %g",
                                      in->key, k + 1, t->x[k], t->y[k], in->min < 0 ? in->min : 0));
        if (in->min < 0 && (t->y[k] > in->max || t->x[k] < 0))
          return keyed(err, in->key,
                       pneu_error_set(err, PNEU_ERANGE,
                                      "%s: point %d (%g, %g) must have t >= 0 s and y <= %g",
                                      in->key, k + 1, t->x[k], t->y[k], in->max));
        if (k > 0 && !(t->x[k] > t->x[k - 1]))
          return keyed(err, in->key,
                       pneu_error_set(err, PNEU_ECONSIST, "%s: x must increase, point %d (%g) <= %g",
                                      in->key, k + 1, t->x[k], t->x[k - 1]));
      }
    }
  }
  const double L = p->cylinder.stroke;
  const pneu_carriage_params *car = pneu_engine_body(p); /* body.c: the body's own, or carriage.* */
  const pneu_brake_params *brk = pneu_engine_brake(p);
  char k1[64], k2[64];
  if (car->F_static < car->F_coulomb)
    return order_error(err, BODY_KEY("F_static", k1), car->F_static, ">=",
                       BODY_KEY("F_coulomb", k2), car->F_coulomb);
  if (car->x_init > L)
    return order_error(err, BODY_KEY("x_init", k1), car->x_init, "<=", "cylinder.stroke", L);
  if (p->control.x_slow >= p->control.x_brake)
    return order_error(err, "control.x_slow", p->control.x_slow, "<", "control.x_brake",
                       p->control.x_brake);
  if (p->control.x_brake > p->control.x_close)
    return order_error(err, "control.x_brake", p->control.x_brake, "<=", "control.x_close",
                       p->control.x_close);
  if (p->control.x_close > L)
    return order_error(err, "control.x_close", p->control.x_close, "<=", "cylinder.stroke", L);
  if (p->control.x_target > L)
    return order_error(err, "control.x_target", p->control.x_target, "<=", "cylinder.stroke", L);
  if (car->x_init >= p->control.x_slow)
    return order_error(err, BODY_KEY("x_init", k1), car->x_init, "<", "control.x_slow",
                       p->control.x_slow);
  if (p->gas.p_supply <= p->gas.p_atm)
    return order_error(err, "gas.p_supply", p->gas.p_supply, ">", "gas.p_atm", p->gas.p_atm);
  if (p->sim.dt_out > p->sim.t_end)
    return order_error(err, "sim.dt_out", p->sim.dt_out, "<=", "sim.t_end", p->sim.t_end);
  if (p->sim.max_steps != floor(p->sim.max_steps))
    return keyed(err, "sim.max_steps",
                 pneu_error_set(err, PNEU_ERANGE, "sim.max_steps: %g is not a whole number of steps",
                                p->sim.max_steps));
  {
    const pneu_line_params *ln[] = {&p->line.feed, &p->line.drain, &p->line.line3,
                                    &p->line.line4};
    static const char *const lkey[] = {"line.feed.segments", "line.drain.segments",
                                       "line.line3.segments", "line.line4.segments"};
    for (int i = 0; i < 4; ++i)
      if (ln[i]->segments != floor(ln[i]->segments))
        return keyed(err, lkey[i],
                     pneu_error_set(err, PNEU_ERANGE, "%s: %g is not a whole number of segments",
                                    lkey[i], ln[i]->segments));
  }
  if (p->sim.max_rows != floor(p->sim.max_rows))
    return keyed(err, "sim.max_rows",
                 pneu_error_set(err, PNEU_ERANGE, "sim.max_rows: %g is not a whole number of rows",
                                p->sim.max_rows));
  /* before anything is allocated; the factor: 1 s / 1e-5 s is 99999.99999999999 in doubles */
  const double rows = floor(p->sim.t_end / p->sim.dt_out * (1 + 4 * DBL_EPSILON)) + 1;
  if (rows > p->sim.max_rows)
    return keyed(err, "sim.dt_out,sim.t_end,sim.max_rows",
                 pneu_error_set(err, PNEU_ELIMIT,
                                "sim.dt_out: %g s gives %.*g trace rows over sim.t_end = %g s, "
                                "more than sim.max_rows = %.0f",
                                p->sim.dt_out, rows < 1e15 ? 15 : 3, rows, p->sim.t_end,
                                p->sim.max_rows));
  if (brk->type == PNEU_BRAKE_SPRING && brk->x0 <= brk->gap)
    return order_error(err, BRAKE_KEY("x0", k1), brk->x0, ">", BRAKE_KEY("gap", k2), brk->gap);
  if ((st = physical_consistency(p, err))) return st;
  if ((st = nominal_flow_law(p, err))) return st;
  pneu_error_clear(err);
  if (p->netlist.n == 0 && p->cylinder.ports == PNEU_PORTS_ONE_END) /* line.c */
    return keyed(err, "cylinder.ports",
                 pneu_error_set(err, PNEU_ECONSIST,
                                "cylinder.ports: one_end feeds chamber 2 through the body: it "
                                "needs a line joined to chamber 2 in the netlist (the reference "
                                "netlist has none)"));
  if (p->netlist.n > 0) return pneu_netlist_check(p, &p->netlist, err, NULL, NULL);
  const int prop = pneu_strategy_proportional(p->control.strategy);
  if (!pneu_netlist_article(p->control.level, prop)) /* a defect of the build, not of p */
    return keyed(err, "netlist",
                 pneu_error_set(err, PNEU_EINVAL, "netlist: none of its own, and the article's "
                                "(compiled in) does not read: %s",
                                pneu_netlist_article_error(p->control.level, prop)));
  return PNEU_OK;
}
