/*
 * The article's drive (Fig. 2-3, the SimInTech listing of Fig. 5) as data: the reference
 * netlists data/netlist/program.json, circuit.json and proportional.json, compiled into the
 * core library (data/embed.cmake) and read here, once each, by the loader's own netlist reader
 * (pneu_cfg_netlist_read, config_netlist.c): the same members, checks and located messages as a
 * parameter file's "netlist" section. Each is complete: its reservoirs, chambers, restrictions
 * and the parts that set their openings.
 *
 * What takes them (docs/model.md, "The article's drive as data"):
 *   - a parameter set without a netlist of its own (pneu_params_default, a file without the
 *     section, or with the reference netlist of its level written out) is the article's drive
 *     of its control.level and strategy: the engine builds it (pneu_circuit_init);
 *   - the compatibility rule for older netlists: the reservoirs they join without declaring
 *     them (reservoir.c) and the parts they never declared (sources.c) take their names from
 *     these netlists;
 *   - `pneudrive convert` writes them out (config_netlist.c).
 * The engine (src/circuit, src/solve) knows none of the names: pneu_netlist_article, declared
 * in circuit/netlist.h, is the one function it takes from the parameter layer.
 */
#include <jansson.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/netlist.h"
#include "io/config.h"
#include "io/reference_data.h"
#include "pneudrive/params.h"

typedef struct variant {
  int ok;
  pneu_netlist_def d;
  char why[PNEU_ERROR_MAX];
} variant;

static variant variants[PNEU_REF_COUNT];
/* pthread_once (which the thread sanitizer intercepts) for the once-only reading */
static pthread_once_t once[PNEU_REF_COUNT] = {PTHREAD_ONCE_INIT, PTHREAD_ONCE_INIT,
                                              PTHREAD_ONCE_INIT};

/* Read variant k into variants[k] (under its once flag). */
static void read_variant(int k) {
  variant *v = &variants[k];
  const pneu_embedded_file *f = &pneu_reference_data[k];
  pneu_params *p = malloc(sizeof *p); /* the reader's scratch parameters */
  if (!p) {
    snprintf(v->why, sizeof v->why, "%s: out of memory reading it", f->path);
    return;
  }
  pneu_params_default(p);
  pneu_error err;
  pneu_error_clear(&err);
  /* without the text to locate in (.text NULL): its components are given in no parameter
   * file (their places stay 0), and locating each member costs a scan of the text; a message
   * names the file and the member's path */
  const pneu_loader ld = {.name = f->path, .p = p, .err = &err};
  json_error_t je;
  json_t *root = json_loadb(f->text, f->len, JSON_REJECT_DUPLICATES, &je);
  if (!root) {
    snprintf(v->why, sizeof v->why, "%s:%d:%d: invalid JSON: %s", f->path, je.line, je.column,
             je.text);
  } else if (pneu_cfg_netlist_read(&ld, json_object_get(root, "netlist")) != PNEU_OK) {
    snprintf(v->why, sizeof v->why, "%s", err.message);
  } else {
    v->d = p->netlist;
    v->ok = 1;
  }
  json_decref(root);
  free(p);
}

static void read_program(void) { read_variant(PNEU_REF_PROGRAM); }
static void read_circuit(void) { read_variant(PNEU_REF_CIRCUIT); }
static void read_proportional(void) { read_variant(PNEU_REF_PROPORTIONAL); }

static variant *get(int level, int proportional) {
  static void (*const readers[PNEU_REF_COUNT])(void) = {read_program, read_circuit,
                                                       read_proportional};
  const int k = proportional                      ? PNEU_REF_PROPORTIONAL
                : level == PNEU_LEVEL_CIRCUIT ? PNEU_REF_CIRCUIT
                                              : PNEU_REF_PROGRAM;
  (void)pthread_once(&once[k], readers[k]);
  return &variants[k];
}

const pneu_netlist_def *pneu_netlist_article(int level, int proportional) {
  const variant *v = get(level, proportional);
  return v->ok ? &v->d : NULL;
}

const char *pneu_netlist_article_error(int level, int proportional) {
  const variant *v = get(level, proportional);
  return v->ok ? "" : v->why;
}

static void copy(const pneu_netlist_def *d, pneu_netlist_def *out) {
  if (d)
    *out = *d;
  else
    memset(out, 0, sizeof *out);
}

void pneu_netlist_reference(int level, pneu_netlist_def *out) {
  copy(pneu_netlist_article(level, 0), out);
}

void pneu_netlist_reference_prop(pneu_netlist_def *out) {
  copy(pneu_netlist_article(PNEU_LEVEL_PROGRAM, 1), out);
}
