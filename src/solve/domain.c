/* The physical domain of the state vector; see domain.h. */
#include "solve/domain.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void add(pneu_domain *d, const pneu_circuit *c, int state, int upper, int closed,
                double limit, const char *why) {
  if (d->n >= PNEU_DOMAIN_MAX) return;
  const double scale = c->scale[state] > 0 ? c->scale[state] : 1.0;
  d->b[d->n++] =
      (pneu_domain_bound){state, upper, closed, limit, why, (upper ? -1.0 : 1.0) / scale};
}

/* The margin of bound b at y: positive inside, zero on the limit (NaN with a NaN state). */
static inline double margin(const pneu_domain_bound *b, const double *y) {
  return b->upper ? b->limit - y[b->state] : y[b->state] - b->limit;
}

int pneu_domain_init(pneu_domain *d, const pneu_circuit *c) {
  const pneu_params *p = &c->p;
  d->n = 0;
  for (int i = 0; i < c->L.n; ++i) {
    const char *unit = c->state_unit[i];
    if (strcmp(unit, "Pa") == 0) {
      add(d, c, i, 0, 0, 0.0, "absolute pressure");
      add(d, c, i, 1, 0, PNEU_DOMAIN_P_FACTOR * p->gas.p_supply,
          "100 x the supply gas.p_supply");
    } else if (strcmp(unit, "K") == 0) {
      add(d, c, i, 0, 0, 0.0, "absolute temperature");
    }
  }
  for (int k = 0; k < c->nbodies; ++k) { /* each body in its cylinder (its own or the drive's) */
    const pneu_body_cyl cyl = pneu_body_cylinder(p, &p->netlist, k);
    add(d, c, c->body[k].ix, 0, 1, -cyl.x01,
        "low end stop at 0 m, penetration at most the dead length cylinder.x01");
    add(d, c, c->body[k].ix, 1, 1, cyl.stroke + cyl.x02,
        "high end stop at cylinder.stroke, penetration at most the dead length cylinder.x02");
  }
  d->nroots = d->n > 0;
  return d->n;
}

void pneu_domain_indicators(const pneu_domain *d, const double *y, double *g) {
  for (int k = 0; k < d->n; ++k) g[k] = margin(&d->b[k], y);
}

void pneu_domain_roots(const pneu_domain *d, const double *y, double *g) {
  if (!d->nroots) return;
  double low = INFINITY;
  for (int k = 0; k < d->n; ++k) {
    const pneu_domain_bound *b = &d->b[k];
    const double m = b->w * (y[b->state] - b->limit);
    if (!(m >= low)) low = m; /* the smaller, and NaN sticks */
  }
  g[0] = low;
}

int pneu_domain_crossed(const pneu_domain *d, const double *y, const int *found) {
  if (!d->nroots || !found[0]) return -1;
  int best = -1;
  double low = INFINITY;
  for (int k = 0; k < d->n; ++k) {
    const pneu_domain_bound *b = &d->b[k];
    const double m = b->w * (y[b->state] - b->limit);
    if (best < 0 || !(m >= low)) {
      best = k;
      low = m;
    }
  }
  return best;
}

int pneu_domain_broken(const pneu_domain *d, const double *y) {
  for (int k = 0; k < d->n; ++k) {
    const pneu_domain_bound *b = &d->b[k];
    const double g = margin(b, y);
    if (b->closed ? !(g >= 0) : !(g > 0)) return k; /* NaN breaks every bound */
  }
  return -1;
}

void pneu_domain_describe(const pneu_domain *d, const pneu_circuit *c, int k, char *buf,
                          size_t size) {
  const pneu_domain_bound *b = &d->b[k];
  const char *rel = b->upper ? (b->closed ? "<=" : "<") : (b->closed ? ">=" : ">");
  snprintf(buf, size, "%s %s %.6g %s (%s)", c->state_name[b->state], rel, b->limit,
           c->state_unit[b->state], b->why);
}
