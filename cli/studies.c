/* A study's JSON results (tune, fit, robust, optimal, sweep --json) flattened into rows
 * "key.path = value" for the design report (cmd_report.c). A small reader of the JSON these
 * commands write: objects, arrays, strings, numbers, true, false, null; an array of more than
 * CLI_STUDY_ARRAY_ITEMS items shows its first ones and how many there are. */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#define CLI_STUDY_ARRAY_ITEMS 12
#define CLI_STUDY_DEPTH 8

typedef struct reader {
  const char *s, *end;
  cli_study_row_fn row;
  void *ctx;
  int rows, max_rows;
  int error;
} reader;

static void skip_ws(reader *r) {
  while (r->s < r->end && isspace((unsigned char)*r->s)) ++r->s;
}

/* A JSON string at r->s into out (escapes decoded for the ASCII ones, \uXXXX kept as is). */
static int read_string(reader *r, char *out, size_t size) {
  size_t o = 0;
  if (r->s >= r->end || *r->s != '"') return 0;
  ++r->s;
  while (r->s < r->end && *r->s != '"') {
    char c = *r->s++;
    if (c == '\\' && r->s < r->end) {
      char e = *r->s++;
      c = e == 'n' ? ' ' : e == 't' ? ' ' : e == 'r' ? ' ' : e == 'b' || e == 'f' ? ' ' : e;
      if (e == 'u') { /* kept as written */
        if (o + 2 < size) out[o++] = '\\', out[o++] = 'u';
        continue;
      }
    }
    if (o + 1 < size) out[o++] = c;
  }
  if (r->s >= r->end) return 0;
  ++r->s;
  out[o] = '\0';
  return 1;
}

static void emit(reader *r, const char *key, const char *value) {
  if (r->rows >= r->max_rows) return;
  ++r->rows;
  r->row(r->ctx, key, value);
}

static void value(reader *r, const char *key, int depth);

static void join(char *out, size_t size, const char *key, const char *part) {
  snprintf(out, size, "%s%s%s", key, key[0] ? "." : "", part);
}

static void object(reader *r, const char *key, int depth) {
  ++r->s; /* { */
  skip_ws(r);
  if (r->s < r->end && *r->s == '}') {
    ++r->s;
    return;
  }
  while (!r->error && r->s < r->end) {
    skip_ws(r);
    char name[128], sub[512];
    if (!read_string(r, name, sizeof name)) {
      r->error = 1;
      return;
    }
    skip_ws(r);
    if (r->s >= r->end || *r->s != ':') {
      r->error = 1;
      return;
    }
    ++r->s;
    join(sub, sizeof sub, key, name);
    value(r, sub, depth + 1);
    skip_ws(r);
    if (r->s < r->end && *r->s == ',') {
      ++r->s;
      continue;
    }
    if (r->s < r->end && *r->s == '}') {
      ++r->s;
      return;
    }
    r->error = 1;
  }
}

/* An array of scalars is one row "[1, 2, 3]" (its first items, then "... (N)"); an array of
 * objects or arrays gives rows key[0]..., key[1]..., up to CLI_STUDY_ARRAY_ITEMS of them. */
static void array(reader *r, const char *key, int depth) {
  ++r->s; /* [ */
  char line[1024] = "[";
  size_t len = 1;
  int n = 0, scalars = 1;
  skip_ws(r);
  while (!r->error && r->s < r->end && *r->s != ']') {
    skip_ws(r);
    if (*r->s == '{' || *r->s == '[') {
      scalars = 0;
      char sub[512];
      snprintf(sub, sizeof sub, "%s[%d]", key, n);
      if (n < CLI_STUDY_ARRAY_ITEMS) {
        value(r, sub, depth + 1);
      } else { /* skipped: read without rows */
        const int saved = r->max_rows;
        r->max_rows = r->rows;
        value(r, sub, depth + 1);
        r->max_rows = saved;
      }
    } else {
      const char *a = r->s;
      char text[256];
      if (*r->s == '"') {
        if (!read_string(r, text, sizeof text)) {
          r->error = 1;
          return;
        }
      } else {
        while (r->s < r->end && *r->s != ',' && *r->s != ']' && !isspace((unsigned char)*r->s))
          ++r->s;
        snprintf(text, sizeof text, "%.*s", (int)(r->s - a), a);
      }
      if (n < CLI_STUDY_ARRAY_ITEMS && len + strlen(text) + 4 < sizeof line)
        len += (size_t)snprintf(line + len, sizeof line - len, "%s%s", n ? ", " : "", text);
    }
    ++n;
    skip_ws(r);
    if (r->s < r->end && *r->s == ',') ++r->s;
  }
  if (r->s >= r->end) {
    r->error = 1;
    return;
  }
  ++r->s; /* ] */
  if (scalars || n == 0) {
    if (n > CLI_STUDY_ARRAY_ITEMS)
      snprintf(line + len, sizeof line - len, ", ... (%d values)]", n);
    else
      snprintf(line + len, sizeof line - len, "]");
    emit(r, key, line);
  } else if (n > CLI_STUDY_ARRAY_ITEMS) {
    char note[64];
    snprintf(note, sizeof note, "%d items; the first %d above", n, CLI_STUDY_ARRAY_ITEMS);
    emit(r, key, note);
  }
}

static void value(reader *r, const char *key, int depth) {
  skip_ws(r);
  if (r->s >= r->end || depth > CLI_STUDY_DEPTH) {
    r->error = 1;
    return;
  }
  if (*r->s == '{') {
    object(r, key, depth);
  } else if (*r->s == '[') {
    array(r, key, depth);
  } else if (*r->s == '"') {
    char text[512];
    if (!read_string(r, text, sizeof text)) r->error = 1;
    else emit(r, key, text);
  } else {
    const char *a = r->s;
    while (r->s < r->end && *r->s != ',' && *r->s != '}' && *r->s != ']' &&
           !isspace((unsigned char)*r->s))
      ++r->s;
    if (r->s == a) {
      r->error = 1;
      return;
    }
    char text[128];
    snprintf(text, sizeof text, "%.*s", (int)(r->s - a), a);
    emit(r, key, text);
  }
}

int cli_study_rows(const char *text, size_t len, int max_rows, cli_study_row_fn row, void *ctx) {
  reader r = {text, text + len, row, ctx, 0, max_rows, 0};
  value(&r, "", 0);
  skip_ws(&r);
  if (!r.error && r.s != r.end) r.error = 1;
  return r.error ? -1 : r.rows;
}
