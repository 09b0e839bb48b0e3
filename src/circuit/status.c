/* Status codes and located error messages (include/pneudrive/status.h). */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "pneudrive/status.h"

const char *pneu_strerror(pneu_status code) {
  switch (code) {
#define PNEU_STATUS_CASE_(name, value, msg) \
  case PNEU_##name:                         \
    return msg;
    PNEU_STATUS_MAP(PNEU_STATUS_CASE_)
#undef PNEU_STATUS_CASE_
  }
  return "unknown status";
}

pneu_status pneu_error_set(pneu_error *err, pneu_status code, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
    err->code = code;
    err->key[0] = '\0';
  }
  return code;
}

void pneu_error_set_key(pneu_error *err, const char *key) {
  if (!err) return;
  size_t n = key ? strlen(key) : 0;
  if (n >= sizeof err->key) n = 0;
  memcpy(err->key, key ? key : "", n);
  err->key[n] = '\0';
}

void pneu_error_clear(pneu_error *err) {
  if (err) {
    err->code = PNEU_OK;
    err->message[0] = '\0';
    err->key[0] = '\0';
  }
}
