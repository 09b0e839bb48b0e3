/*
 * The stepper (pneudrive/step.h): its commands come from the netlist; driven with the commands
 * the article's PLC gives at the switch times pneu_sim_run located, it reproduces that run; a
 * command set between steps acts from the step boundary on, not before and not later; bad
 * calls are refused without changing the stepper; its phase follows the commands as the model
 * API's does, and with the proportional Р2 as the afe run's for the same spool commands.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "circuit/netlist.h"

static pneu_stepper *make(const pneu_params *p) {
  pneu_error err;
  pneu_stepper *sp = NULL;
  if (pneu_stepper_create(&sp, p, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  return sp;
}

static void set(pneu_stepper *sp, const char *name, int on) {
  pneu_error err;
  const int i = pneu_stepper_find_command(sp, name);
  if (i < 0) {
    print_error("no command %s\n", name);
    fail();
  }
  assert_int_equal(pneu_stepper_set_command(sp, i, on, &err), PNEU_OK);
}

static void advance(pneu_stepper *sp, double t) {
  pneu_error err;
  if (pneu_stepper_advance(sp, t, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
}

static int has(const pneu_stepper *sp, const char *name) {
  return pneu_stepper_find_command(sp, name) >= 0;
}

/* The commands are those the netlist's openings follow, named after their components. */
static void commands_from_netlist(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_stepper *sp = make(&p);
  const char *want[] = {"R2.supply", "R1.sensor", "PLC.feed2", "R2.drain_fast", "R2.drain",
                        "R3.brake"};
  assert_int_equal(pneu_stepper_command_count(sp), 6);
  for (size_t i = 0; i < sizeof want / sizeof want[0]; ++i) assert_true(has(sp, want[i]));
  for (int i = 0; i < 6; ++i) assert_true(pneu_stepper_command(sp, i) == 0.0); /* start off */
  assert_int_equal(pneu_stepper_pressure_count(sp), 5);
  assert_string_equal(pneu_stepper_pressure_name(sp, 4), "P5");
  pneu_stepper_destroy(sp);

  /* without the component feed2 in the netlist, its command is not there */
  load_example(&p, "paper.json");
  if (p.netlist.n == 0) pneu_netlist_reference(p.control.level, &p.netlist); /* the file's */
  int k = 0;
  for (int i = 0; i < p.netlist.n; ++i)
    if (strcmp(p.netlist.c[i].name, "feed2") != 0) p.netlist.c[k++] = p.netlist.c[i];
  assert_int_equal(k, p.netlist.n - 1);
  p.netlist.n = k;
  sp = make(&p);
  assert_int_equal(pneu_stepper_command_count(sp), 5);
  assert_false(has(sp, "PLC.feed2"));
  pneu_stepper_destroy(sp);

  /* the circuit level: Р1 and Р2 are electromagnet spools, the pilot of Р3 a PLC output */
  load_example(&p, "paper_circuit.json");
  sp = make(&p);
  assert_int_equal(pneu_stepper_command_count(sp), 3);
  assert_true(has(sp, "R2.supply") && has(sp, "R1.sensor") && has(sp, "PLC.brake"));
  assert_int_equal(pneu_stepper_pressure_count(sp), 6);
  pneu_stepper_destroy(sp);
}

/* The article's PLC, program level (plc.c): A at 0; B drain_fast off, feed2 on; C supply and
 * drain off; D brake. */
static void plc_command(pneu_stepper *sp, int k) {
  switch (k) {
    case 0:
      set(sp, "R2.supply", 1);
      set(sp, "R2.drain_fast", 1);
      set(sp, "R2.drain", 1);
      set(sp, "R1.sensor", 1);
      break;
    case 1:
      set(sp, "R2.drain_fast", 0);
      set(sp, "PLC.feed2", 1);
      break;
    case 2:
      set(sp, "R2.supply", 0);
      set(sp, "R2.drain", 0);
      set(sp, "R2.drain_fast", 0);
      break;
    case 3: set(sp, "R3.brake", 1); break;
    default: break;
  }
}

/* With the PLC's commands at the times pneu_sim_run located them, the stepper's trajectory at
 * every output instant of the run is the run's: position within 5 µm, the cylinder and brake
 * pressures within 0.01 % of p_м, the jet sensor's lines P3, P4 within 0.5 % (near the nozzle
 * their pressure moves ~1 kPa per µm of x), the same stop (at rest braked) within 5 µm. The
 * difference is the integrator's own error (rtol 1e-6): its step sequences differ after the
 * restarts (the first step size follows the next output time), and at rtol 1e-6 vs 1e-9 the run
 * itself moves D by 2 µs. Measured: 1.9 µm, 12 Pa, 1.1 kPa (P4 near D), 1.2 µm. */
static void reproduces_run(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  assert_true(r.stopped);
  /* the commands in time order: A at 0, B, D (t_cmd holds A, B, C, D; C comes after D at
   * x_close, which the braked carriage of paper.json never reaches) */
  const double tc[4] = {0.0, r.t_cmd[1], r.t_cmd[3], isnan(r.t_cmd[2]) ? INFINITY : r.t_cmd[2]};
  const int cmd[4] = {0, 1, 3, 2};
  assert_true(tc[1] > 0 && tc[2] > tc[1] && tc[3] > tc[2]);

  pneu_stepper *sp = make(&p);
  int next = 0;
  double worst_x = 0, worst_p = 0, worst_s = 0;
  for (size_t i = 0; i < tr.rows; ++i) {
    const double *row = pneu_trace_row(&tr, i);
    const double t = row[PNEU_COL_TIME];
    while (next < 4 && tc[next] <= t) { /* a command at its time, as a step boundary */
      advance(sp, tc[next]);
      plc_command(sp, cmd[next]);
      ++next;
    }
    advance(sp, t);
    double srow[PNEU_COL_COUNT];
    pneu_stepper_trace_row(sp, srow);
    worst_x = fmax(worst_x, fabs(srow[PNEU_COL_X] - row[PNEU_COL_X]));
    for (int c = PNEU_COL_P1; c <= PNEU_COL_P5; ++c) {
      if (c == PNEU_COL_P3 || c == PNEU_COL_P4)
        worst_s = fmax(worst_s, fabs(srow[c] - row[c]));
      else
        worst_p = fmax(worst_p, fabs(srow[c] - row[c]));
    }
  }
  print_message("stepper vs run: max |dx| = %.3g m, max |dp| = %.3g Pa (P1, P2, P5), %.3g Pa "
                "(P3, P4) over %zu rows\n", worst_x, worst_p, worst_s, tr.rows);
  assert_close(worst_x, 0.0, 5e-6);
  assert_close(worst_p, 0.0, 1e-4 * p.gas.p_supply);
  assert_close(worst_s, 0.0, 5e-3 * p.gas.p_supply);
  pneu_step_outputs o;
  pneu_stepper_outputs(sp, &o);
  assert_close(o.x, r.x_stop, 5e-6);
  assert_true(o.at_rest && o.brake_engaged);
  assert_int_equal(o.state, PNEU_STEP_RUNNING);
  assert_close(o.t, r.t_end, 1e-12);
  pneu_stepper_destroy(sp);
  pneu_trace_free(&tr);
}

/* Supply open from 0, closed at t1 by a command set after the step to t1: the supply flow G1
 * is on up to t1 and 0 from t1 on, the same whether t1 is reached in 1 ms steps or in one;
 * closing it a step later (t1 + 1 ms) gives a measurably different state. */
static void command_at_boundary(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  const double t1 = 0.050, dt = 1e-3;
  pneu_stepper *a = make(&p), *b = make(&p), *late = make(&p);
  pneu_stepper *all[] = {a, b, late};
  for (int i = 0; i < 3; ++i) plc_command(all[i], 0);
  for (int k = 1; k * dt <= t1 + 1e-12; ++k) advance(a, k * dt); /* 1 ms steps */
  advance(b, t1);                                                /* one step */
  advance(late, t1);
  double row[PNEU_COL_COUNT];
  pneu_stepper_trace_row(a, row);
  assert_lt(1e-4, row[PNEU_COL_G1]); /* supply flowing at t1 (kg/s) */
  const double p1_t1 = row[PNEU_COL_P1];
  set(a, "R2.supply", 0);
  set(b, "R2.supply", 0);
  advance(a, t1); /* to the same time: applies the command only */
  pneu_stepper_trace_row(a, row);
  assert_true(row[PNEU_COL_G1] == 0.0);
  assert_close(row[PNEU_COL_P1], p1_t1, 0.0); /* the state is continuous at the switch */
  advance(a, t1 + 1e-5);
  pneu_stepper_trace_row(a, row);
  assert_true(row[PNEU_COL_G1] == 0.0); /* and stays shut inside the step */
  advance(late, t1 + dt);
  set(late, "R2.supply", 0);
  const double t2 = t1 + 20e-3;
  advance(a, t2);
  advance(b, t2);
  advance(late, t2);
  double ra[PNEU_COL_COUNT], rb[PNEU_COL_COUNT], rl[PNEU_COL_COUNT];
  pneu_stepper_trace_row(a, ra);
  pneu_stepper_trace_row(b, rb);
  pneu_stepper_trace_row(late, rl);
  /* same boundary, different step sequences: integrator tolerance */
  assert_close(ra[PNEU_COL_X], rb[PNEU_COL_X], 1e-6);
  assert_close(ra[PNEU_COL_P1], rb[PNEU_COL_P1], 1e-4 * p.gas.p_supply);
  /* one step later: chamber 1 got 1 ms more supply; 20 times the tolerance above at least */
  assert_lt(20 * 1e-4 * p.gas.p_supply, fabs(rl[PNEU_COL_P1] - ra[PNEU_COL_P1]));
  for (int i = 0; i < 3; ++i) pneu_stepper_destroy(all[i]);
}

/* Events inside a step are located: the brake commanded at 0.3 s engages (α) and the carriage
 * comes to rest inside one long step, at the same place as in 1 ms steps (1 µm), with either
 * integrator. */
static void events_inside_a_step(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_stepper *a = make(&p), *b = make(&p);
  plc_command(a, 0);
  plc_command(b, 0);
  advance(a, 0.3);
  advance(b, 0.3);
  plc_command(a, 3);
  plc_command(b, 3);
  advance(a, 0.8);
  for (int k = 1; k <= 500; ++k) advance(b, 0.3 + k * 1e-3);
  pneu_step_outputs oa, ob;
  pneu_stepper_outputs(a, &oa);
  pneu_stepper_outputs(b, &ob);
  assert_true(oa.brake_engaged && oa.at_rest && ob.brake_engaged && ob.at_rest);
  assert_close(oa.x, ob.x, 1e-6);
  assert_lt(2, oa.events); /* at least the command, α, the stick */
  /* ARKODE's Dormand–Prince behind the same stepper: the same rest within 0.1 mm (the two
   * solvers' agreement on a cycle, tests/test_cycle.c) */
  p.sim.solver = PNEU_SOLVER_RK45;
  pneu_stepper *c = make(&p);
  plc_command(c, 0);
  advance(c, 0.3);
  plc_command(c, 3);
  advance(c, 0.8);
  pneu_step_outputs oc;
  pneu_stepper_outputs(c, &oc);
  assert_true(oc.brake_engaged && oc.at_rest);
  assert_close(oc.x, oa.x, 1e-4);
  pneu_stepper_destroy(c);
  pneu_stepper_destroy(a);
  pneu_stepper_destroy(b);
}

/* The proportional Р2 (examples/afe.json): its spool position is a command "R2.spool" instead of
 * supply and drain; with the AFE strategy's commands at the times pneu_sim_run located them
 * (u = +1 at 0, u = -1 at F, u = 0 and the brake at v = 0) the stepper rests where the run does,
 * within 5 µm, and the spool ramps at its rate limit: from 0 to +1 in 1/r. */
static int row_stage(const pneu_stepper *sp) {
  double row[PNEU_COL_COUNT];
  pneu_stepper_trace_row(sp, row);
  return (int)row[PNEU_COL_STAGE];
}

/* The stage column of a run's trace at its first row at or after t. */
static int trace_stage(const pneu_trace *tr, double t) {
  for (size_t i = 0; i < tr->rows; ++i)
    if (pneu_trace_row(tr, i)[PNEU_COL_TIME] >= t) return (int)pneu_trace_row(tr, i)[PNEU_COL_STAGE];
  return -1;
}

static void proportional_spool(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  pneu_stepper *sp = make(&p);
  assert_true(has(sp, "R2.spool") && has(sp, "R1.sensor") && has(sp, "R3.brake"));
  assert_false(has(sp, "R2.supply"));
  pneu_step_command_info ci;
  assert_int_equal(pneu_stepper_command_info(sp, pneu_stepper_find_command(sp, "R2.spool"), &ci),
                   PNEU_OK);
  assert_int_equal(ci.kind, PNEU_STEP_PROPORTIONAL);
  pneu_error err;
  assert_int_equal(pneu_stepper_set_command(sp, pneu_stepper_find_command(sp, "R2.spool"), 1.5,
                                            &err), PNEU_ERANGE);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  assert_true(r.stopped);
  const double t_f = r.t_cmd[1], t_d = r.t_cmd[3];
  assert_true(t_f > 0 && t_d > t_f);
  const int u = pneu_stepper_find_command(sp, "R2.spool");
  set(sp, "R1.sensor", 1);
  assert_int_equal(pneu_stepper_set_command(sp, u, 1.0, &err), PNEU_OK);
  const double rate = p.control.prop.step_rate * p.control.prop.step / p.control.prop.stroke;
  pneu_step_outputs o;
  if (1.0 / rate < t_f) { /* the ramp ends before F: at 1/r the spool is at +1 */
    advance(sp, 0.5 / rate);
    pneu_stepper_outputs(sp, &o);
    assert_close(o.spool, 0.5, 1e-9);
  }
  /* the stage column: as the afe run's for the same commands, A, then F (the phase B), D */
  assert_int_equal(row_stage(sp), PNEU_PHASE_ACCEL);
  assert_int_equal(trace_stage(&tr, 0.5 * t_f), PNEU_PHASE_ACCEL);
  advance(sp, t_f);
  assert_int_equal(pneu_stepper_set_command(sp, u, -1.0, &err), PNEU_OK);
  advance(sp, t_f); /* applies it */
  assert_int_equal(row_stage(sp), PNEU_PHASE_SLOW);
  assert_int_equal(trace_stage(&tr, 0.5 * (t_f + t_d)), PNEU_PHASE_SLOW);
  advance(sp, t_d);
  assert_int_equal(pneu_stepper_set_command(sp, u, 0.0, &err), PNEU_OK);
  set(sp, "R3.brake", 1);
  advance(sp, t_d);
  assert_int_equal(row_stage(sp), PNEU_PHASE_BRAKE);
  assert_int_equal(trace_stage(&tr, t_d + 1e-3), PNEU_PHASE_BRAKE);
  advance(sp, r.t_end);
  assert_int_equal(row_stage(sp), PNEU_PHASE_STOPPED);
  pneu_stepper_outputs(sp, &o);
  print_message("afe: stepper x %.7f m, run x %.7f m\n", o.x, r.x_stop);
  assert_close(o.x, r.x_stop, 5e-6);
  assert_true(o.at_rest && o.brake_engaged);
  pneu_trace_free(&tr);
  pneu_stepper_destroy(sp);
}

/* The stage column of the stepper: the phase the commands fed from outside stand for, as the
 * model API (pneu_model with external commands, the FMU's) reports it for the same commands.
 * One command of the article's PLC after the other, each applied at a step boundary: every off
 * (the start) C 3; A 1; B 2; C 3; D 4; the carriage at rest braked E 5. The circuit level has no
 * B of its own (spool 4 throttles the drain): A 1, Р2 de-energised C 3, the pilot D 4. The
 * phase is discrete: exact equality. */
typedef struct phase_pair {
  pneu_stepper *sp;
  pneu_model *m;
  double *y; /* the model's state, at its start: the phase follows the commands alone */
} phase_pair;

static const struct {
  const char *name;
  pneu_model_input in;
} cmd_inputs[] = {{"R2.supply", PNEU_INPUT_CMD_SUPPLY},
                  {"R2.drain_fast", PNEU_INPUT_CMD_DRAIN_FAST},
                  {"R2.drain", PNEU_INPUT_CMD_DRAIN},
                  {"PLC.feed2", PNEU_INPUT_CMD_FEED2},
                  {"R1.sensor", PNEU_INPUT_CMD_SENSOR},
                  {"R3.brake", PNEU_INPUT_CMD_BRAKE},
                  {"PLC.brake", PNEU_INPUT_CMD_BRAKE}};

/* Command `name` on or off in both. */
static void both_set(phase_pair *pp, const char *name, int on) {
  set(pp->sp, name, on);
  for (size_t i = 0; i < sizeof cmd_inputs / sizeof cmd_inputs[0]; ++i)
    if (strcmp(cmd_inputs[i].name, name) == 0) {
      assert_int_equal(pneu_model_set_input(pp->m, cmd_inputs[i].in, on), PNEU_OK);
      return;
    }
  fail_msg("no model input for %s", name);
}

/* The commands set since applied at the stepper's current time (a step boundary: advancing to
 * the same time applies them only) and by the model's event update: both report `want`. */
static void both_phase(phase_pair *pp, int want) {
  const double t = pneu_stepper_time(pp->sp);
  advance(pp->sp, t);
  (void)pneu_model_event_update(pp->m, t, pp->y, NULL, NULL, NULL, 0);
  assert_int_equal(row_stage(pp->sp), want);
  assert_int_equal(pneu_model_get_modes(pp->m).phase, want);
}

static phase_pair phase_pair_make(const pneu_params *p) {
  pneu_error err;
  phase_pair pp = {.sp = make(p)};
  if (pneu_model_create(&pp.m, p, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  pp.y = calloc((size_t)pneu_model_state_count(pp.m), sizeof *pp.y);
  assert_non_null(pp.y);
  pneu_model_set_external(pp.m, 1);
  for (int in = PNEU_INPUT_CMD_SUPPLY; in < PNEU_INPUT_COUNT; ++in) /* off, as the stepper's */
    assert_int_equal(pneu_model_set_input(pp.m, (pneu_model_input)in, 0.0), PNEU_OK);
  pneu_model_initial(pp.m, pp.y);
  return pp;
}

static void phase_pair_free(phase_pair *pp) {
  pneu_stepper_destroy(pp->sp);
  pneu_model_destroy(pp->m);
  free(pp->y);
}

static void phase_follows_commands(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  phase_pair pp = phase_pair_make(&p);
  assert_int_equal(row_stage(pp.sp), PNEU_PHASE_CLOSED); /* every command off */
  assert_int_equal(pneu_model_get_modes(pp.m).phase, PNEU_PHASE_CLOSED);
  both_set(&pp, "R2.supply", 1); /* A at 0 */
  both_set(&pp, "R2.drain_fast", 1);
  both_set(&pp, "R2.drain", 1);
  both_set(&pp, "R1.sensor", 1);
  both_phase(&pp, PNEU_PHASE_ACCEL);
  advance(pp.sp, 0.12);
  both_set(&pp, "R2.drain_fast", 0); /* B */
  both_set(&pp, "PLC.feed2", 1);
  both_phase(&pp, PNEU_PHASE_SLOW);
  advance(pp.sp, 0.16);
  both_set(&pp, "R2.supply", 0); /* C */
  both_set(&pp, "R2.drain", 0);
  both_phase(&pp, PNEU_PHASE_CLOSED);
  advance(pp.sp, 0.17);
  pneu_step_outputs o;
  pneu_stepper_outputs(pp.sp, &o);
  assert_lt(0.01, o.v); /* [m/s] the carriage still moves at D */
  both_set(&pp, "R3.brake", 1); /* D */
  both_phase(&pp, PNEU_PHASE_BRAKE);
  advance(pp.sp, 1.0); /* E: the brake engages and holds the carriage */
  pneu_stepper_outputs(pp.sp, &o);
  assert_true(o.at_rest && o.brake_engaged);
  assert_int_equal(row_stage(pp.sp), PNEU_PHASE_STOPPED);
  phase_pair_free(&pp);

  load_example(&p, "paper_circuit.json");
  pp = phase_pair_make(&p);
  assert_int_equal(row_stage(pp.sp), PNEU_PHASE_CLOSED);
  assert_int_equal(pneu_model_get_modes(pp.m).phase, PNEU_PHASE_CLOSED);
  both_set(&pp, "R2.supply", 1); /* A at 0: Р2 and Р1 energised */
  both_set(&pp, "R1.sensor", 1);
  both_phase(&pp, PNEU_PHASE_ACCEL);
  advance(pp.sp, 0.2);
  pneu_stepper_outputs(pp.sp, &o);
  assert_lt(0.01, o.v); /* [m/s] moving */
  both_set(&pp, "R2.supply", 0); /* C: Р2 de-energised */
  both_phase(&pp, PNEU_PHASE_CLOSED);
  both_set(&pp, "PLC.brake", 1); /* D: the pilot of Р3 */
  both_phase(&pp, PNEU_PHASE_BRAKE);
  phase_pair_free(&pp);
}

static void bad_calls(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_stepper *sp = make(&p);
  pneu_step_outputs o0;
  pneu_stepper_outputs(sp, &o0);
  pneu_error err;
  assert_int_equal(pneu_stepper_set_command(sp, 99, 1, &err), PNEU_EINVAL);
  assert_int_equal(pneu_stepper_set_command(sp, 0, NAN, &err), PNEU_EINVAL);
  assert_true(pneu_stepper_command(sp, 0) == 0.0);
  advance(sp, 0.01);
  assert_int_equal(pneu_stepper_advance(sp, 0.005, &err), PNEU_EINVAL);
  assert_int_equal(pneu_stepper_advance(sp, INFINITY, &err), PNEU_EINVAL);
  assert_close(pneu_stepper_time(sp), 0.01, 0.0);
  assert_true(isnan(pneu_stepper_pressure(sp, 99)));
  assert_null(pneu_stepper_pressure_name(sp, -1));
  /* nothing commanded: the drive stays at rest at its start */
  pneu_step_outputs o;
  pneu_stepper_outputs(sp, &o);
  assert_true(o.at_rest);
  assert_close(o.x, o0.x, 1e-9);
  assert_lt(o0.x, 0.0); /* resting on the low end stop's spring (pneu_circuit_initial) */
  assert_int_equal(pneu_stepper_reset(sp, &err), PNEU_OK);
  assert_close(pneu_stepper_time(sp), 0.0, 0.0);
  pneu_stepper_destroy(sp);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(commands_from_netlist), cmocka_unit_test(reproduces_run),
      cmocka_unit_test(command_at_boundary), cmocka_unit_test(events_inside_a_step),
      cmocka_unit_test(proportional_spool),
      cmocka_unit_test(bad_calls), cmocka_unit_test(phase_follows_commands)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
