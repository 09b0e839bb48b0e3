/*
 * From a netlist (a list of component definitions: the parameter file's "netlist" section, or
 * the article's netlist of control.level, which is data: data/netlist/NAME.json, read by
 * src/io/reference.c) to the engine's gas network (netlist.h): the volume laws, the checks of a
 * netlist (located by the loader), and the build. The component types are the registry's
 * (types.c), the opening sources the parts' ports (sources.c).
 *
 * A component type is one row of the registry (types.c) plus, for a restriction-like type, one
 * source file with its edge operations (restriction.c, checkvalve.c); see docs/extending.md.
 */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/signals.h" /* the named signals, their sources and bindings (signals.c) */
#include "circuit/sources.h" /* the opening sources: the parts' ports (sources.c) */
#include "circuit/types.h" /* the component types' registry (types.c) */

/* ---- volume laws -------------------------------------------------------------------------- */

/* The side (1 or 2) of a cylinder volume "BODY.side1" or "BODY.side2" and, in *k, the body
 * whose position moves its wall: the index of component BODY among d's bodies (netlist order;
 * "cylinder.sideN", the article's name, is the first body's, the carriage's). 0 if vol is none. */
static int cylinder_side(const pneu_netlist_def *d, const char *vol, int *k) {
  const char *dot = strrchr(vol, '.');
  if (!dot || (strcmp(dot, ".side1") != 0 && strcmp(dot, ".side2") != 0)) return 0;
  const int side = dot[5] - '0';
  const size_t len = (size_t)(dot - vol);
  if (len == 8 && strncmp(vol, "cylinder", len) == 0) {
    *k = 0;
    return side;
  }
  for (int i = 0, nb = 0; d && i < d->n; ++i) {
    if (pneu_comp_kind_of(d->c[i].type) != PNEU_COMP_BODY) continue;
    if (strlen(d->c[i].name) == len && strncmp(d->c[i].name, vol, len) == 0) {
      *k = nb;
      return nb < PNEU_MAX_BODIES ? side : 0;
    }
    ++nb;
  }
  return 0;
}

/* Fill a chamber's volume law from its netlist name; 1 if known. ix, iv, iT: the states; d: the
 * netlist (the bodies that move the cylinders' walls). */
static int volume_law(const pneu_params *p, const pneu_netlist_def *nl, const pneu_layout *L,
                      const char *vol, pneu_chamber_def *ch) {
  ch->ix = ch->iv = -1;
  int k = 0;
  const int side = cylinder_side(nl, vol, &k);
  const pneu_body_cyl cyl = side ? pneu_body_cylinder(p, nl, k) : (pneu_body_cyl){0};
  if (side == 1) { /* eq. (12): W1 = A_a (x + x01), x the position of body k, its cylinder's */
    *ch = (pneu_chamber_def){.law = PNEU_VOL_SIDE_LO, .area = cyl.Sa, .x0 = cyl.x01,
                             .ix = L->bx[k], .iv = L->bv[k]};
  } else if (side == 2) { /* eq. (13): W2 = A_b (L - x + x02) */
    *ch = (pneu_chamber_def){.law = PNEU_VOL_SIDE_HI, .area = cyl.Sb, .x0 = cyl.x02,
                             .length = cyl.stroke, .ix = L->bx[k], .iv = L->bv[k]};
  } else if (strcmp(vol, "sensor.line1") == 0 || strcmp(vol, "sensor.line2") == 0) {
    const double d = vol[11] == '1' ? p->sensor.line_d1 : p->sensor.line_d2; /* eqs. (14)-(15) */
    *ch = (pneu_chamber_def){.law = PNEU_VOL_FIXED,
                             .W0 = p->sensor.line_length * PNEU_PI * d * d / 4, .ix = -1,
                             .iv = -1};
  } else if ((k = pneu_brake_channel_of(nl, vol)) >= 0) { /* eq. (16), with eqs. (2)-(3) */
    const pneu_brake_params *bp = pneu_brake_params_of(p, nl, k); /* brake k's (brake.c) */
    const double St = PNEU_PI * bp->bore * bp->bore / 4;
    const int spring = bp->type == PNEU_BRAKE_SPRING;
    *ch = (pneu_chamber_def){.law = spring ? PNEU_VOL_PLUNGER : PNEU_VOL_FIXED,
                             .W0 = bp->volume, .area = spring ? 2.0 * St : 0.0,
                             .ix = spring ? L->tx[k] : -1, .iv = spring ? L->tv[k] : -1};
  } else { /* the key of a volume parameter of the table */
    const pneu_param_info *in = pneu_param_find(vol);
    if (!in || in->kind != PNEU_PARAM_REAL || strcmp(in->unit, "m^3") != 0) return 0;
    const double W = *(const double *)(const void *)((const char *)p + in->offset);
    *ch = (pneu_chamber_def){.law = PNEU_VOL_FIXED, .W0 = W, .ix = -1, .iv = -1};
  }
  return 1;
}

/* ---- checks -------------------------------------------------------------------------------- */

int pneu_net_def_find(const pneu_netlist_def *d, const char *name) {
  for (int i = 0; i < d->n; ++i)
    if (strcmp(d->c[i].name, name) == 0) return i;
  return -1;
}

/* ---- roles: the chambers the engine's parts read, by the ports that name them -------------- */

/* The carriage's sides and the brake's channel are the chambers of their volume laws (the
 * cylinder's W1, W2 moved by the first body, eqs. 12-13; the brake's channel, eq. 16), whatever
 * their names; the body and the brake act on the chambers their own ports name (circuit.c).
 * The jet sensor's lines and the pilot channel are the chambers the port of a spool's face of
 * that role names (Р2's drain device, its ports a, b: the lines, read by the initial state, the
 * columns p3, p4 and, by default, the ДД; Р3's port a: the pilot channel). Where no port names
 * one (the program level, an older file: the compatibility rule) the chamber of the role's old
 * volume key takes it. */
static const struct {
  const char *volume, *what;
  int circuit_only;
  int spools_only; /* read by spool faces alone: needed only if one takes it by its role */
} roles[PNEU_ROLE_COUNT] = {
    [PNEU_ROLE_SIDE1] = {"cylinder.side1", "chamber 1, the carriage's +x side", 0, 0},
    [PNEU_ROLE_SIDE2] = {"cylinder.side2", "chamber 2, the carriage's -x side", 0, 0},
    [PNEU_ROLE_BRAKE] = {"brake.channel", "the brake's control channel", 0, 0},
    [PNEU_ROLE_SENSOR1] = {"sensor.line1", "the jet sensor's line 1", 0, 0},
    [PNEU_ROLE_SENSOR2] = {"sensor.line2", "the jet sensor's line 2", 0, 0},
    [PNEU_ROLE_PILOT] = {"sensor.pilot_volume", "Р3's pilot channel", 1, 1},
};

/* 1 if a chamber of volume vol takes role r by its volume: the role's volume, the two sides of the first body's cylinder also by that body's name ("sled.side1"
 * for "cylinder.side1"). */
static int takes_role(const pneu_netlist_def *d, const char *vol, pneu_role r) {
  int k = -1;
  if (r == PNEU_ROLE_SIDE1 || r == PNEU_ROLE_SIDE2)
    return cylinder_side(d, vol, &k) == (r == PNEU_ROLE_SIDE1 ? 1 : 2) &&
           k == pneu_netlist_ctl_body(d); /* the controlled body's (body.c) */
  return strcmp(vol, roles[r].volume) == 0;
}

/* The chamber of d named by port ("" none), -1 if it names none. */
static int port_chamber(const pneu_netlist_def *d, const char *port) {
  const int j = port[0] ? pneu_net_def_find(d, port) : -1;
  return j >= 0 && pneu_comp_kind_of(d->c[j].type) == PNEU_COMP_CHAMBER ? j : -1;
}

/* The chamber a port of a part of d names for role r (see roles[]), -1 if none does. */
static int role_by_port(const pneu_params *p, const pneu_netlist_def *d, pneu_role r) {
  const int circuit = p->control.level == PNEU_LEVEL_CIRCUIT;
  for (int i = 0; i < d->n; ++i) {
    const pneu_component_def *c = &d->c[i];
    const pneu_comp_type *t = pneu_comp_type_find(c->type);
    if (!t || !t->part) continue;
    for (int k = 0; k < 2; ++k) { /* a port naming a spool's face of the role */
      const char *port = k ? c->b : c->a;
      int j;
      for (const pneu_part_spool *s = t->part->spools; circuit && s && s->name; ++s)
        for (int f = 0; f < 2; ++f)
          if (s->drive == PNEU_SPOOL_PRESSURE && s->face_port[f] == k && s->face_role[f] == (int)r &&
              (j = port_chamber(d, port)) >= 0)
            return j;
    }
  }
  return -1;
}

/* The first chamber of d that takes role r by its volume, -1 if none. */
static int role_by_volume(const pneu_netlist_def *d, pneu_role r) {
  for (int i = 0; i < d->n; ++i)
    if (pneu_comp_kind_of(d->c[i].type) == PNEU_COMP_CHAMBER && takes_role(d, d->c[i].volume, r))
      return i;
  return -1;
}

int pneu_role_chamber(const pneu_params *p, const pneu_netlist_def *d, pneu_role r) {
  if (r < 0 || r >= PNEU_ROLE_COUNT) return -1;
  if (roles[r].circuit_only && p->control.level != PNEU_LEVEL_CIRCUIT) return -1;
  const int j = role_by_port(p, d, r);
  return j >= 0 ? j : role_by_volume(d, r);
}

#define FAIL(port_, ...)                                                                     \
  do {                                                                                      \
    if (bad) *bad = i;                                                                      \
    if (bad_port) *bad_port = (port_);                                                      \
    return pneu_error_set(err, PNEU_ECONSIST, __VA_ARGS__);                                 \
  } while (0)

/* What a message about a name no component has adds. */
#define UNDECLARED " (a reservoir too is a component: \"type\": \"reservoir\" or \"atmosphere\")"

/* A reservoir (reservoir.c): no ports (restrictions and lines join it by its name), one
 * atmosphere (its own values are checked with every type's, pneu_comp_own_check). */
static pneu_status check_reservoir(const pneu_netlist_def *d, const pneu_component_def *c,
                                   const pneu_comp_type *t, int i, pneu_error *err, int *bad,
                                   int *bad_port) {
  const char *ports[3] = {c->a, c->b, c->open};
  static const char *const pn[3] = {"a", "b", "open"};
  for (int k = 0; k < 3; ++k)
    if (ports[k][0])
      FAIL(k, "netlist.%s.%s: a %s has no ports: join the restrictions and lines to it by its "
           "name (\"a\": \"%s\")", c->name, pn[k], c->type, c->name);
  if (c->volume[0]) FAIL(2, "netlist.%s.volume: a %s has no volume (a fixed pressure)", c->name, c->type);
  if (c->params[0])
    FAIL(-1, "netlist.%s.params: a %s takes its own values (\"params\": {\"p\": \"3 bar\", "
         "\"T\": \"293 K\"}), not a parameter group; without params: the drive's gas.*",
         c->name, c->type);
  if (t->ambient && pneu_netlist_ambient(d) != i)
    FAIL(-1, "netlist.%s: a second %s (\"%s\" is the drive's ambient); a drive has one", c->name,
         c->type, d->c[pneu_netlist_ambient(d)].name);
  return PNEU_OK;
}

/* The parameter group of a body or brake component: its "params" or its name; 1 if the
 * group is the one of the table the engine takes the body's (carriage.*) or the brake's
 * (brake.*) parameters from: it has the key that comes first (mass, type) at that place. */
static int mech_group(const pneu_component_def *c, const pneu_comp_type *t, char *group, size_t n) {
  (void)pneu_comp_group(t, c, group, n);
  size_t off;
  const size_t want = t->kind == PNEU_COMP_BODY ? offsetof(pneu_params, carriage.mass)
                                           : offsetof(pneu_params, brake.type);
  return pneu_comp_group_offset(t, group, &off) && off == want;
}

/* A body (the carriage, eq. 1: ports a and b are the chambers pushing it towards +x and -x on
 * the piston area) or a brake (ПЦ2/ПЦ3, eqs. 2-3: port a its chamber, port b the body its pad
 * holds). Sets err on a failure (located at bad, bad_port). */
static pneu_status check_mech(const pneu_params *p, const pneu_netlist_def *d,
                              const pneu_component_def *c,
                              const pneu_comp_type *t, int i, pneu_error *err, int *bad,
                              int *bad_port) {
  const int body = t->kind == PNEU_COMP_BODY;
  int before = 0; /* up to PNEU_MAX_BODIES bodies, PNEU_MAX_BRAKES brakes */
  for (int j = 0; j < i; ++j)
    if (pneu_comp_type_find(d->c[j].type) == t) ++before;
  if (!body && before >= PNEU_MAX_BRAKES)
    FAIL(-1, "netlist.%s: brake %d; a drive has at most %d brakes", c->name, before + 1,
         PNEU_MAX_BRAKES);
  if (body && before >= PNEU_MAX_BODIES)
    FAIL(-1, "netlist.%s: body %d; a drive has at most %d bodies", c->name, before + 1,
         PNEU_MAX_BODIES);
  const char *ports[2] = {c->a, c->b};
  for (int k = 0; k < 2; ++k) {
    const char *pn = k ? "b" : "a";
    if (!ports[k][0]) FAIL(k, "netlist.%s.%s: port joined to nothing", c->name, pn);
    const int j = pneu_net_def_find(d, ports[k]);
    const int want_body = !body && k == 1; /* a brake's pad takes the body */
    const pneu_comp_type *tj = j >= 0 ? pneu_comp_type_find(d->c[j].type) : NULL;
    if (want_body ? !(tj && tj->kind == PNEU_COMP_BODY) : !(tj && tj->kind == PNEU_COMP_CHAMBER)) {
      const char *why = want_body ? "a brake's pad takes a body"
                        : body    ? "a body's face takes a chamber (its pressure acts on the "
                                    "piston area)"
                                  : "a brake takes the chamber that drives it";
      if (j >= 0)
        FAIL(k, "netlist.%s.%s: joined to \"%s\", a %s: %s", c->name, pn, ports[k],
             tj && tj->kind == PNEU_COMP_RESERVOIR ? "reservoir" : d->c[j].type, why);
      FAIL(k, "netlist.%s.%s: joined to \"%s\", which is not a component: %s", c->name, pn,
           ports[k], why);
    }
  }
  if (body && strcmp(c->a, c->b) == 0)
    FAIL(1, "netlist.%s: both faces on \"%s\"", c->name, c->a);
  const pneu_carriage_params *own = &c->own_params.body; /* a further body's own, as the
                                                            carriage's are (params.c) */
  if (body && before > 0 && c->own && own->F_static < own->F_coulomb)
    FAIL(2, "netlist.%s.params.F_static: %g N must be >= netlist.%s.params.F_coulomb (%g N)",
         c->name, own->F_static, c->name, own->F_coulomb);
  const pneu_body_cyl cyl = body ? pneu_body_cylinder(p, d, before) : (pneu_body_cyl){0};
  if (body && c->own && cyl.rod >= cyl.bore)
    FAIL(2, "netlist.%s.params.rod: %g m must be < its bore (%g m): the rod side needs an area",
         c->name, cyl.rod, cyl.bore);
  if (body && before > 0 && c->own && own->x_init > cyl.stroke)
    FAIL(2, "netlist.%s.params.x_init: %g m must be <= its stroke (%g m)", c->name,
         own->x_init, cyl.stroke);
  const pneu_brake_params *bq = &c->own_params.brake; /* a further brake's own, as the first's
                                                      are (params.c) */
  if (!body && before > 0 && c->own && bq->type == PNEU_BRAKE_SPRING && bq->x0 <= bq->gap)
    FAIL(2, "netlist.%s.params.x0: %g m must be > netlist.%s.params.gap (%g m)", c->name, bq->x0,
         c->name, bq->gap);
  char group[64];
  if (!c->own && !mech_group(c, t, group, sizeof group)) { /* its own: body.c, brake.c */
    if (body)
      FAIL(2, "netlist.%s: body without mass: no parameter %s.mass of a body in the parameter "
            "table (the carriage's mass, friction and end stops: \"params\": \"carriage\", or its own: "
            "\"params\": {\"mass\": ...})",
            c->name, group);
    FAIL(2, "netlist.%s: no parameters %s.* for a brake in the parameter table (\"params\": "
          "\"brake\", or its own: \"params\": {\"bore\": ...})", c->name, group);
  }
  return PNEU_OK;
}

static pneu_status check_def(const pneu_params *p, const pneu_netlist_def *d, pneu_error *err,
                             int *bad, int *bad_port) {
  if (bad) *bad = -1;
  if (bad_port) *bad_port = -1;
  pneu_layout L;
  memset(&L, 0, sizeof L);
  int i = -1;
  if (d->n > PNEU_NETLIST_MAX) FAIL(-1, "netlist: %d components, at most %d", d->n, PNEU_NETLIST_MAX);
  for (i = 0; i < d->n; ++i) {
    const pneu_component_def *c = &d->c[i];
    if (!c->name[0]) FAIL(-1, "netlist: component %d: no name", i + 1);
    const int first = pneu_net_def_find(d, c->name);
    if (first != i)
      FAIL(-1, "netlist.%s: duplicate name (component %d has it too)", c->name, first + 1);
    const pneu_comp_type *t = pneu_comp_type_find(c->type);
    if (!t) {
      char known[256];
      FAIL(-1, "netlist.%s: unknown component type \"%s\" (known: %s)", c->name, c->type,
           pneu_comp_type_names(known, sizeof known));
    }
    if (c->own && pneu_comp_own_check(t, c, err) != PNEU_OK) { /* types.c */
      if (bad) *bad = i;
      return PNEU_ECONSIST;
    }
    if (t->kind == PNEU_COMP_CHAMBER) {
      if (!c->volume[0]) FAIL(2, "netlist.%s: chamber without a volume", c->name);
      pneu_chamber_def ch;
      if (!volume_law(p, d, &L, c->volume, &ch))
        FAIL(2, "netlist.%s.volume: unknown volume \"%s\" (cylinder.side1, cylinder.side2, "
             "BODY.side1, BODY.side2 of a body of the netlist, sensor.line1, sensor.line2, "
             "brake.channel, BRAKE.channel of a further brake, or a volume parameter in m^3)",
             c->name, c->volume);
      continue;
    }
    if (t->kind == PNEU_COMP_RESERVOIR) {
      const pneu_status st = check_reservoir(d, c, t, i, err, bad, bad_port);
      if (st != PNEU_OK) return st;
      continue;
    }
    if (t->kind == PNEU_COMP_LINE) { /* line.c */
      if (c->open[0]) FAIL(2, "netlist.%s.open: a line has no opening source", c->name);
      if (c->volume[0]) FAIL(2, "netlist.%s.volume: a line's volume is its length times its "
                             "area (line.NAME.length, .d)", c->name);
      if (!pneu_line_params_of(p, c))
        FAIL(-1, "netlist.%s: no parameters %s%s.* for a line in the parameter table (line.feed, "
             "line.drain, line.line3, line.line4; or its own: \"params\": {\"length\": ...})",
             c->name, c->params[0] ? c->params : "line.",
             c->params[0] ? "" : c->name);
      if (!c->b[0]) FAIL(1, "netlist.%s.b: port joined to nothing", c->name);
      const char *ports[2] = {c->a, c->b};
      for (int k = 0; k < 2; ++k) {
        const char *pn = k ? "b" : "a";
        if (!ports[k][0]) continue;
        if (strcmp(ports[k], c->name) == 0) FAIL(k, "netlist.%s.%s: joined to itself", c->name, pn);
        const int j = pneu_net_def_find(d, ports[k]);
        if (j < 0)
          FAIL(k, "netlist.%s.%s: joined to \"%s\", which is not a component%s", c->name, pn,
               ports[k], UNDECLARED);
        const pneu_comp_type *tj = pneu_comp_type_find(d->c[j].type);
        const int ok = tj && (tj->kind == PNEU_COMP_CHAMBER || tj->kind == PNEU_COMP_RESERVOIR ||
                              (k == 1 && tj->kind == PNEU_COMP_LINE && !d->c[j].a[0]));
        if (!ok)
          FAIL(k, "netlist.%s.%s: joined to \"%s\", a %s: a line's port takes a chamber or a "
               "reservoir (port b also a line without a node at its port a)", c->name, pn,
               ports[k], d->c[j].type);
      }
      if (c->a[0] && strcmp(c->a, c->b) == 0)
        FAIL(1, "netlist.%s: joins \"%s\" to itself", c->name, c->a);
      if (c->a[0] && !(pneu_line_length(p, d, i) > 0.0))
        FAIL(-1, "netlist.%s: a line between two nodes (%s, %s) needs a length > 0; leave out "
             "its port a and join the restrictions to the line instead", c->name, c->a, c->b);
      char buf[PNEU_NETLIST_NAME + 8];
      if (!pneu_line_resolve(p, d, c->name, buf, sizeof buf))
        FAIL(1, "netlist.%s.b: a loop of lines of zero length", c->name);
      continue;
    }
    if (t->kind == PNEU_COMP_BODY || t->kind == PNEU_COMP_BRAKE) {
      const pneu_status st = check_mech(p, d, c, t, i, err, bad, bad_port);
      if (st != PNEU_OK) return st;
      continue;
    }
    if (t->kind == PNEU_COMP_SIGNAL) continue; /* a signal source: pneu_signals_check below */
    if (t->kind == PNEU_COMP_PART) { /* a part that sets openings (sources.c) */
      char why[256];
      int port;
      if (!pneu_part_check(p, d, i, why, sizeof why, &port)) FAIL(port, "%s", why);
      continue;
    }
    const char *ports[2] = {c->a, c->b};
    for (int k = 0; k < 2; ++k) {
      const char *pn = k ? "b" : "a";
      if (!ports[k][0]) FAIL(k, "netlist.%s.%s: port joined to nothing", c->name, pn);
      const int j = pneu_net_def_find(d, ports[k]);
      if (j < 0)
        FAIL(k, "netlist.%s.%s: joined to \"%s\", which is not a component%s", c->name, pn,
             ports[k], UNDECLARED);
      const pneu_comp_type *tj = pneu_comp_type_find(d->c[j].type);
      if (tj && tj->kind == PNEU_COMP_RESERVOIR) continue;
      if (tj && tj->kind == PNEU_COMP_LINE && d->c[j].a[0])
        FAIL(k, "netlist.%s.%s: joined to the line \"%s\", whose port a is joined to \"%s\": "
             "join it to that node instead", c->name, pn, ports[k], d->c[j].a);
      if (!tj || (tj->kind != PNEU_COMP_CHAMBER && tj->kind != PNEU_COMP_LINE))
        FAIL(k, "netlist.%s.%s: joined to \"%s\", a %s: a gas port takes a chamber, a line or "
             "a reservoir", c->name, pn, ports[k], d->c[j].type);
    }
    if (strcmp(c->a, c->b) == 0)
      FAIL(1, "netlist.%s: joins \"%s\" to itself", c->name, c->a);
    char group[64];
    (void)pneu_comp_group(t, c, group, sizeof group);
    size_t off;
    if (!pneu_comp_params_offset(t, d, i, &off))
      FAIL(-1, "netlist.%s: no parameters %s.* for a %s in the parameter table", c->name, group,
           c->type);
    pneu_opening_src o;
    const char *via[2];
    char why[1024];
    if (!pneu_open_source(p, &L, NULL, d, c->open, off, &o, via, why, sizeof why))
      FAIL(2, "netlist.%s.open: %s", c->name, why);
  }
  { /* the named signals: the sources' own checks, every part input bound (signals.c) */
    char why[1024];
    int port = -1;
    if (!pneu_signals_check(p, d, why, sizeof why, &i, &port)) FAIL(port, "%s", why);
  }
  int nch = 0, ned = 0, nfaces = 0, nres = 0, nbodies = 0, nbrakes = 0;
  const int nspools = pneu_spools_list(p, d, NULL, NULL, 0); /* its parts' (spools.c) */
  i = -1;
  if (nspools > PNEU_MAX_SPOOLS)
    FAIL(-1, "netlist: its parts own %d spools at the circuit level, at most %d", nspools,
         PNEU_MAX_SPOOLS);
  for (i = 0; i < d->n; ++i) {
    const pneu_comp_kind kind = pneu_comp_type_find(d->c[i].type)->kind;
    if (kind == PNEU_COMP_BODY) ++nbodies;
    if (kind == PNEU_COMP_BRAKE) ++nbrakes;
    if (kind == PNEU_COMP_RESERVOIR && ++nres > PNEU_NET_MAX_RESERVOIRS)
      FAIL(-1, "netlist.%s: more than %d reservoirs", d->c[i].name, PNEU_NET_MAX_RESERVOIRS);
    if (kind == PNEU_COMP_CHAMBER) ++nch;
    else if (kind == PNEU_COMP_EDGE) ++ned;
    else if (kind == PNEU_COMP_LINE) { /* a line: its cells are chambers, its faces edges with a state each */
      nch += pneu_line_segments(p, d, i);
      ned += pneu_line_faces(p, d, i);
      nfaces += pneu_line_faces(p, d, i);
    }
    /* x, v; a pressure (and a temperature) per chamber; a flow per face; the parts' spools,
     * the brake piston, the proportional valve */
    const int energy = p->gas.thermal == PNEU_THERMAL_ENERGY;
    if (2 * (nbodies > 1 ? nbodies : 1) + 2 * (nbrakes > 1 ? nbrakes - 1 : 0) +
            nch * (1 + energy) + nfaces + 2 * nspools + 3 >
        PNEU_MAX_STATES)
      FAIL(-1, "netlist.%s: more than %d states (fewer segments of the lines)", d->c[i].name,
           PNEU_MAX_STATES);
    if (nch > PNEU_NET_MAX_CHAMBERS)
      FAIL(-1, "netlist.%s: more than %d chambers", d->c[i].name, PNEU_NET_MAX_CHAMBERS);
    if (ned > PNEU_NET_MAX_EDGES)
      FAIL(-1, "netlist.%s: more than %d restrictions", d->c[i].name, PNEU_NET_MAX_EDGES);
  }
  /* the event indicators (circuit.c): the carriage's and its stops', the PLC's, the brake's,
   * two per spool, the proportional valve's, the timed valves', one per switched edge */
  int nroots = PNEU_BODY_NROOTS + PNEU_CONTACT_NROOTS + PNEU_PLC_NROOTS + PNEU_BODY_NROOTS +
               PNEU_BODY_NROOTS * nspools + PNEU_PROP_NROOTS +
               PNEU_VALVE_NROOTS * PNEU_PLC_OUT_COUNT;
  {
    pneu_signals sigs; /* the signal sources' indicators (signals.c) */
    (void)pneu_signals_collect(p, d, &sigs);
    nroots += sigs.nroots;
  }
  for (i = 0; i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    if (t->kind == PNEU_COMP_SIGNAL && nroots > PNEU_MAX_ROOTS)
      FAIL(-1, "netlist.%s: more than %d event indicators (the signal sources' thresholds, "
           "transitions and timers among them)", d->c[i].name, PNEU_MAX_ROOTS);
    if (t->kind == PNEU_COMP_EDGE && t->ops && t->ops->indicator && ++nroots > PNEU_MAX_ROOTS)
      FAIL(-1, "netlist.%s: more than %d event indicators (switched restrictions such as check "
           "valves: one each)", d->c[i].name, PNEU_MAX_ROOTS);
  }
  if (p->cylinder.ports == PNEU_PORTS_ONE_END) { /* line.c: chamber 2 fed through the body */
    int any = 0;
    for (int j = 0; j < d->n; ++j)
      if (pneu_comp_kind_of(d->c[j].type) == PNEU_COMP_LINE && pneu_line_body_channel(p, d, j)) any = 1;
    i = -1;
    if (!any)
      FAIL(-1, "cylinder.ports: one_end feeds chamber 2 through the body: it needs a line joined "
           "to chamber 2 (the chamber of volume cylinder.side2) in the netlist");
  }
  for (int r = 0; r < PNEU_ROLE_COUNT; ++r) { /* every role taken, by one chamber */
    i = -1;
    if (roles[r].circuit_only && p->control.level != PNEU_LEVEL_CIRCUIT) continue;
    const int j = pneu_role_chamber(p, d, (pneu_role)r);
    if (j < 0 && roles[r].spools_only && !pneu_spools_need_role(p, d, r)) continue;
    if (j < 0)
      FAIL(-1, "netlist: no chamber of volume %s (%s: the %s level's parts read it)",
           roles[r].volume, roles[r].what,
           p->control.level == PNEU_LEVEL_CIRCUIT ? "circuit" : "program");
    const int v = role_by_volume(d, (pneu_role)r); /* a volume law, one chamber */
    for (i = v + 1; v >= 0 && i < d->n; ++i)
      if (pneu_comp_kind_of(d->c[i].type) == PNEU_COMP_CHAMBER &&
          takes_role(d, d->c[i].volume, (pneu_role)r))
        FAIL(2, "netlist.%s.volume: a second chamber of volume %s (\"%s\" is %s)", d->c[i].name,
             d->c[i].volume, d->c[v].name, v == j ? roles[r].what : "a chamber of that volume");
  }
  for (i = 0; i < d->n; ++i) { /* each side of a further body's cylinder: one chamber */
    int k, k2;
    const int side = pneu_comp_kind_of(d->c[i].type) == PNEU_COMP_CHAMBER
                         ? cylinder_side(d, d->c[i].volume, &k)
                         : 0;
    if (side == 0 || k == 0) continue;
    for (int j = 0; j < i; ++j)
      if (pneu_comp_kind_of(d->c[j].type) == PNEU_COMP_CHAMBER &&
          cylinder_side(d, d->c[j].volume, &k2) == side && k2 == k)
        FAIL(2, "netlist.%s.volume: a second chamber of volume %s (\"%s\" is that side of "
             "the body's cylinder)", d->c[i].name, d->c[i].volume, d->c[j].name);
  }
  i = -1;
  if (pneu_spools_need_role(p, d, -1) && pneu_netlist_ambient(d) < 0)
    FAIL(-1, "netlist: no atmosphere (a component of type atmosphere): the circuit level's "
         "pilot-operated spool 3 has the atmosphere on its face");
  return pneu_netlist_check_names(p, d, err, bad); /* names.c: the circuit it makes */
}

pneu_status pneu_netlist_check(const pneu_params *p, const pneu_netlist_def *d, pneu_error *err,
                               int *bad, int *bad_port) {
  /* the compatibility rule (reservoir.c): the article's reservoirs it adds come first */
  const int added = pneu_netlist_compat_count(d);
  if (added == 0) return check_def(p, d, err, bad, bad_port);
  if (bad) *bad = -1;
  if (bad_port) *bad_port = -1;
  pneu_netlist_def *full = malloc(sizeof *full);
  if (!full) return pneu_error_set(err, PNEU_ENOMEM, "netlist: out of memory checking it");
  *full = *d;
  pneu_status st;
  if (pneu_netlist_compat(full) < 0) {
    st = pneu_error_set(err, PNEU_ECONSIST, "netlist: %d components and %d reservoirs its "
                        "ports join by their old names (the compatibility rule, docs/model.md): "
                        "at most %d", d->n, added,
                        PNEU_NETLIST_MAX);
  } else {
    st = check_def(p, full, err, bad, bad_port);
    if (bad && *bad >= 0) *bad = *bad >= added ? *bad - added : -1;
  }
  free(full);
  return st;
}

/* ---- build --------------------------------------------------------------------------------- */

void pneu_net_build(pneu_circuit *c) {
  const pneu_params *p = &c->p;
  pneu_net *n = &c->net;
  const pneu_netlist_def *d = &p->netlist; /* the article's if the file gave none (circuit.c) */
  memset(n, 0, sizeof *n);
  c->node_amb = -1;
  const int amb = pneu_netlist_ambient(d);
  for (int i = 0; i < d->n; ++i) { /* the reservoirs first (reservoir.c) */
    const pneu_component_def *cd = &d->c[i];
    if (pneu_comp_kind_of(cd->type) != PNEU_COMP_RESERVOIR) continue;
    const pneu_reservoir r = pneu_reservoir_of(p, cd);
    const int k = pneu_net_add_reservoir(n, cd->name, r.p, r.T, pneu_reservoir_sigma(&p->gas, r.p));
    if (i == amb) c->node_amb = k;
  }
  for (int i = 0; i < d->n; ++i) {
    const pneu_component_def *cd = &d->c[i];
    if (pneu_comp_kind_of(cd->type) != PNEU_COMP_CHAMBER) continue;
    pneu_chamber_def ch;
    if (!volume_law(p, d, &c->L, cd->volume, &ch)) continue; /* checked by validation */
    ch.name = cd->name;
    ch.ip = pneu_circuit_pressure_state(c, cd->name);
    (void)pneu_net_add_chamber(n, &ch);
  }
  pneu_line_add_cells(c); /* line.c */
  for (int i = 0; i < d->n; ++i) {
    const pneu_component_def *cd = &d->c[i];
    const pneu_comp_type *t = pneu_comp_type_find(cd->type);
    if (!t || t->kind != PNEU_COMP_EDGE) continue;
    pneu_edge_def e;
    memset(&e, 0, sizeof e);
    e.name = cd->name;
    e.ops = t->ops;
    e.type = t->name;
    if (!pneu_comp_params_offset(t, d, i, &e.restriction_off)) continue;
    e.a = pneu_line_port_node(c, cd->a); /* a chamber, a reservoir or a line's cell */
    e.b = pneu_line_port_node(c, cd->b);
    if (e.a < 0 || e.b < 0) continue;
    const size_t r_off = e.restriction_off; /* a throttle's metering part comes first */
    char why[8];
    const pneu_spools sp = {c->spool_def, c->nspools};
    if (!pneu_open_source(p, &c->L, &sp, d, cd->open, r_off, &e.open, e.via, why, sizeof why))
      continue;
    (void)pneu_net_add_edge(n, &e);
  }
  pneu_line_add_faces(c); /* line.c: after every other edge */
}
