/*
 * libFuzzer entry points of the fuzz targets in this folder. Each target file defines
 * LLVMFuzzerTestOneInput; built with clang -fsanitize=fuzzer it is a fuzzer, linked with
 * replay.c (any C17 compiler) it replays a corpus (the ctests fuzz_*_replay).
 * A target aborts (after printing what was violated) when a property fails.
 */
#ifndef PNEU_FUZZ_H
#define PNEU_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* 1 in the libFuzzer binaries (set by fuzz/CMakeLists.txt), 0 in the corpus replays. */
#ifndef PNEU_FUZZING
#define PNEU_FUZZING 0
#endif

/* Report a violated property and abort (a crash to libFuzzer, a failure to the replay). */
#define FUZZ_CHECK(cond, ...)                                                  \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "%s:%d: property violated: %s: ", __FILE__, __LINE__, #cond); \
      fprintf(stderr, __VA_ARGS__);                                            \
      fputc('\n', stderr);                                                     \
      abort();                                                                 \
    }                                                                          \
  } while (0)

#endif
