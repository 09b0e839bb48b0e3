/*
 * Keys of the parameter file (src/io/config.h): sections of the table's dotted keys, and the
 * "did you mean" suggestion for an unknown key (the nearest key or section at the same depth by
 * edit distance, else the same name in another section).
 */
#include <stdio.h>
#include <string.h>

#include "circuit/types.h"
#include "io/config.h"

#define KEY_CAP 512 /* keys longer than this are never near a parameter key */

int pneu_cfg_is_section(const char *prefix) { return pneu_param_find_prefix(prefix); }

static size_t edit_distance(const char *a, size_t la, const char *b, size_t lb) {
  size_t row[KEY_CAP + 1];
  if (la > KEY_CAP || lb > KEY_CAP) return (size_t)-1;
  for (size_t j = 0; j <= lb; ++j) row[j] = j;
  for (size_t i = 1; i <= la; ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= lb; ++j) {
      size_t up = row[j];
      size_t best = diag + (a[i - 1] != b[j - 1]);
      if (up + 1 < best) best = up + 1;
      if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
      row[j] = best;
      diag = up;
    }
  }
  return row[lb];
}

static size_t count_dots(const char *s, size_t n) {
  size_t d = 0;
  for (size_t i = 0; i < n; ++i) d += s[i] == '.';
  return d;
}

/* " (did you mean \"carriage.mass\"?)" or "". */
void pneu_cfg_suggest(const char *key, char *buf, size_t size) {
  size_t count, lk = strlen(key), dk = count_dots(key, lk), best = (size_t)-1;
  const pneu_param_info *tab = pneu_param_table(&count);
  const char *lastk = strrchr(key, '.');
  lastk = lastk ? lastk + 1 : key;
  const char *cand = NULL;
  size_t cand_len = 0;
  size_t ll = strlen(lastk), limit = ll / 3 < 3 ? ll / 3 : 3;
  if (limit < 1) limit = 1;
  buf[0] = '\0';
  for (size_t i = 0; i < count; ++i) {
    const char *k = tab[i].key;
    /* the key itself and each of its sections, at the same depth as the unknown key; the
     * distance is at least the length difference, so far longer or shorter keys are skipped */
    for (size_t end = 0;; ++end) {
      if (k[end] != '.' && k[end] != '\0') continue;
      if (count_dots(k, end) == dk && (lk > end ? lk - end : end - lk) <= limit) {
        size_t d = edit_distance(key, lk, k, end);
        if (d < best) {
          best = d;
          cand = k;
          cand_len = end;
        }
      }
      if (k[end] == '\0') break;
    }
  }
  if (cand && best <= limit) {
    snprintf(buf, size, " (did you mean \"%.*s\"?)", (int)cand_len, cand);
    return;
  }
  /* Same name in another section, e.g. cylinder.mass -> carriage.mass. */
  for (size_t i = 0; i < count && dk > 0; ++i) {
    const char *last = strrchr(tab[i].key, '.');
    if (last && strcmp(last + 1, lastk) == 0 && count_dots(tab[i].key, strlen(tab[i].key)) == dk) {
      snprintf(buf, size, " (did you mean \"%s\"?)", tab[i].key);
      return;
    }
  }
}

pneu_status pneu_cfg_unknown_key(const pneu_loader *ld, const char *path, const char *key) {
  char hint[KEY_CAP + 32];
  if (strchr(key, '.'))
    snprintf(hint, sizeof hint, "; write nested objects instead of dotted keys");
  else
    pneu_cfg_suggest(path, hint, sizeof hint);
  return pneu_cfg_fail(ld, PNEU_EKEY, NULL, path, "unknown key%s", hint);
}

