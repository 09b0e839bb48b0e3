/*
 * A step program in a parameter file (docs/parts.md §3): the members of a netlist component of
 * a type that carries one (pneu_signal_ops.program, src/circuit/seqpart.c), read into
 * pneu_params.sequence with the place of every step and transition:
 *   {"name": "SEQ", "type": "sequence",
 *    "outputs": {"Y1": 0},
 *    "steps": [{"name": "S0", "actions": {"Y1": 1}},
 *              {"name": "S1", "set": {"Y2": 1}},
 *              {"name": "S2", "final": true}],
 *    "transitions": [{"from": "S0", "to": "S1", "if": "LS2.out"},
 *                    {"from": "S1", "to": "S2", "if": "carriage.x >= 120 mm"},
 *                    {"from": "S2", "to": "S0", "after": "0.5 s"}]}
 * "outputs" (optional) gives outputs and their initial values; any name a step's "actions"
 * (while the step is active) or "set" (stored from its entry on) gives is an output too, 0 at
 * the start unless "outputs" says otherwise. A transition's "if" is a signal ("LS2.out": its
 * value >= 0.5; "not LS2.out": < 0.5) or a comparison "REF >= VALUE" / "REF <= VALUE", REF a
 * signal, BODY.x (VALUE a length) or CHAMBER.p (VALUE a pressure, absolute or marked gauge:
 * "4 bar gauge"); "after" is the step's timer, a time. What REF names is checked with the
 * netlist (seqpart.c), the names of steps and the form of conditions here.
 */
#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/signals.h"
#include "circuit/types.h"
#include "control/sequence.h"
#include "io/config.h"
#include "io/jsonpos.h"

static const char *const step_members = "name, actions, set, final";
static const char *const trans_members = "from, to, if, after";

/* The key the user names path at ("netlist[i]...") by: "netlist.NAME...", into buf. */
static const char *keyof(const pneu_loader *ld, const char *at, char *buf, size_t n) {
  int i = -1, len = 0;
  if (sscanf(at, "netlist[%d]%n", &i, &len) == 1 && len > 0 && i >= 0 &&
      i < PNEU_NETLIST_MAX && ld->p->netlist.c[i].name[0])
    snprintf(buf, n, "netlist.%s%s", ld->p->netlist.c[i].name, at + len);
  else
    snprintf(buf, n, "%s", at);
  return buf;
}

/* An error located at path at ("netlist[i]..."), about the key the user names it by
 * ("netlist.NAME..."). */
static pneu_status sfail(const pneu_loader *ld, pneu_status code, const char *at,
                         const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static pneu_status sfail(const pneu_loader *ld, pneu_status code, const char *at,
                         const char *fmt, ...) {
  char msg[512], key[256];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return pneu_cfg_fail(ld, code, at, keyof(ld, at, key, sizeof key), "%s", msg);
}

/* The index of output name in q, added if new; -1 (and an error) if there is no room. */
static int output_of(const pneu_loader *ld, pneu_sequence_def *q, const char *name,
                     const char *at, pneu_status *st) {
  for (int j = 0; j < q->noutputs; ++j)
    if (strcmp(q->output[j], name) == 0) return j;
  if (!*name || strlen(name) >= PNEU_SEQ_NAME || strchr(name, '.') || strchr(name, ' ')) {
    *st = sfail(ld, PNEU_EKEY, at, "an output's name is a word of 1 to %d "
                        "characters without '.' or ' '", PNEU_SEQ_NAME - 1);
    return -1;
  }
  if (q->noutputs >= PNEU_SEQ_OUTPUTS) {
    *st = sfail(ld, PNEU_ELIMIT, at, "more than %d outputs", PNEU_SEQ_OUTPUTS);
    return -1;
  }
  snprintf(q->output[q->noutputs], sizeof q->output[0], "%s", name);
  q->init[q->noutputs] = 0.0;
  return q->noutputs++;
}

/* A member that must be an object or an array of at most max entries. */
static pneu_status shape(const pneu_loader *ld, const json_t *v, int array, size_t max,
                         const char *at, const char *what) {
  if (array ? !json_is_array(v) : !json_is_object(v))
    return sfail(ld, PNEU_ETYPE, at, "expected %s, got %s", what,
                         pneu_cfg_json_kind(v));
  const size_t n = array ? json_array_size(v) : json_object_size(v);
  if (n > max) return sfail(ld, PNEU_ELIMIT, at, "%zu entries, at most %zu", n, max);
  return PNEU_OK;
}

/* A step's "actions" or "set": {OUTPUT: VALUE, ...}. */
static pneu_status actions(const pneu_loader *ld, pneu_sequence_def *q, int step, const json_t *v,
                           int stored, const char *at) {
  pneu_status st = shape(ld, v, 0, PNEU_SEQ_ACTIONS, at, "{\"OUTPUT\": VALUE, ...}");
  if (st) return st;
  const char *k;
  const json_t *av;
  json_object_foreach((json_t *)v, k, av) {
    if (k[0] == '_') continue;
    char kat[200];
    snprintf(kat, sizeof kat, "%s.%.40s", at, k);
    const int j = output_of(ld, q, k, kat, &st);
    if (j < 0) return st;
    if (q->nactions >= PNEU_SEQ_ACTIONS)
      return sfail(ld, PNEU_ELIMIT, kat, "more than %d actions", PNEU_SEQ_ACTIONS);
    double x = json_is_true(av) ? 1.0 : 0.0; /* a solenoid: true, false */
    char kbuf[256];
    if (!json_is_boolean(av) &&
        (st = pneu_cfg_real(ld, av, "1", 0, kat, keyof(ld, kat, kbuf, sizeof kbuf), &x)))
      return st;
    q->action[q->nactions++] = (pneu_seq_action){step, j, stored, x};
  }
  return PNEU_OK;
}

/* Unknown members of object o (path at) against the ", "-separated list known. */
static pneu_status members_known(const pneu_loader *ld, const json_t *o, const char *at,
                                 const char *known) {
  const char *k;
  const json_t *mv;
  json_object_foreach((json_t *)o, k, mv) {
    (void)mv;
    if (k[0] == '_') continue;
    const char *f = strstr(known, k);
    const size_t n = strlen(k);
    if (f && (f == known || f[-1] == ' ') && (f[n] == ',' || f[n] == '\0')) continue;
    char key[160];
    snprintf(key, sizeof key, "%s.%.40s", at, k);
    return sfail(ld, PNEU_EKEY, key, "unknown member (known: %s)", known);
  }
  return PNEU_OK;
}

/* A string member of o into buf (size n): the step's name, a transition's from and to. */
static pneu_status name_member(const pneu_loader *ld, const json_t *o, const char *key,
                               const char *at, char *buf, size_t n) {
  const json_t *v = json_object_get(o, key);
  char kat[160];
  snprintf(kat, sizeof kat, "%s.%s", at, key);
  if (!v) return sfail(ld, PNEU_EPARSE, at, "no \"%s\"", key);
  const char *s = json_string_value(v);
  if (!s || !*s || strlen(s) >= n)
    return sfail(ld, PNEU_ETYPE, kat, "expected a name of 1 to %zu characters",
                         n - 1);
  snprintf(buf, n, "%s", s);
  return PNEU_OK;
}

static void trim(char *s) {
  size_t n = strlen(s);
  while (n && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
  size_t i = 0;
  while (s[i] && isspace((unsigned char)s[i])) ++i;
  memmove(s, s + i, strlen(s + i) + 1);
}

/* A transition's "if": a signal, "not SIGNAL", or "REF >= VALUE" / "REF <= VALUE". */
static pneu_status condition(const pneu_loader *ld, pneu_seq_transition *tr, const json_t *v,
                             const char *at) {
  const char *s = json_string_value(v);
  if (!s || !*s || strlen(s) >= sizeof tr->text)
    return sfail(ld, PNEU_ETYPE, at, "expected a condition \"SIGNAL\", \"not "
                         "SIGNAL\" or \"REF >= VALUE\" of 1 to %zu characters (REF a signal, "
                         "BODY.x or CHAMBER.p)", sizeof tr->text - 1);
  snprintf(tr->text, sizeof tr->text, "%s", s);
  char ref[sizeof tr->text], val[sizeof tr->text];
  const char *op = strstr(s, ">=");
  if (!op) op = strstr(s, "<=");
  tr->kind = PNEU_SEQ_IF;
  if (!op) {
    snprintf(ref, sizeof ref, "%s", s);
    trim(ref);
    tr->above = 1;
    if (strncmp(ref, "not ", 4) == 0) {
      tr->above = 0;
      memmove(ref, ref + 4, strlen(ref + 4) + 1);
      trim(ref);
    }
    tr->value = 0.5;
  } else {
    snprintf(ref, sizeof ref, "%.*s", (int)(op - s), s);
    snprintf(val, sizeof val, "%s", op + 2);
    trim(ref);
    trim(val);
    tr->above = op[0] == '>';
    const char *dot = strrchr(ref, '.');
    const int pressure = dot && strcmp(dot, ".p") == 0;
    const char *unit = !dot ? "1" : strcmp(dot, ".x") == 0 ? "m" : pressure ? "Pa" : "1";
    json_t *jv = json_string(val);
    if (!jv) return sfail(ld, PNEU_ENOMEM, at, "out of memory");
    char *end;
    const double num = strtod(val, &end);
    pneu_status st;
    if (*val && !*end) { /* a bare number: the unit's SI */
      json_decref(jv);
      jv = json_real(num);
    }
    char kbuf[256];
    st = pneu_cfg_real(ld, jv, unit, pressure, at, keyof(ld, at, kbuf, sizeof kbuf),
                       &tr->value);
    json_decref(jv);
    if (st) return st;
  }
  if (!*ref || strlen(ref) >= sizeof tr->ref || strchr(ref, ' '))
    return sfail(ld, PNEU_EPARSE, at, "\"%s\": expected \"SIGNAL\", \"not SIGNAL\" "
                         "or \"REF >= VALUE\" / \"REF <= VALUE\" (REF a signal SOURCE.OUTPUT, "
                         "BODY.x or CHAMBER.p)", s);
  snprintf(tr->ref, sizeof tr->ref, "%s", ref);
  return PNEU_OK;
}

pneu_status pneu_cfg_sequence_read(const pneu_loader *ld, const json_t *o, int i) {
  const pneu_component_def *c = &ld->p->netlist.c[i];
  const pneu_comp_type *t = pneu_comp_type_find(c->type);
  const int program = t && t->signal && t->signal->program;
  const json_t *steps = json_object_get(o, "steps"), *trans = json_object_get(o, "transitions");
  const json_t *outs = json_object_get(o, "outputs");
  char at[64], key[96];
  if (!program) {
    const char *m = steps ? "steps" : trans ? "transitions" : outs ? "outputs" : NULL;
    if (!m) return PNEU_OK;
    snprintf(at, sizeof at, "netlist[%d].%s", i, m);
    snprintf(key, sizeof key, "netlist.%.24s.%s", c->name, m);
    return sfail(ld, PNEU_EKEY, at, "a %s carries no step program (a sequence "
                         "does)", c->type);
  }
  pneu_sequence_def *q = &ld->p->sequence;
  if (q->nsteps > 0 && strcmp(q->comp, c->name) != 0) return PNEU_OK; /* a second: the check */
  memset(q, 0, sizeof *q);
  snprintf(q->comp, sizeof q->comp, "%s", c->name);
  pneu_status st;
  if (outs) {
    snprintf(at, sizeof at, "netlist[%d].outputs", i);
    if ((st = shape(ld, outs, 0, PNEU_SEQ_OUTPUTS, at, "{\"OUTPUT\": INITIAL VALUE, ...}")))
      return st;
    const char *k;
    const json_t *ov;
    json_object_foreach((json_t *)outs, k, ov) {
      if (k[0] == '_') continue;
      char kat[200];
      snprintf(kat, sizeof kat, "%s.%.40s", at, k);
      const int j = output_of(ld, q, k, kat, &st);
      if (j < 0) return st;
      char kbuf[256];
      if ((st = pneu_cfg_real(ld, ov, "1", 0, kat, keyof(ld, kat, kbuf, sizeof kbuf),
                              &q->init[j])))
        return st;
    }
  }
  snprintf(at, sizeof at, "netlist[%d].steps", i);
  if (!steps)
    return sfail(ld, PNEU_EPARSE, at, "a sequence without steps (\"steps\": "
                         "[{\"name\": \"S0\", \"actions\": {...}}, ...])");
  if ((st = shape(ld, steps, 1, PNEU_SEQ_STEPS, at, "an array of steps [{\"name\": ...}, ...]")))
    return st;
  for (size_t j = 0; j < json_array_size(steps); ++j) {
    const json_t *so = json_array_get(steps, j);
    char sat[96];
    snprintf(sat, sizeof sat, "%s[%zu]", at, j);
    if (!json_is_object(so))
      return sfail(ld, PNEU_ETYPE, sat, "expected a step {\"name\": ..., "
                           "\"actions\": {...}}, got %s", pneu_cfg_json_kind(so));
    if ((st = members_known(ld, so, sat, step_members))) return st;
    const int s = q->nsteps;
    if ((st = name_member(ld, so, "name", sat, q->step[s], sizeof q->step[s]))) return st;
    if (pneu_seq_step_find(q, q->step[s]) >= 0) {
      char kat[128];
      snprintf(kat, sizeof kat, "%s.name", sat);
      return sfail(ld, PNEU_ECONSIST, kat, "a second step \"%s\"", q->step[s]);
    }
    if (ld->text) (void)pneu_json_locate(ld->text, ld->len, sat, &q->step_line[s], &q->step_col[s]);
    q->nsteps = s + 1;
    const json_t *fv = json_object_get(so, "final");
    if (fv && !json_is_boolean(fv)) {
      char kat[128];
      snprintf(kat, sizeof kat, "%s.final", sat);
      return sfail(ld, PNEU_ETYPE, kat, "expected true or false, got %s",
                           pneu_cfg_json_kind(fv));
    }
    q->final[s] = fv && json_is_true(fv);
    const char *am[] = {"actions", "set"};
    for (int m = 0; m < 2; ++m) {
      const json_t *av = json_object_get(so, am[m]);
      char aat[128];
      snprintf(aat, sizeof aat, "%s.%s", sat, am[m]);
      if (av && (st = actions(ld, q, s, av, m, aat))) return st;
    }
  }
  snprintf(at, sizeof at, "netlist[%d].transitions", i);
  if (!trans) trans = json_array(); /* none: the check says which step has no successor */
  else json_incref((json_t *)trans);
  st = shape(ld, trans, 1, PNEU_SEQ_TRANSITIONS, at, "an array of transitions [{\"from\": ..., "
             "\"to\": ..., \"if\": ...}, ...]");
  for (size_t k = 0; st == PNEU_OK && k < json_array_size(trans); ++k) {
    const json_t *to = json_array_get(trans, k);
    char tat[96], buf[PNEU_SEQ_NAME + 8];
    snprintf(tat, sizeof tat, "%s[%zu]", at, k);
    if (!json_is_object(to)) {
      st = sfail(ld, PNEU_ETYPE, tat, "expected a transition {\"from\": ..., "
                         "\"to\": ..., \"if\": ...}, got %s", pneu_cfg_json_kind(to));
      break;
    }
    if ((st = members_known(ld, to, tat, trans_members))) break;
    pneu_seq_transition *tr = &q->trans[q->ntrans];
    memset(tr, 0, sizeof *tr);
    if (ld->text) (void)pneu_json_locate(ld->text, ld->len, tat, &tr->line, &tr->col);
    const char *ends[] = {"from", "to"};
    int *idx[] = {&tr->from, &tr->to};
    for (int e = 0; st == PNEU_OK && e < 2; ++e) {
      if ((st = name_member(ld, to, ends[e], tat, buf, sizeof buf))) break;
      *idx[e] = pneu_seq_step_find(q, buf);
      if (*idx[e] < 0) {
        char kat[128], names[PNEU_SEQ_STEPS * (PNEU_SEQ_NAME + 2)];
        size_t len = 0;
        names[0] = '\0';
        for (int s = 0; s < q->nsteps && len < sizeof names; ++s)
          len += (size_t)snprintf(names + len, sizeof names - len, "%s%s", s ? ", " : "",
                                  q->step[s]);
        snprintf(kat, sizeof kat, "%s.%s", tat, ends[e]);
        st = sfail(ld, PNEU_ECONSIST, kat, "no step \"%s\" (steps: %s)", buf,
                           names);
      }
    }
    if (st) break;
    const json_t *cv = json_object_get(to, "if"), *av = json_object_get(to, "after");
    if (!cv == !av) {
      st = sfail(ld, PNEU_EPARSE, tat, "a transition has one condition: \"if\" "
                         "(a signal or a comparison) or \"after\" (the step's time)");
      break;
    }
    char cat[128];
    snprintf(cat, sizeof cat, "%s.%s", tat, cv ? "if" : "after");
    if (cv) {
      st = condition(ld, tr, cv, cat);
    } else {
      tr->kind = PNEU_SEQ_AFTER;
      char kbuf[256];
      st = pneu_cfg_real(ld, av, "s", 0, cat, keyof(ld, cat, kbuf, sizeof kbuf), &tr->value);
      if (st == PNEU_OK && !(tr->value >= 0))
        st = sfail(ld, PNEU_ERANGE, cat, "a step's time is >= 0 s");
      snprintf(tr->text, sizeof tr->text, "after %g s", tr->value);
    }
    if (st == PNEU_OK) ++q->ntrans;
  }
  json_decref((json_t *)trans);
  return st;
}

int pneu_cfg_sequence_json(const pneu_sequence_def *q, json_t *o) {
  json_t *outs = json_object(), *steps = json_array(), *trans = json_array();
  int ok = outs && steps && trans;
  for (int j = 0; ok && j < q->noutputs; ++j)
    ok = json_object_set_new(outs, q->output[j], json_real(q->init[j])) == 0;
  for (int s = 0; ok && s < q->nsteps; ++s) {
    json_t *so = json_object(), *am[2] = {NULL, NULL};
    ok = so && json_object_set_new(so, "name", json_string(q->step[s])) == 0;
    for (int k = 0; ok && k < q->nactions; ++k) {
      const pneu_seq_action *a = &q->action[k];
      if (a->step != s) continue;
      if (!am[a->stored]) {
        am[a->stored] = json_object();
        ok = am[a->stored] &&
             json_object_set_new(so, a->stored ? "set" : "actions", am[a->stored]) == 0;
      }
      if (ok) ok = json_object_set_new(am[a->stored], q->output[a->output], json_real(a->value)) == 0;
    }
    if (ok && q->final[s]) ok = json_object_set_new(so, "final", json_true()) == 0;
    if (so && (!ok || json_array_append_new(steps, so) != 0)) ok = 0;
  }
  for (int k = 0; ok && k < q->ntrans; ++k) {
    const pneu_seq_transition *tr = &q->trans[k];
    json_t *to = json_object();
    ok = to && json_object_set_new(to, "from", json_string(q->step[tr->from])) == 0 &&
         json_object_set_new(to, "to", json_string(q->step[tr->to])) == 0;
    if (ok && tr->kind == PNEU_SEQ_AFTER) {
      char v[48];
      snprintf(v, sizeof v, "%.17g s", tr->value);
      ok = json_object_set_new(to, "after", json_string(v)) == 0;
    } else if (ok) {
      char v[96];
      const char *dot = strrchr(tr->ref, '.');
      const int sig = !(dot && (strcmp(dot, ".x") == 0 || strcmp(dot, ".p") == 0));
      if (sig && tr->value == 0.5)
        snprintf(v, sizeof v, "%s%s", tr->above ? "" : "not ", tr->ref);
      else
        snprintf(v, sizeof v, "%s %s %.17g%s", tr->ref, tr->above ? ">=" : "<=", tr->value,
                 sig ? "" : dot[1] == 'x' ? " m" : " Pa abs");
      ok = json_object_set_new(to, "if", json_string(v)) == 0;
    }
    if (to && (!ok || json_array_append_new(trans, to) != 0)) ok = 0;
  }
  if (ok) {
    if (q->noutputs) ok = json_object_set(o, "outputs", outs) == 0;
    ok = ok && json_object_set(o, "steps", steps) == 0 &&
         json_object_set(o, "transitions", trans) == 0;
  }
  json_decref(outs);
  json_decref(steps);
  json_decref(trans);
  return ok ? 0 : -1;
}
