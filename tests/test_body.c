/*
 * The carriage and the brake as netlist components (issue 10): a "body" whose ports a and b are
 * the chambers pushing it towards +x and -x on the piston area, with its mass, friction and end
 * stops from the parameter group "carriage"; a "brake" whose port a is the chamber that drives
 * it and port b the body its pad holds, parameters "brake". Facts checked:
 *   - the reference netlist with the body and the brake written out as components (joined as
 *     the engine joins them without: P1, P2; P5, carriage) gives the reference trace exactly
 *     (every value of every row equal, both levels);
 *   - the ports decide the force: the body joined the other way round (a = P2, b = P1) is
 *     pushed onto its low stop by the supply in chamber 1 and stays there (x <= 0 over 0.3 s,
 *     the stop's spring deflection at most S·p_м/k_stop), while joined the right way it travels
 *     more than 0.2 m in the same time;
 *   - the Jacobian follows the ports: dv'/dp of the face chambers is ±S/m (relative 1e-12) for
 *     the swapped body, against central differences of the right-hand side (1e-6);
 *   - a body and a brake carry their own parameters (body.c, brake.c): with
 *     --set netlist.carriage.mass=9kg and netlist.brake.k_t=0.3 on the components (which copy
 *     their groups first) and the groups carriage.*, brake.* then made absurd (60 kg, k_t 5),
 *     the trace is bit for bit the one of the old form with carriage.mass 9 kg, brake.k_t 0.3
 *     (so the engine reads the instances, not the groups), and differs from the reference's;
 *     an own F_static below the own F_coulomb is refused naming the instance's keys;
 *   - the old keys reach the instances (issue 23: the engine reads each body's and brake's
 *     parameters where they are, nothing is copied over the groups): with the body and brake
 *     carrying their own parameters, --set netlist.carriage.mass=9kg changes the trace, and
 *     --set carriage.mass=9kg and brake.k_t=0.3 (the old names of the article's body and brake)
 *     give the same trace bit for bit as the instance keys; pneu_param_lookup resolves
 *     carriage.mass to the instance's field; the FMU's model lists no carriage.* group then
 *     (only netlist.carriage.*), its F_ext input starts at the instance's F_ext and drives it
 *     (a 100 N input changes dv/dt by -100 N/m);
 *   - bad components are refused with the component named: a body whose group has no mass, a
 *     second body, a body's face on a reservoir, a brake's pad on a chamber, a brake without a
 *     brake group, a fifth body (four are accepted), a fifth brake (four are accepted).
 */
#include <math.h>
#include <stdlib.h>
#include <stddef.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/jacobian.h"
#include "pneudrive/model.h"
#include "pneudrive/pneudrive.h"
#include "test_util.h"


/* p's reference netlist written out, plus a body (faces a, b) and the brake on P5. */
static void with_body(pneu_params *p, const char *a, const char *b) {
  pneu_netlist_reference(p->control.level, &p->netlist);
  p->netlist.c[p->netlist.n++] = test_comp("carriage", "body", a, b, "carriage");
  p->netlist.c[p->netlist.n++] = test_comp("brake", "brake", "P5", "carriage", "");
}

static void same_trace(const char *example) {
  pneu_params p, q;
  load_example(&p, example);
  q = p;
  with_body(&q, "P1", "P2");
  pneu_error err;
  assert_int_equal(pneu_params_validate(&q, &err), PNEU_OK);
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&p, &a, &ra);
  run_cycle(&q, &b, &rb);
  assert_int_equal(a.rows, b.rows);
  assert_int_equal(pneu_trace_ncols(&a), pneu_trace_ncols(&b));
  assert_memory_equal(a.data, b.data, a.rows * (size_t)pneu_trace_ncols(&a) * sizeof(double));
  assert_int_equal(a.nevents, b.nevents);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

static void reference_as_components(void **state) {
  (void)state;
  same_trace("paper.json");
  same_trace("paper_circuit.json");
}

static double x_max(const pneu_params *p) {
  pneu_trace tr;
  pneu_result r;
  run_cycle(p, &tr, &r);
  double m = -INFINITY;
  for (size_t i = 0; i < tr.rows; ++i) m = fmax(m, pneu_trace_row(&tr, i)[PNEU_COL_X]);
  pneu_trace_free(&tr);
  return m;
}

static void ports_decide_the_force(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  p.sim.t_end = 0.3;
  pneu_params right = p, swapped = p;
  with_body(&right, "P1", "P2");
  with_body(&swapped, "P2", "P1");
  pneu_error err;
  assert_int_equal(pneu_params_validate(&swapped, &err), PNEU_OK);
  assert_lt(0.2, x_max(&right));
  const double xs = x_max(&swapped);
  assert_true(xs <= 0.0);
  const double S = PNEU_PI * p.cylinder.bore * p.cylinder.bore / 4;
  assert_true(xs >= -S * p.gas.p_supply / p.carriage.stop_stiffness);
}

static void jacobian_follows_ports(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  with_body(&p, "P2", "P1");
  pneu_circuit c;
  pneu_circuit_init(&c, &p);
  double y[PNEU_MAX_STATES], J[PNEU_MAX_STATES * PNEU_MAX_STATES];
  pneu_circuit_initial(&c, y);
  y[c.L.x] = 0.2;
  y[c.L.v] = 0.5;
  y[c.role_ip[PNEU_ROLE_SIDE1]] = 4e5;
  y[c.role_ip[PNEU_ROLE_SIDE2]] = 2e5;
  c.m.body[0] = PNEU_BODY_SLIP_POS;
  c.m.contact[0] = 0;
  const int n = c.L.n;
  pneu_circuit_jacobian(&c, 0.0, y, J);
  const double S = c.body[0].S, m = p.carriage.mass;
  const int p1 = c.role_ip[PNEU_ROLE_SIDE1], p2 = c.role_ip[PNEU_ROLE_SIDE2];
  assert_rel(J[c.L.v * n + p2], S / m, 1e-12); /* port a = P2 pushes towards +x */
  assert_rel(J[c.L.v * n + p1], -S / m, 1e-12);
  for (int j = 0; j < 2; ++j) {
    const int col = j ? p1 : p2;
    double yp[PNEU_MAX_STATES], ym[PNEU_MAX_STATES], fp[PNEU_MAX_STATES], fm[PNEU_MAX_STATES];
    memcpy(yp, y, sizeof yp);
    memcpy(ym, y, sizeof ym);
    const double h = 1e-6 * y[col];
    yp[col] += h;
    ym[col] -= h;
    pneu_circuit_rhs(&c, 0.0, yp, fp);
    pneu_circuit_rhs(&c, 0.0, ym, fm);
    assert_rel(J[c.L.v * n + col], (fp[c.L.v] - fm[c.L.v]) / (2 * h), 1e-6);
  }
}

static void refused(pneu_params *p, const char *needle) {
  pneu_error err;
  assert_int_not_equal(pneu_params_validate(p, &err), PNEU_OK);
  if (!strstr(err.message, needle)) {
    print_error("message lacks \"%s\":\n%s\n", needle, err.message);
    fail();
  }
}

static void bad_components(void **state) {
  (void)state;
  pneu_params base;
  load_example(&base, "paper.json");
  pneu_params p = base;
  pneu_netlist_reference(p.control.level, &p.netlist);
  p.netlist.c[p.netlist.n++] = test_comp("sled", "body", "P1", "P2", "cylinder");
  refused(&p, "netlist.sled: body without mass: no parameter cylinder.mass");
  p = base;
  pneu_netlist_reference(p.control.level, &p.netlist);
  p.netlist.c[p.netlist.n++] = test_comp("sled", "body", "P1", "P2", ""); /* group = its name */
  refused(&p, "netlist.sled: body without mass: no parameter sled.mass");
  p = base;
  with_body(&p, "P1", "P2");
  for (int k = 2; k <= 5; ++k) { /* up to four bodies; a fifth is refused */
    char name[8];
    snprintf(name, sizeof name, "b%d", k);
    p.netlist.c[p.netlist.n++] = test_comp(name, "body", "P3", "P4", "carriage");
  }
  refused(&p, "netlist.b5: body 5; a drive has at most 4 bodies");
  p.netlist.n--;
  pneu_error err4;
  assert_int_equal(pneu_params_validate(&p, &err4), PNEU_OK);
  for (int k = 2; k <= 5; ++k) { /* up to four brakes (with_body's the first); a fifth refused */
    char name[8];
    snprintf(name, sizeof name, "br%d", k);
    p.netlist.c[p.netlist.n++] = test_comp(name, "brake", "P5", "carriage", "brake");
  }
  refused(&p, "netlist.br5: brake 5; a drive has at most 4 brakes");
  p.netlist.n--;
  assert_int_equal(pneu_params_validate(&p, &err4), PNEU_OK);
  p = base;
  with_body(&p, "P1", "Pa");
  refused(&p, "netlist.carriage.b: joined to \"Pa\", a reservoir: a body's face takes a chamber");
  p = base;
  with_body(&p, "P1", "P2");
  snprintf(p.netlist.c[p.netlist.n - 1].b, sizeof p.netlist.c[0].b, "P2");
  refused(&p, "netlist.brake.b: joined to \"P2\", a chamber: a brake's pad takes a body");
  p = base;
  with_body(&p, "P1", "P2");
  snprintf(p.netlist.c[p.netlist.n - 1].params, sizeof p.netlist.c[0].params, "carriage");
  refused(&p, "netlist.brake: no parameters carriage.* for a brake");
}

/* the traces of p and q: equal bit for bit (equal 1) or not (0) */
static void trace_equal(const pneu_params *p, const pneu_params *q, int equal) {
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(p, &a, &ra);
  run_cycle(q, &b, &rb);
  const size_t n = a.rows * (size_t)pneu_trace_ncols(&a) * sizeof(double);
  if (equal) {
    assert_int_equal(a.rows, b.rows);
    assert_memory_equal(a.data, b.data, n);
  } else {
    assert_true(a.rows != b.rows || memcmp(a.data, b.data, n) != 0);
  }
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

static void set(pneu_params *p, const char *assignment) {
  pneu_error err;
  if (pneu_params_set(p, assignment, &err) != PNEU_OK) {
    print_error("%s\n", err.message);
    fail();
  }
}

static void own_body_and_brake(void **state) {
  (void)state;
  pneu_params ref, old, own;
  load_example(&ref, "paper.json");
  old = ref; /* the old form: the groups carriage.*, brake.* */
  with_body(&old, "P1", "P2");
  old.carriage.mass = 9.0;
  old.brake.k_t = 0.3;
  own = ref; /* the same values on the instances; the groups then changed */
  with_body(&own, "P1", "P2");
  set(&own, "netlist.carriage.mass=9 kg");
  set(&own, "netlist.brake.params.k_t=0.3");
  own.carriage.mass = 60.0;
  own.brake.k_t = 5.0;
  pneu_error err;
  if (pneu_params_validate(&own, &err) != PNEU_OK) fail_msg("%s", err.message);
  assert_true(own.netlist.c[own.netlist.n - 2].own && own.netlist.c[own.netlist.n - 1].own);
  trace_equal(&old, &own, 1);
  trace_equal(&ref, &own, 0);
  set(&own, "netlist.carriage.F_static=10 N"); /* below its F_coulomb, 29.4 N */
  refused(&own, "netlist.carriage.params.F_static: 10 N must be >= netlist.carriage.params.F_coulomb (29.4 N)");
  assert_int_not_equal(pneu_params_validate(&own, &err), PNEU_OK); /* keyed for the loader */
  assert_string_equal(err.key, "netlist.carriage.params.F_static,netlist.carriage.params.F_coulomb");
}

/* The body and the brake of the reference netlist carrying their own parameters (a copy of
 * the groups: the same drive). */
static void own_form(pneu_params *p) {
  load_example(p, "paper.json");
  with_body(p, "P1", "P2");
  set(p, "netlist.carriage.mass=6 kg"); /* the group's value: the same drive, own parameters */
  set(p, "netlist.brake.k_t=0.4");
  assert_true(p->netlist.c[p->netlist.n - 2].own && p->netlist.c[p->netlist.n - 1].own);
}

static void old_keys_reach_instances(void **state) {
  (void)state;
  pneu_params base, inst, alias;
  own_form(&base);
  assert_true(base.carriage.mass == 6.0); /* the example's */
  inst = alias = base;
  set(&inst, "netlist.carriage.mass=9 kg");
  set(&inst, "netlist.brake.k_t=0.3");
  trace_equal(&base, &inst, 0); /* the instance's key changes the result */
  set(&alias, "carriage.mass=9 kg");
  set(&alias, "brake.k_t=0.3");
  assert_true(alias.carriage.mass == 6.0); /* the group is untouched ... */
  trace_equal(&inst, &alias, 1);                      /* ... the instance reached */
  pneu_param_info a, b;
  assert_true(pneu_param_lookup(&alias, "carriage.mass", &a));
  assert_true(pneu_param_lookup(&alias, "netlist.carriage.mass", &b));
  assert_int_equal(a.offset, b.offset);
  assert_true(*(const double *)pneu_param_ptr(&alias, &a) == 9.0);
  /* the old form: carriage.* is the group the body reads */
  pneu_params old;
  load_example(&old, "paper.json");
  with_body(&old, "P1", "P2");
  assert_true(pneu_param_lookup(&old, "carriage.mass", &a));
  assert_int_equal(a.offset, offsetof(pneu_params, carriage.mass));
}

static void fmu_reads_instances(void **state) {
  (void)state;
  pneu_params p;
  own_form(&p);
  set(&p, "netlist.carriage.F_ext=20 N");
  pneu_model *m;
  pneu_error err;
  assert_int_equal(pneu_model_create(&m, &p, &err), PNEU_OK);
  int group = 0, own = 0;
  for (int i = 0; i < pneu_model_var_count(m); ++i) {
    const pneu_model_var *v = pneu_model_var_at(m, i);
    if (v->kind != PNEU_VARK_PARAM) continue;
    group += strncmp(v->name, "carriage.", 9) == 0 || strncmp(v->name, "brake.", 6) == 0;
    own += strcmp(v->name, "netlist.carriage.mass") == 0 || strcmp(v->name, "netlist.brake.k_t") == 0;
    assert_string_not_equal(v->name, "netlist.carriage.F_ext"); /* the input's */
  }
  assert_int_equal(group, 0);
  assert_int_equal(own, 2);
  assert_true(pneu_model_get_input(m, PNEU_INPUT_F_EXT) == 20.0);
  pneu_model_destroy(m);
  /* the input drives the instance: chamber 1 at 5 bar pushes the body off at the start, so it
   * slides, m dv/dt = S (P1 - P2) - F_ext - ...: 100 N more input, dv/dt 100 N / m lower */
  set(&p, "initial.p1=5 bar");
  assert_int_equal(pneu_model_create(&m, &p, &err), PNEU_OK);
  const int iv = 1;
  assert_string_equal(pneu_model_state_name(m, iv), "v");
  double y[PNEU_MAX_STATES], d0[PNEU_MAX_STATES], d1[PNEU_MAX_STATES];
  pneu_model_initial(m, y);
  assert_int_equal(pneu_model_get_modes(m).carriage, PNEU_BODY_SLIP_POS);
  assert_int_equal(pneu_model_derivatives(m, 0.0, y, d0), PNEU_OK);
  assert_int_equal(pneu_model_set_input(m, PNEU_INPUT_F_EXT, 120.0), PNEU_OK);
  assert_int_equal(pneu_model_derivatives(m, 0.0, y, d1), PNEU_OK);
  assert_rel(d1[iv] - d0[iv], -100.0 / 6.0, 1e-9);
  pneu_model_destroy(m);
}

/* optimal's sensitivities perturb the body where the engine reads it: the drive of afe.json
 * with its body carrying its own parameters (its group then absurd) gives the old form's
 * cycle and sensitivities exactly. */
static void optimal_perturbs_instance(void **state) {
  (void)state;
  pneu_params old, own;
  load_example(&old, "afe.json");
  pneu_netlist_reference_prop(&old.netlist);
  old.netlist.c[old.netlist.n++] = test_comp("carriage", "body", "P1", "P2", "carriage");
  own = old;
  char a[64];
  snprintf(a, sizeof a, "netlist.carriage.mass=%.17g", old.carriage.mass);
  set(&own, a);
  own.carriage = (pneu_carriage_params){.mass = 60, .F_ext = 500, .k_visc = 900,
                                        .F_coulomb = 90, .F_static = 95, .x_init = 0.001,
                                        .stop_stiffness = 1e6, .stop_damping = 1};
  pneu_optimal_options o = pneu_optimal_default_options();
  o.target = old.control.x_target;
  o.accuracy = 5e-4;
  o.tune_abcde = 0;
  pneu_optimal_result *r[2] = {malloc(sizeof *r[0]), malloc(sizeof *r[1])};
  assert_non_null(r[0]);
  assert_non_null(r[1]);
  pneu_error err;
  for (int k = 0; k < 2; ++k)
    if (pneu_optimal(k ? &own : &old, &o, r[k], &err) != PNEU_OK) fail_msg("%s", err.message);
  assert_true(r[0]->afe.t_stop == r[1]->afe.t_stop);
  for (int i = 0; i < PNEU_SENS_COUNT; ++i) {
    print_message("sensitivity %s: old form %.6g m, own %.6g m\n", pneu_sens_name(i),
                  r[0]->afe.sens[i], r[1]->afe.sens[i]);
    assert_true(r[0]->afe.sens[i] == r[1]->afe.sens[i]);
  }
  assert_true(fabs(r[1]->afe.sens[PNEU_SENS_MASS]) > 1e-6); /* a real change, not the group's */
  free(r[0]);
  free(r[1]);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(reference_as_components), cmocka_unit_test(ports_decide_the_force),
      cmocka_unit_test(jacobian_follows_ports), cmocka_unit_test(bad_components),
      cmocka_unit_test(own_body_and_brake), cmocka_unit_test(old_keys_reach_instances),
      cmocka_unit_test(fmu_reads_instances), cmocka_unit_test(optimal_perturbs_instance)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
