/* Options shared by the commands that search parameter space (fit, tune). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/fit.h"
#include "pneudrive/output.h"
#include "pneudrive/robust.h"

int cli_free_option(const char *cmd, const char *option, const char *value, pneu_fit_free *fr,
                    int *nfree) {
  pneu_error err;
  if (*nfree >= PNEU_FIT_MAX_FREE) {
    cli_error("%s: at most %d %s parameters", cmd, PNEU_FIT_MAX_FREE, option);
    return CLI_USAGE;
  }
  const pneu_status st = pneu_fit_parse_free(value, &fr[*nfree], &err);
  if (!cli_defer_range(value, st, fr[*nfree].key, sizeof fr[*nfree].key) && st) {
    cli_error("%s %s", option, err.message);
    return CLI_FAIL;
  }
  ++*nfree;
  return CLI_OK;
}

int cli_defer_range(const char *text, pneu_status st, char *key, size_t size) {
  pneu_param_info in;
  const int gauge = st == PNEU_OK && pneu_param_lookup(NULL, key, &in) &&
                    (in.flags & PNEU_PARAM_GAUGE_OK);
  if (!gauge && (st != PNEU_EKEY || strncmp(text, "netlist.", 8) != 0)) return 0;
  if (strlen(text) >= size) return 0;
  snprintf(key, size, "%s", text);
  return 1;
}

int cli_resolve_free(const char *option, const pneu_params *p, pneu_fit_free *fr, int n) {
  for (int j = 0; j < n; ++j) {
    if (!strchr(fr[j].key, ':')) continue;
    char text[sizeof fr[j].key];
    snprintf(text, sizeof text, "%s", fr[j].key);
    pneu_error err;
    if (pneu_fit_parse_free_in(p, text, &fr[j], &err)) {
      cli_error("%s %s", option, err.message);
      return CLI_FAIL;
    }
  }
  return CLI_OK;
}

int cli_resolve_disturb(const pneu_params *p, pneu_disturbance *dist, int nd) {
  for (int j = 0; j < nd; ++j) {
    if (!strchr(dist[j].range.key, ':')) continue;
    char text[sizeof dist[j].range.key];
    snprintf(text, sizeof text, "%s", dist[j].range.key);
    pneu_error err;
    if (pneu_robust_parse_disturbance_in(p, text, &dist[j], &err)) {
      cli_error("--disturb %s", err.message);
      return CLI_FAIL;
    }
    for (int k = 0; k < j; ++k)
      if (strcmp(dist[k].range.key, dist[j].range.key) == 0) {
        cli_error("--disturb %s: given twice", dist[j].range.key);
        return CLI_FAIL;
      }
  }
  return CLI_OK;
}

int cli_count_option(const char *name, const char *value, int lo, int hi, int *out) {
  char *end;
  long k = strtol(value, &end, 10);
  if (end == value || *end || k < lo || k > hi) {
    cli_error("%s: \"%s\" is not an integer in [%d, %d]", name, value, lo, hi);
    return CLI_USAGE;
  }
  *out = (int)k;
  return CLI_OK;
}

int cli_search_opt(int argc, char **argv, int *i, int *missing, int *starts, int *max_evals) {
  const char *v;
  if (cli_opt(argc, argv, i, "--starts", NULL, &v, missing))
    return *missing ? CLI_OK : cli_count_option("--starts", v, 1, 1000, starts);
  if (cli_opt(argc, argv, i, "--max-evals", NULL, &v, missing))
    return *missing ? CLI_OK : cli_count_option("--max-evals", v, 10, 1000000, max_evals);
  return CLI_NEXT;
}

static pneu_status write_params(FILE *f, void *ctx, pneu_error *err) {
  return pneu_params_write_json(ctx, f, err);
}

typedef struct edit_ctx {
  const char *config;
  const pneu_params *p;
  int edited;
} edit_ctx;

static pneu_status edit_params(FILE *f, void *ctx, pneu_error *err) {
  edit_ctx *c = ctx;
  return pneu_params_edit_file(c->config, c->p, f, &c->edited, err);
}

int cli_write_params_file(const char *config, const char *path, const pneu_params *p, int quiet) {
  pneu_error err;
  int rc = CLI_OK;
  edit_ctx c = {config, p, 0};
  cli_out_begin();
  /* CONFIG edited where its values changed; a whole SI file if that cannot be (a netlist) */
  pneu_status st = config ? pneu_file_write_atomic(path, edit_params, &c, &err) : PNEU_EINVAL;
  if (st == PNEU_OK) {
    if (!quiet)
      cli_out_note("wrote %s (%s with %d value%s changed, each in its unit; the rest as written)",
                   path, config, c.edited, c.edited == 1 ? "" : "s");
  } else if (st == PNEU_EINVAL) {
    if (pneu_file_write_atomic(path, write_params, (void *)p, &err)) {
      cli_error("%s", err.message);
      rc = CLI_FAIL;
    }
    if (!quiet) cli_out_note("wrote %s (a complete file in SI)", path);
  } else {
    cli_error("%s", err.message);
    rc = CLI_FAIL;
  }
  return cli_out_end(rc);
}

void cli_progress(void *user, int eval, double value, double best, const double *x, int n) {
  cli_progress_state *ps = user;
  if (ps->meter) cli_meter_update(ps->meter, (size_t)eval, ps->total > (size_t)eval ? ps->total : (size_t)eval);
  if (ps->quiet || !(best < ps->best)) return;
  ps->best = best;
  if (ps->meter) cli_meter_clear(ps->meter);
  printf("  eval %4d  %s %-11.6g best %-11.6g", eval, ps->what, value, best);
  for (int j = 0; j < n; ++j) printf("  %s=%.6g", ps->fr[j].key, x[j]);
  putchar('\n');
}

int cli_accuracy_opt(int argc, char **argv, int *i, int *missing, double *accuracy) {
  const char *v;
  if (!cli_opt(argc, argv, i, "--accuracy", NULL, &v, missing)) return CLI_NEXT;
  if (*missing) return CLI_OK;
  pneu_error err;
  if (pneu_units_convert(v, "m", 0, 101325.0, accuracy, &err) || !(*accuracy > 0)) {
    cli_error("--accuracy: \"%s\" is not a positive length (e.g. \"0.5 mm\")", v);
    return CLI_USAGE;
  }
  return CLI_OK;
}

int cli_margin_opt(int argc, char **argv, int *i, int *missing, double *margin) {
  const char *v;
  if (!cli_opt(argc, argv, i, "--margin", NULL, &v, missing)) return CLI_NEXT;
  if (*missing) return CLI_OK;
  pneu_error err;
  if (pneu_units_convert(v, "m", 0, 101325.0, margin, &err) || !(*margin >= 0)) {
    cli_error("--margin: \"%s\" is not a length >= 0 (e.g. \"0.1 mm\")", v);
    return CLI_USAGE;
  }
  return CLI_OK;
}

int cli_at_bound(const pneu_fit_free *fr, double x, char *buf, size_t size) {
  const double w = fr->hi - fr->lo;
  const int lo = x - fr->lo < 1e-3 * w, hi = fr->hi - x < 1e-3 * w;
  if (size) buf[0] = '\0';
  if (!lo && !hi) return 0;
  const pneu_param_info *in = pneu_param_find(fr->key); /* NULL: an instance's own key */
  double s = 1;
  const char *u = in ? pneu_param_display_unit(in, &s) : NULL;
  if (!u) {
    s = 1;
    u = strcmp(cli_range_unit(fr), "1") != 0 ? cli_range_unit(fr) : "";
  }
  snprintf(buf, size, "on its %s bound %g%s%s of --free: the optimum may lie beyond it",
           lo ? "lower" : "upper", (lo ? fr->lo : fr->hi) / s, u[0] ? " " : "", u);
  return 1;
}

int cli_design_opt(int argc, char **argv, int *i, int *missing, const char *cmd,
                   pneu_disturbance *dist, int *nd, pneu_design *design, uint64_t *seed) {
  const char *v;
  if (cli_opt(argc, argv, i, "--disturb", NULL, &v, missing)) {
    if (*missing) return CLI_OK;
    if (*nd >= PNEU_FIT_MAX_FREE) {
      cli_error("%s: at most %d --disturb parameters", cmd, PNEU_FIT_MAX_FREE);
      return CLI_FAIL;
    }
    pneu_error err;
    const pneu_status st = pneu_robust_parse_disturbance(v, &dist[*nd], &err);
    if (!cli_defer_range(v, st, dist[*nd].range.key, sizeof dist[*nd].range.key) && st) {
      cli_error("--disturb %s", err.message);
      return CLI_FAIL;
    }
    for (int j = 0; j < *nd; ++j)
      if (strcmp(dist[j].range.key, dist[*nd].range.key) == 0) {
        cli_error("--disturb %s: given twice", dist[j].range.key);
        return CLI_FAIL;
      }
    ++*nd;
    return CLI_OK;
  }
  if (cli_opt(argc, argv, i, "--method", NULL, &v, missing)) {
    if (*missing) return CLI_OK;
    if (pneu_robust_design_of(v, design)) {
      cli_error("--method: \"%s\" is not sobol, lhs, grid or corners", v);
      return CLI_USAGE;
    }
    return CLI_OK;
  }
  if (!cli_opt(argc, argv, i, "--seed", NULL, &v, missing)) return CLI_NEXT;
  if (*missing) return CLI_OK;
  char *end;
  errno = 0;
  const unsigned long long s = strtoull(v, &end, 10);
  if (end == v || *end || errno || v[0] == '-') {
    cli_error("--seed: \"%s\" is not a non-negative integer", v);
    return CLI_FAIL;
  }
  *seed = (uint64_t)s;
  return CLI_OK;
}
