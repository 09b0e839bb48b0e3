/**
 * @file params.h
 * The drive's parameters: one flat struct of SI doubles and one table that describes each field.
 *
 * The table (pneu_param_table) is the single source of every parameter's key, default, unit,
 * allowed range, description, the article's symbol and equation, and the origin of the default.
 * Parsing, validation, `pneudrive params` and docs/parameters.md are all generated from it.
 * Pressures are absolute [Pa]. Temperatures [K].
 */
#ifndef PNEUDRIVE_PARAMS_H
#define PNEUDRIVE_PARAMS_H

#include <stddef.h>

#include "pneudrive/export.h"
#include "pneudrive/gas.h"
#include "pneudrive/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Maximum number of points of a piecewise-linear table y(x). */
#define PNEU_TABLE_MAX 16

/** Piecewise-linear table, x strictly increasing, held constant beyond its ends. */
typedef struct pneu_table {
  int n;                    /**< number of points, 1..PNEU_TABLE_MAX */
  double x[PNEU_TABLE_MAX]; /**< abscissae (here: carriage position [m]) */
  double y[PNEU_TABLE_MAX]; /**< ordinates (here: flow area [m²]) */
} pneu_table;

/** Evaluate a table by linear interpolation, constant extrapolation. */
PNEU_API double pneu_table_eval(const pneu_table *t, double x);

/** pneu_table_eval, and its slope dy/dx (of the segment it interpolates; 0 beyond the ends)
 * stored in *slope if slope is not NULL. */
PNEU_API double pneu_table_eval_d(const pneu_table *t, double x, double *slope);

/** Model level: which part of the system produces the switching. */
typedef enum pneu_level {
  PNEU_LEVEL_PROGRAM = 0, /**< the SimInTech listing: switching at position thresholds */
  PNEU_LEVEL_CIRCUIT = 1  /**< the full circuit, eqs. 1-20: jet sensor, spools, pilot pressure */
} pneu_level;

/** Brake cylinder model (eqs. 2-3 or the listing). */
typedef enum pneu_brake_type {
  PNEU_BRAKE_PRESSURE = 0, /**< listing: pressure-applied, F_т = k_т·(P5 - p_a)·S_т */
  PNEU_BRAKE_SPRING = 1    /**< eqs. 2-3: spring-applied, pressure-released brake piston */
} pneu_brake_type;

/** Rodless cylinder ПЦ1 geometry. */
typedef struct pneu_cylinder_params {
  double bore;   /**< [m] piston diameter D, S = π D²/4 */
  double stroke; /**< [m] stroke L */
  double x01;    /**< [m] dead length of chamber 1, W1 = S (x + x01) */
  double x02;    /**< [m] dead length of chamber 2, W2 = S (L - x + x02) */
  int ports;     /**< pneu_cylinder_ports: where the distributor's lines enter (lines.md) */
} pneu_cylinder_params;

/** Where a rodless cylinder's chambers are fed (docs/lines.md). */
typedef enum pneu_cylinder_ports {
  PNEU_PORTS_BOTH_ENDS = 0, /**< each chamber through its own end cap: lines as given */
  PNEU_PORTS_ONE_END = 1    /**< both ports at the distributor end (x = 0): chamber 2 is fed
                                 through the body, a line joined to it is longer by the stroke */
} pneu_cylinder_ports;

/** Carriage (moving mass) and its friction and end stops, eq. (1). */
typedef struct pneu_carriage_params {
  double mass;           /**< [kg] moving mass m */
  double F_ext;          /**< [N] constant external force F_вн, acting towards -x */
  double k_visc;         /**< [N·s/m] viscous friction k_вт */
  double F_coulomb;      /**< [N] kinetic Coulomb friction F_тр */
  double F_static;       /**< [N] static (breakaway) friction, >= F_coulomb */
  double x_init;         /**< [m] initial position */
  double stop_stiffness; /**< [N/m] end-stop stiffness (listing cpr) */
  double stop_damping;   /**< [N·s/m] end-stop damping */
} pneu_carriage_params;

/** Brake cylinders ПЦ2/ПЦ3 and their control channel (P5), eqs. (1)-(3). */
typedef struct pneu_brake_params {
  pneu_brake_type type; /**< pressure-applied (listing) or spring-applied (eqs. 2-3) */
  double bore;          /**< [m] brake piston diameter D_т */
  double k_t;           /**< [-] pressure-applied force ratio k_т (listing 0.4) */
  double mu;            /**< [-] pad friction ratio μ, eq. (2) */
  double spring_rate;   /**< [N/m] brake spring c_пр.т */
  double x0;            /**< [m] spring free position x_0т (spring force c(x_0т - x_т)) */
  double gap;           /**< [m] pad travel from contact (x_т = 0) to released stop */
  double piston_mass;   /**< [kg] brake piston mass */
  double k_visc;        /**< [N·s/m] brake piston viscous friction k_вт.т */
  double F_ext;         /**< [N] brake piston external force F_вн.т */
  double volume;        /**< [m³] control channel and brake chamber volume W5 */
  double p_engage;      /**< [Pa] gauge pressure P5 - p_a above which α = 1 (pressure type) */
} pneu_brake_params;

/** A throttle with a check valve (ДР1/ДР2, Fig. 2): metered flow through the throttle both
 * ways, plus nearly free flow through the check valve from port b to port a once
 * p_b - p_a exceeds the cracking pressure (an event-located switch, src/circuit/checkvalve.c). */
typedef struct pneu_check_throttle {
  pneu_restriction throttle; /**< the metering throttle, a <-> b */
  pneu_restriction check;    /**< the check valve when open, b -> a only */
  double p_crack;            /**< [Pa] cracking pressure difference p_b - p_a */
} pneu_check_throttle;

/** Most segments of one pneumatic line. */
#define PNEU_LINE_MAX_SEGMENTS 48

/** A pneumatic line (hose or tube) between two nodes, in lumped segments (src/circuit/line.c,
 * docs/lines.md): N cells of volume A·L/N (mass) and the faces between them (momentum). */
typedef struct pneu_line_params {
  double length;    /**< [m] length L_л; 0: the line vanishes (its ends are one node) */
  double d;         /**< [m] inner diameter d_л, A = π d²/4 */
  double roughness; /**< [m] absolute wall roughness ε (friction factor, Churchill 1977) */
  double segments;  /**< [-] number of cells N, a whole number 1..PNEU_LINE_MAX_SEGMENTS */
} pneu_line_params;

/** A netlist component's own parameters (an inline "params": {...}, or --set
 * netlist.NAME.KEY=VALUE), in the layout of its type's parameter struct. One union for every
 * type that carries its own: a type whose struct fits `raw` adds no field to pneu_params. */
typedef union pneu_own_params {
  pneu_restriction restriction;       /**< "restriction", "muffler" */
  pneu_check_throttle check_throttle; /**< "check_throttle" */
  pneu_line_params line;              /**< "line" */
  pneu_carriage_params body;          /**< "body" */
  pneu_brake_params brake;            /**< "brake" */
  double raw[24];                     /**< the size every type's struct must fit */
} pneu_own_params;

/** Restrictions of the circuit (eqs. 12-16). Each is a pneu_restriction at an opening u. */
typedef struct pneu_valve_params {
  pneu_restriction supply;     /**< Р2 port supply -> chamber 1 (f1, ξ1) */
  pneu_restriction drain_fast; /**< ДР drain path, open while fast (f2 = π d2²/4, ξ2) */
  pneu_restriction drain_slow; /**< ДР throttle, always open (d2 after x_к) */
  pneu_restriction feed1;      /**< jet sensor feed chamber 1 -> P3 (f3, ξ3) */
  pneu_restriction nozzle1;    /**< jet nozzle 1 exhaust P3 -> atmosphere (f4, ξ4) */
  pneu_restriction feed2;      /**< jet sensor feed chamber 1 -> P4 (f5, ξ5) */
  pneu_restriction nozzle2;    /**< jet nozzle 2 exhaust P4 -> atmosphere (f6, ξ6) */
  pneu_restriction brake_fill; /**< Р3 port supply -> P5 */
  pneu_restriction brake_vent; /**< Р3 port P5 -> atmosphere (muffler) */
  pneu_restriction pilot;      /**< pilot solenoid port supply <-> P_y (circuit level) */
  pneu_restriction prop_supply;  /**< proportional Р2: P -> A and P -> B at full opening */
  pneu_restriction prop_exhaust; /**< proportional Р2: A -> T and B -> T at full opening */
  double exhaust_volume;       /**< [m³] volume of a distributor's exhaust port ahead of its
                                    muffler (netlist chambers) */
  pneu_table nozzle1_area;     /**< [m²] area of nozzle 1 exhaust as a function of x, f4(x) */
  pneu_table nozzle2_area;     /**< [m²] area of nozzle 2 exhaust as a function of x, f6(x) */
} pneu_valve_params;

/** Jet sensor lines. */
typedef struct pneu_sensor_params {
  double line_length; /**< [m] sensor line length L_тр */
  double line_d1;     /**< [m] line diameter to nozzle 1, d_тр1 (W3 = L_тр π d²/4) */
  double line_d2;     /**< [m] line diameter to nozzle 2, d_тр2 */
  double pilot_volume;/**< [m³] pilot channel volume W_y (circuit level) */
} pneu_sensor_params;

/** One spool distributor, eqs. (17)-(20). */
typedef struct pneu_spool_params {
  double mass;      /**< [kg] spool mass m_зр */
  double spring;    /**< [N/m] return spring c_пр.р */
  double preload;   /**< [N] spring preload at x = 0 */
  double F_coulomb; /**< [N] Coulomb resistance F_c */
  double stroke;    /**< [m] travel between stops */
  double area;      /**< [m²] end-face area S_p (pilot or differential) */
  double F_em;      /**< [N] electromagnet / stepper force F_эм when energized */
  double k_visc;    /**< [N·s/m] viscous damping of the spool */
} pneu_spool_params;

/** Control strategy: which command drives the main distributor. */
typedef enum pneu_strategy {
  PNEU_STRATEGY_ABCDE = 0,  /**< the trapezoid of Fig. 1 (the PLC's thresholds B, C, D) */
  PNEU_STRATEGY_AFE = 1,    /**< bang-bang: u = +1 until F, u = -1 until v = 0, then u = 0 and
                                 the brake (Fig. 1, trajectory 2) */
  PNEU_STRATEGY_PROFILE = 2, /**< u(t) from a table (piecewise-constant commands) */
  PNEU_STRATEGY_FEEDBACK = 3, /**< the trapezoid's valves, B and D computed in the PLC from the
                                  measured position and speed (control.fb.*) */
  PNEU_STRATEGY_RATE = 4,    /**< the spool rate s(t) from a table, as a fraction of the
                                  stepper's maximum (piecewise constant; the direct method) */
  PNEU_STRATEGY_SERVO = 5    /**< closed-loop position control of the proportional Р2, sampled
                                  (control.servo.*; the sensor of control.fb.*) */
} pneu_strategy;

/** 1 if the strategy commands the proportional Р2 (afe, profile, rate), 0 for the PLC's discrete
 * valves (abcde, feedback). */
static inline int pneu_strategy_proportional(int s) {
  return s == PNEU_STRATEGY_AFE || s == PNEU_STRATEGY_PROFILE || s == PNEU_STRATEGY_RATE ||
         s == PNEU_STRATEGY_SERVO;
}

/** Feedback switching (strategy feedback, program level): the PLC reads the position and the
 * speed with noise and delay and commands B and D from them (src/control/plc.c). */
typedef struct pneu_feedback_params {
  double decel;      /**< [m/s²] deceleration the slow-down B is planned with */
  double creep;      /**< [m] distance left at the positioning speed after the slow-down */
  double brake_time; /**< [s] D when the remaining distance < measured speed × brake_time */
  double delay;      /**< [s] sensor and PLC delay: a command issues this long after its
                          condition was met */
  double noise_x;    /**< [m] RMS noise of the measured position */
  double noise_v;    /**< [m/s] RMS noise of the measured speed */
  double noise_bw;   /**< [Hz] noise bandwidth (its highest frequency) */
  double seed;       /**< the noise's seed (an integer) */
} pneu_feedback_params;

/** The servo positioning controller (strategy servo, src/control/servo.c): every period it
 * reads the position and speed (with the noise and the delay of control.fb.*) and the chamber
 * pressures, and commands the spool
 *   u = sat(kp·e - kv·v_m - kf·(S·(P1 - P2) - F_ext) + fc·sign(e)),  e = X - x_m,
 * the friction compensation fc only while |e| > band; the brake D (and u = 0) at the first
 * sample with |e| <= band and |v_m| <= speed. */
/** Most periods the servo's delay spans, plus one (its command queue). */
#define PNEU_SERVO_QUEUE 64

typedef struct pneu_servo_params {
  double kp;     /**< [1/m] position gain */
  double kv;     /**< [s/m] speed gain */
  double kf;     /**< [1/N] gain on the net pneumatic force (the acceleration without friction) */
  double fc;     /**< [1] friction compensation: opening added towards the target */
  double period; /**< [s] sampling period of the controller */
  double band;   /**< [m] brake when the measured error is within this ... */
  double speed;  /**< [m/s] ... and the measured speed below this */
} pneu_servo_params;

/** Where the AFE switch F is given. */
typedef enum pneu_switch_kind {
  PNEU_SWITCH_POSITION = 0, /**< at x = x_switch */
  PNEU_SWITCH_TIME = 1      /**< at t = t_switch */
} pneu_switch_kind;

/** The proportional 5/3 distributor Р2 driven by a stepper (strategies afe and profile). */
typedef struct pneu_prop_params {
  double deadband;  /**< [-] overlap of the spool as a fraction of the full opening */
  double stroke;    /**< [m] spool travel from centre to full opening */
  double step;      /**< [m] spool travel per motor step */
  double step_rate; /**< [Hz] maximum steps per second */
} pneu_prop_params;

/** How the program level's on/off Р2 ports (supply, drain, fast drain) move. */
typedef enum pneu_r2_drive {
  PNEU_R2_SOLENOID = 0, /**< like every on/off valve: control.valve.delay, then control.valve.tau */
  PNEU_R2_STEPPER = 1   /**< moved by the stepper of the proportional Р2 (control.prop.*): a
                             linear ramp at step_rate·step/stroke, the article's ШД */
} pneu_r2_drive;

/** The on/off valves' switching (src/circuit/valvetiming.c): each PLC command reaches its
 * valve's opening after a delay, then the opening follows a first-order lag; 0 and 0: instant. */
typedef struct pneu_valve_timing_params {
  double delay;  /**< [s] switching delay: the opening starts to move this long after the command */
  double tau;    /**< [s] time constant of the first-order opening after the delay */
  int r2;        /**< pneu_r2_drive of the program level's on/off Р2 */
} pneu_valve_timing_params;

/** The PLC and its switching points. */
typedef struct pneu_control_params {
  pneu_level level;     /**< program (listing thresholds) or circuit (eqs. 1-20) */
  double x_slow;        /**< [m] slow-down point x_к (B) */
  double x_brake;       /**< [m] brake point (D), listing 0.363 */
  double x_close;       /**< [m] supply and drain close, listing x_к + 0.0577 */
  double x_target;      /**< [m] target coordinate E for the positioning error ΔL */
  double accuracy;      /**< [m] ΔL_max: positioned means |x - x_target| <= accuracy */
  double dwell;         /**< [s] after the stop, the carriage must stay within ±accuracy this
                             long, the valves as the controller leaves them, to be positioned */
  double dp_slow;       /**< [Pa] ДД signal P3 - P4 taken as B (circuit) */
  double dp_brake;      /**< [Pa] ДД signal P4 - p_a taken as D (circuit) */
  pneu_spool_params spool1; /**< Р1 jet sensor supply, eq. (17) */
  pneu_spool_params spool2; /**< Р2 main distributor, eq. (18) */
  pneu_spool_params spool3; /**< Р3 pilot-operated brake distributor, eq. (19) */
  pneu_spool_params spool4; /**< discrete-proportional drain device, eq. (20) */
  pneu_strategy strategy;   /**< which command drives Р2 */
  pneu_switch_kind switch_kind; /**< afe: F at a position or at a time */
  double x_switch;          /**< [m] afe: switch F position */
  double t_switch;          /**< [s] afe: switch F time */
  pneu_table profile;       /**< [-] profile: command u from time t [s] on (steps) */
  pneu_prop_params prop;    /**< the proportional distributor */
  pneu_feedback_params fb;  /**< feedback switching (and the servo's sensor) */
  pneu_servo_params servo;  /**< servo positioning */
  double t_brake;           /**< [s] afe, profile: brake D at this time if v > 0 still (0: at
                                 v = 0) */
  pneu_valve_timing_params valve;  /**< the on/off valves' delay and time constant */
} pneu_control_params;

/** Initial state. */
typedef struct pneu_initial_params {
  double p1; /**< [Pa abs] chamber 1 */
  double p2; /**< [Pa abs] chamber 2 */
  double p_sensor; /**< [Pa abs] jet sensor chambers P3, P4 */
} pneu_initial_params;

/** Solver settings that belong to a run. */
typedef struct pneu_sim_params {
  int solver;    /**< pneu_solver: 0 bdf (CVODE), 1 rk45 (ARKODE ERK) */
  double t_end;  /**< [s] end of the simulated interval */
  double dt_out; /**< [s] output interval */
  double rtol;   /**< [-] relative tolerance */
  double atol;   /**< [-] absolute tolerance as a fraction of each state's scale */
  double t_hold; /**< [s] time simulated after the carriage comes to rest braked */
  double max_step; /**< [s] maximum step (0: none) */
  double max_steps; /**< [-] step budget of one run: solver steps of all segments together,
                         an integer; when used up the run fails with PNEU_ESOLVER (0: none) */
  double max_rows; /**< [-] most rows a trace may hold, an integer: t_end/dt_out + 1 is checked
                        against it before a run, and a trace that reaches it ends the run */
  int pressure_reference; /**< how typed absolute pressures are read: 0 absolute, 1 gauge
                               (p_atm added; src/io/config_value.c); values inside are absolute */
  int units; /**< pneu_unit_set of the outputs: 0 si, 1 engineering (the default of --units;
                  values inside are SI whatever it says) */
} pneu_sim_params;

/** Maximum number of components of a netlist given in a parameter file. */
#define PNEU_NETLIST_MAX 40
/** Size of a netlist name field, including the NUL. */
#define PNEU_NETLIST_NAME 24
/** Most signal inputs of one component (a valve's solenoids, a proportional command). */
#define PNEU_COMP_INPUTS 6
/** Size of a signal's name "SOURCE.OUTPUT" (src/circuit/signals.h), including the NUL. */
#define PNEU_SIGNAL_NAME 40

/** One component of a netlist section (see docs/extending.md). Strings, "" when not given. */
typedef struct pneu_component_def {
  char name[PNEU_NETLIST_NAME]; /**< unique name, e.g. "P1", "supply", "dr2" */
  char type[16];                /**< "chamber", "restriction", "muffler", "check_throttle",
                                     "line", "body", "brake", "reservoir", "atmosphere" */
  char a[PNEU_NETLIST_NAME];    /**< restriction: chamber or reservoir its port a is joined to;
                                     body: the chamber pushing it towards +x; brake: its chamber */
  char b[PNEU_NETLIST_NAME];    /**< restriction: chamber or reservoir its port b is joined to;
                                     body: the chamber pushing it towards -x; brake: the body */
  char open[32];                /**< restriction: opening source, e.g. "R2.supply" ("": open) */
  char volume[40];              /**< chamber: volume law ("cylinder.side1", ...) or the key of
                                     a volume parameter ("brake.volume") */
  char params[40];              /**< restriction: its parameter group ("": "valve.NAME");
                                     body: "carriage", brake: "brake" ("": the name) */
  char in[PNEU_COMP_INPUTS][PNEU_SIGNAL_NAME]; /**< a part's inputs bound to signals, in the
                                     order of its type's inputs ("in": {"sol14": "SEQ.Y1"};
                                     "": not bound; src/circuit/signals.h) */
  int in_line, in_col;          /**< where its "in" is given (0: nowhere) */
  int line, col;                /**< where the component is given in its file (0: nowhere) */
  int port_line[3], port_col[3];/**< where a, b, open (restriction) or volume (chamber) are */
  int own;                      /**< 1: the component's parameters are own_params (its type's
                                     fragment, docs/extending.md), not a group of the table */
  pneu_own_params own_params;   /**< its own parameters, SI, when own is 1 */
} pneu_component_def;

/** The components of the gas network and how they are joined (file section "netlist"). */
typedef struct pneu_netlist_def {
  int n; /**< number of components; 0: the reference netlist of control.level and strategy
              (the article's drive, data/netlist/NAME.json compiled into the library) */
  pneu_component_def c[PNEU_NETLIST_MAX];
} pneu_netlist_def;

/** The lines of a netlist: four parameter groups (line.NAME, like valve.NAME) and the air's
 * viscosity. */
typedef struct pneu_lines_params {
  double mu;              /**< [Pa·s] dynamic viscosity of the air μ */
  pneu_line_params feed;  /**< line.feed: distributor -> chamber 1 */
  pneu_line_params drain; /**< line.drain: chamber 2 -> distributor */
  pneu_line_params line3; /**< line.line3: any other line */
  pneu_line_params line4; /**< line.line4: any other line */
} pneu_lines_params;

/** Most steps, transitions, outputs and actions of a step program (src/control/sequence.c),
 * and the size of a step's or output's name with the NUL. */
#define PNEU_SEQ_STEPS 24
#define PNEU_SEQ_TRANSITIONS 32
#define PNEU_SEQ_OUTPUTS 16
#define PNEU_SEQ_ACTIONS 64
#define PNEU_SEQ_NAME 16

/** A transition's condition: "if" (a comparison) or "after" (the step's timer). */
typedef enum pneu_seq_cond_kind {
  PNEU_SEQ_IF = 0,   /**< REF >= value (above) or REF <= value: REF a signal, BODY.x, CHAMBER.p */
  PNEU_SEQ_AFTER = 1 /**< the step active for value [s] */
} pneu_seq_cond_kind;

/** A transition of a step program: from step `from` to step `to` when its condition holds. */
typedef struct pneu_seq_transition {
  int from, to;               /**< step indices */
  int kind;                   /**< pneu_seq_cond_kind */
  char ref[PNEU_SIGNAL_NAME]; /**< IF: "LS2.out" (a signal), "carriage.x", "P1.p" */
  int above;                  /**< IF: 1 REF >= value, 0 REF <= value */
  double value;               /**< SI: [m], [Pa] absolute, [1] a signal; AFTER: [s] */
  char text[48];              /**< the condition as written, for events and messages */
  int line, col;              /**< where it is given (0: nowhere) */
} pneu_seq_transition;

/** An action of a step: output `output` takes `value` while the step is active ("actions"),
 * or from its entry on until another step sets it ("set", stored). */
typedef struct pneu_seq_action {
  int step, output, stored;
  double value;
} pneu_seq_action;

/** A step program (the netlist component of type "sequence", docs/parts.md): steps, the
 * first one initial; outputs, the signals "COMP.OUTPUT" the program drives; actions and
 * transitions. nsteps 0: none. One per drive. */
typedef struct pneu_sequence_def {
  int nsteps;
  char comp[PNEU_NETLIST_NAME];                  /**< its component's name */
  char step[PNEU_SEQ_STEPS][PNEU_SEQ_NAME];
  int final[PNEU_SEQ_STEPS];                     /**< 1: a step with no successor by design */
  int step_line[PNEU_SEQ_STEPS], step_col[PNEU_SEQ_STEPS];
  int noutputs;
  char output[PNEU_SEQ_OUTPUTS][PNEU_SEQ_NAME];
  double init[PNEU_SEQ_OUTPUTS];                 /**< the value outside every step's action */
  int nactions;
  pneu_seq_action action[PNEU_SEQ_ACTIONS];
  int ntrans;
  pneu_seq_transition trans[PNEU_SEQ_TRANSITIONS];
} pneu_sequence_def;

/** All parameters of one drive. */
typedef struct pneu_params {
  pneu_gas gas;
  pneu_cylinder_params cylinder;
  pneu_carriage_params carriage;
  pneu_brake_params brake;
  pneu_valve_params valve;
  pneu_sensor_params sensor;
  pneu_control_params control;
  pneu_initial_params initial;
  pneu_sim_params sim;
  pneu_netlist_def netlist; /**< the gas network (n = 0: the reference one of control.level) */
  pneu_lines_params line;   /**< pneumatic lines (netlist type "line", src/circuit/line.c) */
  pneu_sequence_def sequence; /**< the step program of the netlist's sequence component */
} pneu_params;

/** Kind of a parameter table entry. */
typedef enum pneu_param_kind {
  PNEU_PARAM_REAL = 0,  /**< double, SI unit `unit` */
  PNEU_PARAM_ENUM = 1,  /**< int enum, value named by one of `enum_names` */
  PNEU_PARAM_TABLE = 2  /**< pneu_table: [[x, y], ...] with x in m and y in `unit` */
} pneu_param_kind;

/** Range flags. */
enum {
  PNEU_RANGE_MIN_OPEN = 1u, /**< value must be > min (else >= min) */
  PNEU_RANGE_MAX_OPEN = 2u  /**< value must be < max (else <= max) */
};

/** Parameter flags. */
enum {
  PNEU_PARAM_GAUGE_OK = 1u, /**< an absolute pressure: "<number> <unit> gauge" adds gas.p_atm */
  PNEU_PARAM_WHOLE = 2u     /**< a real that must be a whole number (a line's segments) */
};

/** One parameter: everything known about it. */
typedef struct pneu_param_info {
  const char *key;       /**< dotted key path, e.g. "cylinder.bore" */
  pneu_param_kind kind;  /**< real, enum or table */
  size_t offset;         /**< offsetof(pneu_params, field) */
  double def;            /**< default value in SI (enum: index) */
  double min;            /**< lower bound, SI */
  double max;            /**< upper bound, SI */
  unsigned range_flags;  /**< PNEU_RANGE_* */
  const char *unit;      /**< SI unit as a udunits2 string ("m", "Pa", "N.s/m", "1") */
  const char *symbol;    /**< the article's symbol, e.g. "D", "k_вт" ("" if none) */
  const char *equation;  /**< article equation or listing reference, e.g. "(1)", "Fig. 5" */
  const char *source;    /**< origin of the default: article, listing, corrected, identified, assumed */
  const char *desc;      /**< one-line description */
  const char *const *enum_names; /**< NULL-terminated names for PNEU_PARAM_ENUM, else NULL */
  unsigned flags;        /**< PNEU_PARAM_* */
  const char *x_unit;    /**< PNEU_PARAM_TABLE: unit of the abscissa ("m" or "s") */
} pneu_param_info;

/** The parameter table and its length. */
PNEU_API const pneu_param_info *pneu_param_table(size_t *count);

/** Look up a parameter by key path; NULL if unknown. */
PNEU_API const pneu_param_info *pneu_param_find(const char *key);

/**
 * Look up a parameter of the drive p describes: a key of the table (as pneu_param_find), or
 * an instance's own, netlist.NAME.KEY (or netlist.NAME.params.KEY): KEY of the fragment of the
 * type of p's netlist component NAME (pneu_param_fragment; docs/extending.md), with its unit,
 * range and default, at the offset in pneu_params where the engine reads it for NAME: its own
 * parameters (an inline "params", or after --set netlist.NAME.KEY), else the parameter group
 * it reads (then the group's key and this one are one field, shared by every component that
 * names the group). 1 and *out (out->key is key itself: it lives as long as key), or 0 if key
 * is neither. p may be NULL: the table only. out may be NULL.
 */
PNEU_API int pneu_param_lookup(const pneu_params *p, const char *key, pneu_param_info *out);

/** Address of a parameter's field inside p. */
PNEU_API void *pneu_param_ptr(pneu_params *p, const pneu_param_info *info);

/**
 * The parameters the i-th netlist type that carries its own carries (an inline "params":
 * {...} of a netlist component, --set netlist.NAME.KEY=VALUE; docs/extending.md): its type's
 * table fragment, *count entries with keys relative to the instance ("law", "throttle.d") and
 * defaults in `def` (offsets are in the type's parameter struct, not in pneu_params). *type is
 * the type's name. NULL past the last such type (i = 0, 1, ... lists them all).
 */
PNEU_API const pneu_param_info *pneu_param_fragment(int i, const char **type, size_t *count);

/** Fill p with every default of the table (the article's reference drive, program level; no
 * netlist of its own: the engine builds the article's of p's level and strategy). */
PNEU_API void pneu_params_default(pneu_params *p);

/** 1 if value is inside info's range, else 0 (NaN and infinities are never inside). */
PNEU_API int pneu_param_in_range(const pneu_param_info *info, double value);

/** Write "[min, max] unit" style range text for messages and listings. */
PNEU_API void pneu_param_range_text(const pneu_param_info *info, char *buf, size_t size);

/**
 * The display unit of a real parameter: the engineering unit its values are usually written in,
 * chosen by the SI unit (m: mm, Pa: bar, m^3/s: l/min, m^2: mm^2, m^3: cm^3), with the size of
 * one display unit in SI in *scale (may be NULL); NULL if the SI unit is shown as it is.
 */
PNEU_API const char *pneu_param_display_unit(const pneu_param_info *info, double *scale);

/** The range "[min, max] unit" in the display unit; "" if the parameter has none. */
PNEU_API void pneu_param_range_display(const pneu_param_info *info, char *buf, size_t size);

/**
 * For a bare number v that is out of range in SI: "; did you mean \"40 mm\"?" if v in the
 * display unit is inside the range (an absolute pressure also tries v bar gauge, p_atm added:
 * both are named when both fit); "" otherwise.
 */
PNEU_API void pneu_param_unit_hint(const pneu_param_info *info, double v, double p_atm,
                                   char *buf, size_t size);

/**
 * Check every range and every consistency rule (switch points in order and inside the stroke,
 * static >= kinetic friction, tables increasing, ...). On failure err's message names the key
 * and err->key holds it (the first key named, for a rule between two).
 */
PNEU_API pneu_status pneu_params_validate(const pneu_params *p, pneu_error *err);

#ifdef __cplusplus
}
#endif
#endif
