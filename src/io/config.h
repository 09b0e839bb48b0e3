/*
 * Private to the parameter-file code (include/pneudrive/io.h), split by concern:
 *   config_load.c   the file format, the walk over a parsed file, loading and validation
 *   config_value.c  reals, enums and tables from JSON values (units, ranges)
 *   config_keys.c   sections and "did you mean" suggestions for unknown keys
 *   config_set.c    --set key.path=value
 *   config_msg.c    located one-line messages (positions from src/io/jsonpos.c)
 *   config_write.c  the writer of a complete parameter file
 */
#ifndef PNEU_IO_CONFIG_H
#define PNEU_IO_CONFIG_H

#include <jansson.h>
#include <stddef.h>

#include "pneudrive/io.h"

/* The cost bound of a parameter file: a file of this many bytes or more, nesting deeper than
 * this (the table's keys nest 3 deep, a table 2 more), or more values than this (a complete
 * file has about 300) is refused before it is parsed, with its position. */
#define PNEU_PARAMS_FILE_MAX (4u << 20)
#define PNEU_PARAMS_FILE_MAX_TEXT "4 MiB"
#define PNEU_PARAMS_DEPTH_MAX 32
#define PNEU_PARAMS_VALUES_MAX 100000

/* What is being loaded, and where its messages go. */
typedef struct pneu_loader {
  const char *name; /* file name, or NULL for --set */
  const char *text; /* raw text for locating, or NULL */
  size_t len;
  pneu_params *p;   /* the parameters being changed (a copy while loading a file) */
  pneu_error *err;
  const char *alias_key, *alias_at; /* an error about alias_key is located at path alias_at (an
                                       instance's own parameter: netlist.NAME.params.KEY is
                                       netlist[i].params.KEY in the file), or NULL */
  const json_t *groups; /* the file's named parameter groups ("groups": {NAME: {...}}), or NULL */
} pneu_loader;

/* "NAME:LINE:COL: KEY: body" (line <= 0: "NAME: KEY: body"), or "--set KEY: body"; the key
 * (may be NULL) is escaped and, when long, shortened. */
pneu_status pneu_cfg_emit(const pneu_loader *ld, pneu_status code, int line, int col,
                          const char *key, const char *body);

/* An error about key path `key`, located at path `at` (NULL: at key) or at its nearest
 * located parent. */
pneu_status pneu_cfg_fail(const pneu_loader *ld, pneu_status code, const char *at,
                          const char *key, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/* "object", "array", "string", "number", "boolean", "null". */
const char *pneu_cfg_json_kind(const json_t *v);

/* Set parameter `in` of ld->p from JSON value v (number, unit string, enum name, table). */
pneu_status pneu_cfg_apply(const pneu_loader *ld, const pneu_param_info *in, const json_t *v);

/* A real from JSON value v (a number in `unit`, or a "<number> <unit>" string; gauge: a
 * pressure that may be marked gauge), SI into *out; errors about key, located at path at. */
pneu_status pneu_cfg_real(const pneu_loader *ld, const json_t *v, const char *unit, int gauge,
                          const char *at, const char *key, double *out);

/* A netlist component's step program (its "steps", "transitions", "outputs";
 * src/io/config_sequence.c) into ld->p->sequence; errors located in the file. */
pneu_status pneu_cfg_sequence_read(const pneu_loader *ld, const json_t *o, int i);
/* The step program p->sequence of component c as members of its JSON object o; -1 if out of
 * memory. */
int pneu_cfg_sequence_json(const pneu_sequence_def *q, json_t *o);

/* 1 if some parameter key starts with "prefix.". */
int pneu_cfg_is_section(const char *prefix);

/* " (did you mean \"carriage.mass\"?)" or "" for an unknown key path. */
void pneu_cfg_suggest(const char *key, char *buf, size_t size);

/* The error for the unknown key `key` (a member name) at key path `path`. */
pneu_status pneu_cfg_unknown_key(const pneu_loader *ld, const char *path, const char *key);

/* Read the "netlist" section (config_netlist.c) into ld->p->netlist, then the compatibility
 * rule: the article's reservoirs it joins without declaring them, added first (reservoir.c). */
pneu_status pneu_cfg_netlist(const pneu_loader *ld, const json_t *v);
/* The reader alone, without the compatibility rule (the article's drive itself: reference.c). */
pneu_status pneu_cfg_netlist_read(const pneu_loader *ld, const json_t *v);

/* 1 if path ("valve.muffler1") is an old group that is no field of pneu_params any more: its
 * keys in a file land on the instances that use it (config_netlist.c). */
int pneu_cfg_old_group(const char *path);
/* The netlist's components whose group is such an old group get their own parameters: the
 * fragment's defaults, and the keys the file root gives the group. */
pneu_status pneu_cfg_old_groups(const pneu_loader *ld, const json_t *root);

/* Check the "groups" section (config_netlist.c): an object of named objects. */
pneu_status pneu_cfg_groups(const pneu_loader *ld, const json_t *v);

/* The place of key in the file: "netlist[i].REST" for "netlist.NAME.REST" (an instance's own
 * parameter, NAME component i of p's netlist), else key itself; into buf (size n). */
const char *pneu_cfg_netlist_path(const pneu_params *p, const char *key, char *buf, size_t n);
/* Check ld->p's netlist (pneu_netlist_check), the error located at the component and port. */
pneu_status pneu_cfg_netlist_check(const pneu_loader *ld);

/* The netlist as a JSON array of component objects (config_netlist.c); NULL if out of memory. */
json_t *pneu_cfg_netlist_json(const pneu_netlist_def *d, const pneu_sequence_def *q);

#endif
