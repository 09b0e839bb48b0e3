/*
 * A small FMU importer for the tests (FMI 3.0 and 2.0): unzip an FMU with libzip into a
 * temporary directory, read modelDescription.xml with libxml2 and check it (well-formed,
 * unique value references, units defined and as in the parameter table, legal causality and
 * variability), and find the binary. The FMI-version-specific calls are in test_fmi3.c and
 * test_fmi2.c. Written for pneudrive's tests from the FMI specifications.
 */
#ifndef PNEU_TEST_FMU_IMPORTER_H
#define PNEU_TEST_FMU_IMPORTER_H

#define _POSIX_C_SOURCE 200809L
#define _XOPEN_SOURCE 700

#include <ftw.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zip.h>

#include "pneudrive/pneudrive.h"
#include "test_util.h"

#define IMP_MAX_VARS 1024

typedef struct imp_var {
  char name[96], type[16], causality[24], variability[16], initial[16], unit[32];
  unsigned vr;
  int has_start, has_derivative, index; /* index: 1-based position in ModelVariables */
  double start;
  unsigned derivative; /* FMI 3: the state's value reference; FMI 2: its index */
} imp_var;

typedef struct imp_fmu {
  char dir[256];        /* the unzipped FMU */
  char so[512];         /* its binary */
  char resources[600];  /* resources/ with a trailing slash */
  char token[80];
  char id[64];
  int fmi;              /* 3 or 2 */
  int nvars;
  imp_var var[IMP_MAX_VARS];
  int nstates, nindicators; /* derivatives in ModelStructure; event indicators */
  char units[64][32];
  int nunits;
  int has_me, has_cs;
} imp_fmu;

static int imp_rm(const char *path, const struct stat *sb, int flag, struct FTW *ftw) {
  (void)sb;
  (void)flag;
  (void)ftw;
  return remove(path);
}

static void imp_cleanup(imp_fmu *f) {
  if (f->dir[0]) nftw(f->dir, imp_rm, 16, FTW_DEPTH | FTW_PHYS);
}

/* Export CONFIG with `pneudrive fmu ARGS` into dir/NAME.fmu; returns 0 on exit 0. */
static int imp_export(const char *dir, const char *name, const char *config, const char *args) {
  char cmd[2048];
  snprintf(cmd, sizeof cmd, "'%s' fmu '%s/examples/%s' -o '%s/%s.fmu' -q %s", PNEU_CLI,
           PNEU_SOURCE_DIR, config, dir, name, args);
  return system(cmd);
}

static int imp_unzip(const char *fmu, const char *dir) {
  int ze = 0;
  zip_t *za = zip_open(fmu, ZIP_RDONLY, &ze);
  if (!za) return -1;
  const zip_int64_t n = zip_get_num_entries(za, 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    const char *name = zip_get_name(za, (zip_uint64_t)i, 0);
    if (!name || strstr(name, "..")) {
      zip_close(za);
      return -1;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    for (char *s = path + strlen(dir) + 1; (s = strchr(s, '/')); ++s) { /* the folders */
      *s = '\0';
      mkdir(path, 0700);
      *s = '/';
    }
    if (name[strlen(name) - 1] == '/') continue;
    zip_file_t *zf = zip_fopen_index(za, (zip_uint64_t)i, 0);
    FILE *out = fopen(path, "wb");
    if (!zf || !out) {
      if (zf) zip_fclose(zf);
      if (out) fclose(out);
      zip_close(za);
      return -1;
    }
    char chunk[65536];
    zip_int64_t k;
    while ((k = zip_fread(zf, chunk, sizeof chunk)) > 0) fwrite(chunk, 1, (size_t)k, out);
    zip_fclose(zf);
    fclose(out);
  }
  zip_close(za);
  return 0;
}

static void attr(xmlNode *n, const char *name, char *out, size_t size) {
  xmlChar *v = xmlGetProp(n, (const xmlChar *)name);
  snprintf(out, size, "%s", v ? (const char *)v : "");
  if (v) xmlFree(v);
}

static int has_attr(xmlNode *n, const char *name) {
  return xmlHasProp(n, (const xmlChar *)name) != NULL;
}

static int is(xmlNode *n, const char *name) {
  return n->type == XML_ELEMENT_NODE && strcmp((const char *)n->name, name) == 0;
}

static const imp_var *imp_find(const imp_fmu *f, const char *name) {
  for (int i = 0; i < f->nvars; ++i)
    if (strcmp(f->var[i].name, name) == 0) return &f->var[i];
  return NULL;
}

static void read_var(imp_fmu *f, xmlNode *n, xmlNode *typed, const char *type) {
  assert_true(f->nvars < IMP_MAX_VARS);
  imp_var *v = &f->var[f->nvars++];
  memset(v, 0, sizeof *v);
  v->index = f->nvars;
  snprintf(v->type, sizeof v->type, "%s", type);
  char s[64];
  attr(n, "name", v->name, sizeof v->name);
  attr(n, "valueReference", s, sizeof s);
  assert_true(s[0] != '\0');
  v->vr = (unsigned)strtoul(s, NULL, 10);
  attr(n, "causality", v->causality, sizeof v->causality);
  if (!v->causality[0]) snprintf(v->causality, sizeof v->causality, "local");
  attr(n, "variability", v->variability, sizeof v->variability);
  if (!v->variability[0])
    snprintf(v->variability, sizeof v->variability,
             strcmp(type, "Float64") == 0 || strcmp(type, "Real") == 0 ? "continuous"
                                                                        : "discrete");
  attr(n, "initial", v->initial, sizeof v->initial);
  attr(typed, "unit", v->unit, sizeof v->unit);
  if ((v->has_start = has_attr(typed, "start"))) {
    attr(typed, "start", s, sizeof s);
    v->start = strcmp(s, "true") == 0 ? 1.0 : strcmp(s, "false") == 0 ? 0.0 : strtod(s, NULL);
  }
  if ((v->has_derivative = has_attr(typed, "derivative"))) {
    attr(typed, "derivative", s, sizeof s);
    v->derivative = (unsigned)strtoul(s, NULL, 10);
  }
}

/* Legal causality x variability combinations (FMI 3.0 section 2.4.7.4, FMI 2.0 section 2.2.7). */
static int legal(const imp_var *v) {
  const char *c = v->causality, *w = v->variability;
  const int real = strcmp(v->type, "Float64") == 0 || strcmp(v->type, "Real") == 0;
  if (strcmp(w, "continuous") == 0 && !real) return 0; /* only reals are continuous */
  if (strcmp(c, "parameter") == 0 || strcmp(c, "calculatedParameter") == 0 ||
      strcmp(c, "structuralParameter") == 0)
    return strcmp(w, "fixed") == 0 || strcmp(w, "tunable") == 0;
  if (strcmp(c, "input") == 0) return strcmp(w, "discrete") == 0 || strcmp(w, "continuous") == 0;
  if (strcmp(c, "output") == 0)
    return strcmp(w, "constant") == 0 || strcmp(w, "discrete") == 0 || strcmp(w, "continuous") == 0;
  if (strcmp(c, "independent") == 0) return strcmp(w, "continuous") == 0 && real && !v->has_start;
  if (strcmp(c, "local") == 0)
    return strcmp(w, "constant") == 0 || strcmp(w, "fixed") == 0 || strcmp(w, "tunable") == 0 ||
           strcmp(w, "discrete") == 0 || strcmp(w, "continuous") == 0;
  return 0;
}

/* Read and check modelDescription.xml; fails the test on any violation. */
static void imp_read_description(imp_fmu *f) {
  char path[512];
  snprintf(path, sizeof path, "%s/modelDescription.xml", f->dir);
  xmlDoc *doc = xmlReadFile(path, NULL, XML_PARSE_NONET);
  if (!doc) {
    print_error("modelDescription.xml is not well-formed XML\n");
    fail();
  }
  xmlNode *root = xmlDocGetRootElement(doc);
  assert_true(root && is(root, "fmiModelDescription"));
  char ver[16];
  attr(root, "fmiVersion", ver, sizeof ver);
  f->fmi = ver[0] == '3' ? 3 : 2;
  assert_string_equal(ver, f->fmi == 3 ? "3.0" : "2.0");
  attr(root, f->fmi == 3 ? "instantiationToken" : "guid", f->token, sizeof f->token);
  assert_true(f->token[0] != '\0');
  if (f->fmi == 2) {
    char s[32];
    attr(root, "numberOfEventIndicators", s, sizeof s);
    f->nindicators = atoi(s);
  }
  for (xmlNode *n = root->children; n; n = n->next) {
    if (is(n, "ModelExchange") || is(n, "CoSimulation")) {
      attr(n, "modelIdentifier", f->id, sizeof f->id);
      if (is(n, "ModelExchange")) f->has_me = 1;
      else f->has_cs = 1;
    } else if (is(n, "UnitDefinitions")) {
      for (xmlNode *u = n->children; u; u = u->next)
        if (is(u, "Unit") && f->nunits < 64) attr(u, "name", f->units[f->nunits++], 32);
    } else if (is(n, "ModelVariables")) {
      for (xmlNode *v = n->children; v; v = v->next) {
        if (v->type != XML_ELEMENT_NODE) continue;
        if (f->fmi == 3) {
          read_var(f, v, v, (const char *)v->name);
        } else {
          assert_true(is(v, "ScalarVariable"));
          xmlNode *t = v->children;
          while (t && t->type != XML_ELEMENT_NODE) t = t->next;
          assert_non_null(t);
          read_var(f, v, t, (const char *)t->name);
        }
      }
    } else if (is(n, "ModelStructure")) {
      for (xmlNode *s = n->children; s; s = s->next) {
        if (is(s, "ContinuousStateDerivative")) f->nstates++;
        if (is(s, "EventIndicator")) f->nindicators++;
        if (is(s, "Derivatives"))
          for (xmlNode *u = s->children; u; u = u->next) f->nstates += is(u, "Unknown");
      }
    }
  }
  xmlFreeDoc(doc);
  assert_true(f->id[0] != '\0');
  assert_true(f->nvars > 50);
  /* unique value references (FMI 2.0 asks this per type only; these are unique over all) */
  for (int i = 0; i < f->nvars; ++i)
    for (int k = i + 1; k < f->nvars; ++k)
      if (f->var[i].vr == f->var[k].vr) {
        print_error("value reference %u of %s is also %s's\n", f->var[i].vr, f->var[i].name,
                    f->var[k].name);
        fail();
      }
  size_t count;
  (void)pneu_param_table(&count);
  int nparams = 0;
  for (int i = 0; i < f->nvars; ++i) {
    const imp_var *v = &f->var[i];
    if (!legal(v)) {
      print_error("%s: causality %s with variability %s (%s) is not legal\n", v->name,
                  v->causality, v->variability, v->type);
      fail();
    }
    if (strcmp(v->causality, "parameter") == 0 || strcmp(v->causality, "input") == 0 ||
        strcmp(v->variability, "constant") == 0)
      assert_true(v->has_start); /* they need a start value */
    if (v->unit[0]) { /* a unit used is defined */
      int found = 0;
      for (int k = 0; k < f->nunits && !found; ++k) found = strcmp(f->units[k], v->unit) == 0;
      if (!found) {
        print_error("%s: unit %s is not in UnitDefinitions\n", v->name, v->unit);
        fail();
      }
    }
    const pneu_param_info *in = pneu_param_find(v->name);
    if (in && in->kind == PNEU_PARAM_REAL) { /* a parameter has the table's unit */
      ++nparams;
      const char *want = strcmp(in->unit, "1") == 0 ? "" : in->unit;
      if (strcmp(v->unit, want) != 0) {
        print_error("%s: unit \"%s\", the parameter table has \"%s\"\n", v->name, v->unit, want);
        fail();
      }
    }
    if (v->has_derivative) { /* the state it is the derivative of exists */
      int found = 0;
      for (int k = 0; k < f->nvars && !found; ++k)
        found = f->fmi == 3 ? f->var[k].vr == v->derivative : f->var[k].index == (int)v->derivative;
      assert_true(found);
    }
  }
  assert_true(nparams > 100 && (size_t)nparams < count);
  snprintf(f->so, sizeof f->so, "%s/binaries/x86_64-linux/%s.so", f->dir, f->id);
  snprintf(f->resources, sizeof f->resources, "%s/resources/", f->dir);
  assert_int_equal(access(f->so, R_OK), 0);
}

/* Export, unzip and read an FMU of examples/CONFIG into f (f->dir: a new temporary folder). */
static void imp_open(imp_fmu *f, const char *config, const char *args) {
  memset(f, 0, sizeof *f);
  snprintf(f->dir, sizeof f->dir, "/tmp/pneu-fmu-test.XXXXXX");
  assert_non_null(mkdtemp(f->dir));
  assert_int_equal(imp_export(f->dir, "drive", config, args), 0);
  char fmu[512];
  snprintf(fmu, sizeof fmu, "%s/drive.fmu", f->dir);
  assert_int_equal(imp_unzip(fmu, f->dir), 0);
  imp_read_description(f);
}

static unsigned imp_vr(const imp_fmu *f, const char *name) {
  const imp_var *v = imp_find(f, name);
  if (!v) {
    print_error("no variable %s in modelDescription.xml\n", name);
    fail();
  }
  return v->vr;
}

#endif
