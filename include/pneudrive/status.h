/**
 * @file status.h
 * Status codes and located error messages.
 *
 * Every fallible library function returns a pneu_status (0 on success, negative on failure) and,
 * when given a pneu_error, fills it with a one-line human-readable message that names the place
 * (file:line:column, key path, simulated time). The library never prints or exits.
 */
#ifndef PNEUDRIVE_STATUS_H
#define PNEUDRIVE_STATUS_H

#include "pneudrive/export.h"

#ifdef __cplusplus
extern "C" {
#endif

/** X-macro: name, value, default message. One list builds the enum and pneu_strerror(). */
#define PNEU_STATUS_MAP(X)                                        \
  X(OK, 0, "success")                                             \
  X(EINVAL, -1, "invalid argument")                               \
  X(ENOMEM, -2, "out of memory")                                  \
  X(EIO, -3, "input/output error")                                \
  X(EPARSE, -4, "malformed input")                                \
  X(ERANGE, -5, "value out of range")                             \
  X(EKEY, -6, "unknown or duplicate key")                         \
  X(ETYPE, -7, "wrong value type")                                \
  X(EUNIT, -8, "bad or incompatible unit")                        \
  X(ECONSIST, -9, "inconsistent parameters")                      \
  X(ESOLVER, -10, "solver failure")                               \
  X(ELIMIT, -11, "limit reached")

typedef enum pneu_status {
#define PNEU_STATUS_ENUM_(name, value, msg) PNEU_##name = (value),
  PNEU_STATUS_MAP(PNEU_STATUS_ENUM_)
#undef PNEU_STATUS_ENUM_
} pneu_status;

/** Maximum length of a located error message, including the terminating NUL. */
#define PNEU_ERROR_MAX 1024

/** Maximum length of the key path an error is about, including the terminating NUL. */
#define PNEU_ERROR_KEY_MAX 128

/** A located error: status plus a one-line message (no trailing newline). */
typedef struct pneu_error {
  pneu_status code;
  char message[PNEU_ERROR_MAX];
  /** Key path of the parameter the error is about, e.g. "cylinder.bore"; for a rule between
   * parameters their keys separated by commas, the one named first first
   * ("control.x_close,cylinder.stroke"); "" if none or too long to hold. Set by the functions
   * that check parameters, so a caller can locate or highlight them without reading the
   * message. */
  char key[PNEU_ERROR_KEY_MAX];
} pneu_error;

/** Static description of a status code; never NULL. */
PNEU_API const char *pneu_strerror(pneu_status code);

/** Fill err (if non-NULL) with code and a printf-style message, and no key; returns code. */
PNEU_API pneu_status pneu_error_set(pneu_error *err, pneu_status code, const char *fmt, ...)
         #if defined(__GNUC__)
             __attribute__((format(printf, 3, 4)))
         #endif
             ;

/** Record in err (if non-NULL) the key path the error is about (after pneu_error_set, which
 * clears it); a key that does not fit is recorded as "". */
PNEU_API void pneu_error_set_key(pneu_error *err, const char *key);

/** Clear err to PNEU_OK with an empty message and no key. */
PNEU_API void pneu_error_clear(pneu_error *err);

#ifdef __cplusplus
}
#endif
#endif
