/*
 * --set key.path=value (include/pneudrive/io.h): the value as in a file (a number, "40 mm", an
 * enum name, a JSON table), or bare text such as 40 mm or circuit taken as a string.
 */
#include <jansson.h>
#include <stdio.h>
#include <string.h>

#include "io/config.h"
#include "io/jsonpos.h"

#define KEY_CAP 512

pneu_status pneu_params_set(pneu_params *p, const char *assignment, pneu_error *err) {
  pneu_error_clear(err);
  if (!p || !assignment) return pneu_error_set(err, PNEU_EINVAL, "--set: no parameters or no assignment");
  pneu_loader ld = {NULL, NULL, 0, p, err};
  const char *eq = strchr(assignment, '=');
  if (!eq) return pneu_cfg_emit(&ld, PNEU_EINVAL, 0, 0, assignment, "expected key.path=value");
  const char *kb = assignment, *ke = eq;
  while (kb < ke && pneu_json_is_ws(*kb)) ++kb;
  while (ke > kb && pneu_json_is_ws(ke[-1])) --ke;
  char key[KEY_CAP];
  if (ke == kb)
    return pneu_cfg_emit(&ld, PNEU_EINVAL, 0, 0, assignment, "expected key.path=value with a key");
  if ((size_t)(ke - kb) >= sizeof key)
    return pneu_cfg_emit(&ld, PNEU_EKEY, 0, 0, assignment, "unknown key");
  memcpy(key, kb, (size_t)(ke - kb));
  key[ke - kb] = '\0';

  const pneu_param_info *in = pneu_param_find(key);
  if (!in) {
    if (pneu_cfg_is_section(key))
      return pneu_cfg_fail(&ld, PNEU_EKEY, NULL, key,
                  "is a section, not a parameter; set one of its keys, e.g. %s.<name>", key);
    char hint[KEY_CAP + 32];
    pneu_cfg_suggest(key, hint, sizeof hint);
    return pneu_cfg_fail(&ld, PNEU_EKEY, NULL, key, "unknown key%s", hint);
  }

  const char *vb = eq + 1, *ve = eq + strlen(eq);
  while (vb < ve && pneu_json_is_ws(*vb)) ++vb;
  while (ve > vb && pneu_json_is_ws(ve[-1])) --ve;
  if (vb == ve) return pneu_cfg_fail(&ld, PNEU_EPARSE, NULL, key, "empty value");

  json_error_t je;
  json_t *v = json_loadb(vb, (size_t)(ve - vb), JSON_DECODE_ANY | JSON_REJECT_DUPLICATES, &je);
  if (!v) {
    if (in->kind == PNEU_PARAM_TABLE)
      return pneu_cfg_fail(&ld, PNEU_EPARSE, NULL, key, "not a JSON table [[x, y], ...] (column %d: %s)",
                  je.column, je.text);
    /* Bare text such as 40 mm or circuit; 'single quotes' are removed. */
    if (ve - vb >= 2 && *vb == '\'' && ve[-1] == '\'') ++vb, --ve;
    v = json_stringn(vb, (size_t)(ve - vb));
    if (!v) return pneu_cfg_fail(&ld, PNEU_EPARSE, NULL, key, "the value is not valid UTF-8 text");
  }
  pneu_status st = pneu_cfg_apply(&ld, in, v);
  json_decref(v);
  if (st == PNEU_OK) pneu_error_clear(err);
  return st;
}

