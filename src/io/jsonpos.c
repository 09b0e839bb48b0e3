/*
 * Positions in a JSON text (src/io/jsonpos.h). jansson keeps no positions of a parsed document,
 * so this small scanner over the raw text (strings, escapes, nesting) finds the byte offset of
 * a key path such as "cylinder.bore" or of an array element "valve.x[2]", and the last key or
 * element that starts before an offset (where jansson stopped). Columns count characters (UTF-8
 * code points) from 1, as jansson's do.
 *
 * Cost: one pass over the text, no recursion deeper than SCAN_DEPTH (deeper values are skipped
 * as a whole), and one path buffer sized from the text, so keys of any length are located. A
 * search for a path skips every container that cannot hold it, so each byte is looked at a
 * bounded number of times whatever the keys' lengths.
 *
 * pneu_json_bound measures a text before it is handed to jansson (whose memory grows with the
 * number of values: 20 million "[]" take gigabytes): nesting depth and value count, in one pass
 * without allocation.
 */
#include "io/jsonpos.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SCAN_DEPTH 64 /* deeper values are skipped by the scanner, not descended */
#define INDEX_MAX 24  /* longest "[idx]" component, with its NUL */

typedef enum scan_mode {
  SCAN_FIND,   /* the first key/element whose path is `target` */
  SCAN_BEFORE, /* the last key/element starting before `before` */
  SCAN_AT      /* the path of the key/element that starts at `before` */
} scan_mode;

typedef struct scanner {
  const char *t;
  size_t n, i;
  int done;
  char *path; /* the current key path, NUL-terminated; cap bytes */
  size_t cap;
  scan_mode mode;
  const char *target;
  size_t tlen;
  int found;
  size_t found_off;
  size_t before;
} scanner;

int pneu_json_is_ws(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

static void sc_ws(scanner *s) {
  while (s->i < s->n && pneu_json_is_ws(s->t[s->i])) s->i++;
}

static void sc_put(char *out, size_t cap, size_t *len, char c) {
  if (out && *len + 1 < cap) out[*len] = c;
  (*len)++;
}

static void sc_put_utf8(char *out, size_t cap, size_t *len, unsigned long cp) {
  if (cp < 0x80) {
    sc_put(out, cap, len, (char)cp);
  } else if (cp < 0x800) {
    sc_put(out, cap, len, (char)(0xC0 | (cp >> 6)));
    sc_put(out, cap, len, (char)(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    sc_put(out, cap, len, (char)(0xE0 | (cp >> 12)));
    sc_put(out, cap, len, (char)(0x80 | ((cp >> 6) & 0x3F)));
    sc_put(out, cap, len, (char)(0x80 | (cp & 0x3F)));
  } else {
    sc_put(out, cap, len, (char)(0xF0 | (cp >> 18)));
    sc_put(out, cap, len, (char)(0x80 | ((cp >> 12) & 0x3F)));
    sc_put(out, cap, len, (char)(0x80 | ((cp >> 6) & 0x3F)));
    sc_put(out, cap, len, (char)(0x80 | (cp & 0x3F)));
  }
}

static int sc_hex4(scanner *s, unsigned long *v) {
  if (s->n - s->i < 4) return 0;
  *v = 0;
  for (int k = 0; k < 4; ++k) {
    char c = s->t[s->i++];
    int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10
            : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    if (d < 0) return 0;
    *v = *v * 16 + (unsigned long)d;
  }
  return 1;
}

/* A string at s->i (its opening quote), decoded into out (NUL-terminated, may be truncated;
 * *len is the full decoded length, never more than the raw length). 0 if malformed or
 * unterminated. */
static int sc_string(scanner *s, char *out, size_t cap, size_t *len) {
  size_t l = 0;
  s->i++;
  for (;;) {
    if (s->i >= s->n) return 0;
    char c = s->t[s->i++];
    if (c == '"') break;
    if (c != '\\') {
      if (out) {
        sc_put(out, cap, &l, c);
      } else { /* only the end is wanted: skip plain bytes quickly */
        const char *q = s->t + s->i, *e = s->t + s->n;
        while (q < e && *q != '"' && *q != '\\') ++q;
        s->i = (size_t)(q - s->t);
      }
      continue;
    }
    if (s->i >= s->n) return 0;
    char e = s->t[s->i++];
    switch (e) {
      case 'b': sc_put(out, cap, &l, '\b'); break;
      case 'f': sc_put(out, cap, &l, '\f'); break;
      case 'n': sc_put(out, cap, &l, '\n'); break;
      case 'r': sc_put(out, cap, &l, '\r'); break;
      case 't': sc_put(out, cap, &l, '\t'); break;
      case 'u': {
        unsigned long cp, lo;
        if (!sc_hex4(s, &cp)) return 0;
        if (cp >= 0xD800 && cp < 0xDC00 && s->n - s->i >= 6 && s->t[s->i] == '\\' &&
            s->t[s->i + 1] == 'u') {
          size_t save = s->i;
          s->i += 2;
          if (sc_hex4(s, &lo) && lo >= 0xDC00 && lo < 0xE000)
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          else
            s->i = save;
        }
        sc_put_utf8(out, cap, &l, cp);
        break;
      }
      default: sc_put(out, cap, &l, e); break; /* \" \\ \/ */
    }
  }
  if (out && cap) out[l < cap ? l : cap - 1] = '\0';
  if (len) *len = l;
  return 1;
}

/* Skip one value without descending (deep values, containers that cannot hold the target). */
static void sc_skip(scanner *s) {
  size_t depth = 0;
  while (s->i < s->n) {
    char c = s->t[s->i];
    if (c == '"') {
      if (!sc_string(s, NULL, 0, NULL)) {
        s->done = 1;
        return;
      }
    } else if (c == '{' || c == '[') {
      depth++;
      s->i++;
    } else if (c == '}' || c == ']') {
      if (depth == 0) return;
      depth--;
      s->i++;
    } else if (c == ',' && depth == 0) {
      return;
    } else {
      s->i++;
    }
    if (depth == 0 && (c == '}' || c == ']' || c == '"')) return;
  }
}

/* A key or element at offset off, whose path is s->path, plen bytes long; the first `from`
 * bytes are its container's path, which a search only enters when the target starts so. */
static void sc_visit(scanner *s, size_t off, size_t from, size_t plen) {
  switch (s->mode) {
    case SCAN_FIND:
      if (plen == s->tlen && memcmp(s->path + from, s->target + from, plen - from) == 0) {
        s->found = 1;
        s->found_off = off;
        s->done = 1;
      }
      break;
    case SCAN_BEFORE:
      if (off < s->before) {
        s->found = 1;
        s->found_off = off;
      } else {
        s->done = 1;
      }
      break;
    case SCAN_AT:
      if (off >= s->before) {
        s->found = off == s->before;
        s->found_off = off;
        s->done = 1;
      }
      break;
  }
}

/* 1 if the container whose path is s->path (plen bytes, the first `from` of them its parent's,
 * known to match) may hold what is searched for. */
static int sc_may_hold(const scanner *s, size_t from, size_t plen) {
  if (s->mode != SCAN_FIND) return 1;
  if (plen == 0) return 1;
  return plen < s->tlen && memcmp(s->path + from, s->target + from, plen - from) == 0 &&
         (s->target[plen] == '.' || s->target[plen] == '[');
}

/* Append "[idx]" to the path at plen; returns the new length. */
static size_t sc_index(scanner *s, size_t plen, long idx) {
  int w = snprintf(s->path + plen, s->cap - plen, "[%ld]", idx);
  return w > 0 ? plen + (size_t)w : plen;
}

/* At an object's or array's opening bracket: step over it; 1 if the container is empty (its
 * closing bracket `close` is stepped over too). */
static int sc_open(scanner *s, char close) {
  s->i++;
  sc_ws(s);
  if (s->i < s->n && s->t[s->i] == close) {
    s->i++;
    return 1;
  }
  return 0;
}

/* After a member's value (path cut back to plen unless the scan is done): 1 at a comma, stepped over, another member
 * follows; 0 at the closing bracket `close` (stepped over), or when the scan is done. */
static int sc_next(scanner *s, size_t plen, char close) {
  if (s->done) return 0; /* the path is left as found */
  s->path[plen] = '\0';
  sc_ws(s);
  if (s->i < s->n && s->t[s->i] == ',') {
    s->i++;
    return 1;
  }
  if (s->i < s->n && s->t[s->i] == close)
    s->i++;
  else
    s->done = 1;
  return 0;
}

/* The value at s->i, whose path is s->path (plen bytes; its parent's path is the first from). */
static void sc_value(scanner *s, size_t from, size_t plen, int depth) {
  sc_ws(s);
  if (s->done || s->i >= s->n) {
    s->done = 1;
    return;
  }
  char c = s->t[s->i];
  if ((c == '{' || c == '[') && (depth >= SCAN_DEPTH || !sc_may_hold(s, from, plen))) {
    sc_skip(s);
    return;
  }
  if (c == '{') {
    if (sc_open(s, '}')) return;
    do {
      sc_ws(s);
      if (s->i >= s->n || s->t[s->i] != '"') {
        s->done = 1;
        return;
      }
      size_t koff = s->i, klen, dot = plen > 0;
      /* decoded straight into the path: a key is never longer than its raw text */
      char *kp = s->path + plen + dot;
      if (!sc_string(s, kp, s->cap - plen - dot, &klen)) {
        s->done = 1;
        return;
      }
      if (dot) s->path[plen] = '.';
      if (memchr(kp, '\0', klen)) { /* "\u0000" in a key: matches no path */
        kp[0] = '\x01';
        klen = 1;
      }
      size_t nl = plen + dot + klen;
      s->path[nl] = '\0';
      sc_visit(s, koff, plen, nl);
      if (s->done) return;
      sc_ws(s);
      if (s->i >= s->n || s->t[s->i] != ':') {
        s->done = 1;
        return;
      }
      s->i++;
      sc_value(s, plen, nl, depth + 1);
    } while (sc_next(s, plen, '}'));
    return;
  }
  if (c == '[') {
    if (sc_open(s, ']')) return;
    long idx = 0;
    do {
      sc_ws(s);
      size_t nl = sc_index(s, plen, idx++);
      sc_visit(s, s->i, plen, nl);
      if (s->done) return;
      sc_value(s, plen, nl, depth + 1);
    } while (sc_next(s, plen, ']'));
    return;
  }
  if (c == '"') {
    if (!sc_string(s, NULL, 0, NULL)) s->done = 1;
    return;
  }
  size_t start = s->i;
  while (s->i < s->n && !pneu_json_is_ws(s->t[s->i]) && s->t[s->i] != ',' && s->t[s->i] != ']' &&
         s->t[s->i] != '}')
    s->i++;
  if (s->i == start) s->done = 1;
}

/* Set up a scan of t; 0 when out of memory. The path holds the keys of at most SCAN_DEPTH
 * levels (each no longer than its raw text), their dots and indices. */
static int sc_init(scanner *s, const char *t, size_t n, scan_mode mode) {
  memset(s, 0, sizeof *s);
  s->t = t;
  s->n = n;
  s->mode = mode;
  s->cap = n + (size_t)(SCAN_DEPTH + 1) * INDEX_MAX + 1;
  s->path = malloc(s->cap);
  if (!s->path) return 0;
  s->path[0] = '\0';
  return 1;
}

void pneu_json_linecol(const char *t, size_t n, size_t off, int *line, int *col) {
  int l = 1, c = 1;
  if (off > n) off = n;
  for (size_t i = 0; i < off; ++i) {
    unsigned char b = (unsigned char)t[i];
    if (b == '\n') {
      l++;
      c = 1;
    } else if ((b & 0xC0) != 0x80) {
      c++;
    }
  }
  *line = l;
  *col = c;
}

int pneu_json_find(const char *t, size_t n, const char *path, size_t *off) {
  scanner s;
  if (!t || !path || !sc_init(&s, t, n, SCAN_FIND)) return 0;
  s.target = path;
  s.tlen = strlen(path);
  sc_value(&s, 0, 0, 0);
  free(s.path);
  if (s.found) *off = s.found_off;
  return s.found;
}

char *pneu_json_last_before(const char *t, size_t n, size_t before, size_t *off) {
  scanner s;
  if (!t || !sc_init(&s, t, n, SCAN_BEFORE)) return NULL;
  s.before = before;
  sc_value(&s, 0, 0, 0);
  free(s.path);
  if (!s.found) return NULL;
  /* Its path: a second pass that stops at that offset (copying the path at every key would
   * cost the path's length per key). */
  size_t at = s.found_off;
  if (!sc_init(&s, t, n, SCAN_AT)) return NULL;
  s.before = at;
  sc_value(&s, 0, 0, 0);
  if (!s.found) {
    free(s.path);
    return NULL;
  }
  *off = at;
  return s.path;
}

int pneu_json_locate(const char *text, size_t len, const char *path, int *line, int *col) {
  size_t off;
  if (!pneu_json_find(text, len, path, &off)) return 0;
  pneu_json_linecol(text, len, off, line, col);
  return 1;
}

pneu_json_excess pneu_json_bound(const char *t, size_t n, size_t max_depth, size_t max_values,
                                 size_t *off) {
  size_t depth = 0, values = 1;
  for (size_t i = 0; i < n; ++i) {
    char c = t[i];
    if (c == '"') { /* to the closing quote, over escapes */
      for (++i; i < n && t[i] != '"'; ++i)
        if (t[i] == '\\') ++i;
      continue;
    }
    if (c == '[' || c == '{') {
      if (++depth > max_depth) {
        *off = i;
        return PNEU_JSON_TOO_DEEP;
      }
    } else if (c == ']' || c == '}') {
      if (depth) --depth;
    }
    /* every value but the first follows one of these; an empty container counts as one */
    if (c == '[' || c == '{' || c == ',' || c == ':') {
      if (++values > max_values) {
        *off = i;
        return PNEU_JSON_TOO_MANY;
      }
    }
  }
  return PNEU_JSON_FITS;
}

int pneu_json_value_span(const char *t, size_t n, const char *path, size_t *start, size_t *end) {
  size_t off, plen = path ? strlen(path) : 0;
  if (!t || !plen || !pneu_json_find(t, n, path, &off)) return 0;
  scanner s;
  memset(&s, 0, sizeof s);
  s.t = t;
  s.n = n;
  s.i = off;
  if (path[plen - 1] != ']') { /* a key: step over it and its colon */
    if (!sc_string(&s, NULL, 0, NULL)) return 0;
    sc_ws(&s);
    if (s.i >= n || t[s.i] != ':') return 0;
    s.i++;
    sc_ws(&s);
  }
  *start = s.i;
  sc_skip(&s);
  if (s.done || s.i <= *start) return 0;
  while (s.i > *start && pneu_json_is_ws(t[s.i - 1])) s.i--;
  *end = s.i;
  return 1;
}
