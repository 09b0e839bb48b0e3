/*
 * A test-only component type in one file (issue 23 item 2, tests/extending/extending.sh):
 * "relief_like", a relief valve between port a (the guarded chamber) and port b (usually the
 * atmosphere) that opens once p_a - p_b exceeds its cracking pressure, with a linear flow law:
 *     g = p_a - p_b - p_crack,   G(a -> b) = s·K·g,   s = 1 while g > 0 (open), 0 while closed,
 * the switch event-located by the solver through the edge's indicator g (like checkvalve.c),
 * the flow continuous at the switch (G = 0 at g = 0). Parameters per instance (an inline
 * "params" or the defaults): p_crack [Pa], K [kg/(s.Pa)].
 *
 * Nothing else of pneudrive is edited for it: built as a shared module and loaded by the
 * program (PNEUDRIVE_TYPES=path/relief_like.so), whose constructor registers the descriptor
 * (pneu_comp_type_register, src/circuit/types.h); every consumer of the registry then knows it.
 * It uses the engine's structures only (circuit.h), no function of the engine but the
 * registration: the module links the shared core, where the one registry is.
 */
#include <stddef.h>

#include "circuit/circuit.h"
#include "circuit/types.h"

typedef struct relief_like {
  double p_crack; /* [Pa] cracking pressure difference p_a - p_b */
  double K;       /* [kg/(s.Pa)] flow per pascal above cracking, when open */
} relief_like;

static const relief_like *params_of(const pneu_circuit *c, const pneu_edge *ed) {
  return (const relief_like *)(const void *)((const char *)&c->p + ed->restriction_off);
}

static double flow(const pneu_circuit *c, const pneu_edge *ed, int k, const pneu_eval *e) {
  const relief_like *r = params_of(c, ed);
  if (!c->m.edge[k]) return 0.0;
  return r->K * (e->p[ed->a] - e->p[ed->b] - r->p_crack);
}

/* dG/dp_a = K, dG/dp_b = -K while open: into the net inflows of a (-) and b (+). */
static void grad(const pneu_circuit *c, const pneu_edge *ed, int k, const pneu_eval *e,
                 pneu_jport pa, pneu_jport pb, double *ga, double *gb) {
  (void)e;
  if (!c->m.edge[k]) return;
  const double K = params_of(c, ed)->K;
  if (pa.i >= 0) {
    if (ga) ga[pa.i] -= K;
    if (gb) gb[pa.i] += K;
  }
  if (pb.i >= 0) {
    if (ga) ga[pb.i] += K;
    if (gb) gb[pb.i] -= K;
  }
}

static double indicator(const pneu_circuit *c, const pneu_edge *ed, double pa, double pb) {
  return pa - pb - params_of(c, ed)->p_crack;
}

static const pneu_edge_ops ops = {.flow = flow,
                                  .grad = grad,
                                  .indicator = indicator,
                                  .switch_name = "relief valve",
                                  .flow_column = 1};

static const pneu_param_info frag[] = {
    {"p_crack", PNEU_PARAM_REAL, offsetof(relief_like, p_crack), 2e5, 0, 1e7, PNEU_RANGE_MIN_OPEN,
     "Pa", "p_cr", "", "assumed", "cracking pressure difference p_a - p_b of the relief valve",
     NULL, 0, NULL},
    {"K", PNEU_PARAM_REAL, offsetof(relief_like, K), 1e-8, 0, 1e-5, PNEU_RANGE_MIN_OPEN,
     "kg/(s.Pa)", "K", "", "assumed", "flow of the open relief valve per pascal above cracking",
     NULL, 0, NULL},
};
static const size_t nfrag = sizeof frag / sizeof frag[0];

static const pneu_comp_type relief_type = {
    .name = "relief_like",
    .kind = PNEU_COMP_EDGE,
    .ops = &ops,
    .params_size = sizeof(relief_like),
    .look = {"house", "filled", "#ffd6d6", "⇡", "⇡", "relief valve (test type)", 0},
    .alt = {"", "", "", "", "", "", 0},
    .frag = frag,
    .nfrag = &nfrag};

__attribute__((constructor)) static void register_relief_like(void) {
  (void)pneu_comp_type_register(&relief_type);
}
