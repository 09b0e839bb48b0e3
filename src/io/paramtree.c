/* The parameter table as a tree along its dotted keys (src/io/paramtree.h). */
#include "io/paramtree.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

pneu_param_child *pneu_param_children(const char *prefix, size_t *n) {
  size_t count, plen = strlen(prefix), nc = 0;
  const pneu_param_info *tab = pneu_param_table(&count);
  *n = 0;
  pneu_param_child *comp = malloc((count ? count : 1) * sizeof *comp);
  if (!comp) return NULL;
  for (size_t i = 0; i < count; ++i) {
    if (strncmp(tab[i].key, prefix, plen) != 0) continue;
    const char *rest = tab[i].key + plen, *dot = strchr(rest, '.');
    size_t len = dot ? (size_t)(dot - rest) : strlen(rest);
    if (len == 0 || len >= sizeof comp[0]) continue;
    size_t k = 0;
    while (k < nc && !(strncmp(comp[k], rest, len) == 0 && comp[k][len] == '\0')) ++k;
    if (k < nc) continue;
    memcpy(comp[nc], rest, len);
    comp[nc][len] = '\0';
    ++nc;
  }
  *n = nc;
  return comp;
}

const pneu_param_info *pneu_param_child_info(const char *prefix, const char *name, char *sub,
                                             size_t sub_size) {
  char full[512];
  snprintf(full, sizeof full, "%s%s", prefix, name);
  const pneu_param_info *in = pneu_param_find(full);
  if (!in) snprintf(sub, sub_size, "%s.", full);
  return in;
}
