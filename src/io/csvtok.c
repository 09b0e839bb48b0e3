/* The CSV tokenizer of the trace readers (src/io/csvtok.h). */
#include "io/csvtok.h"

#include <ctype.h>
#include <stdlib.h>
#include <string.h>

static int is_blank(char c, const char *blanks) {
  return blanks ? c != '\0' && strchr(blanks, c) != NULL : isspace((unsigned char)c);
}

int pneu_csv_split(char *line, char **fields, int max, const char *blanks) {
  int n = 0;
  char *p = line;
  for (;;) {
    if (n < max) fields[n] = p;
    ++n;
    char *c = strchr(p, ',');
    if (!c) break;
    *c = '\0';
    p = c + 1;
  }
  for (int i = 0; i < n && i < max; ++i) {
    char *f = fields[i];
    while (is_blank(*f, blanks)) ++f;
    char *e = f + strlen(f);
    while (e > f && is_blank(e[-1], blanks)) *--e = '\0';
    fields[i] = f;
  }
  return n;
}

int pneu_csv_blank(const char *line, const char *blanks) {
  return line[strspn(line, blanks)] == '\0';
}

int pneu_csv_number(const char *field, double *value) {
  char *end;
  *value = strtod(field, &end);
  return end != field && *end == '\0';
}
