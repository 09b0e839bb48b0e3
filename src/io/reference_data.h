/*
 * The article's drive as data: the reference netlists data/netlist/NAME.json, compiled into the
 * core library at build time (data/embed.cmake writes the generated reference_data.c) and read
 * by src/io/reference.c. Nothing is read from disk at run time.
 */
#ifndef PNEU_IO_REFERENCE_DATA_H
#define PNEU_IO_REFERENCE_DATA_H

#include <stddef.h>

/** The variants, in the order CMakeLists.txt passes data/embed.cmake their names. */
typedef enum pneu_reference_variant {
  PNEU_REF_PROGRAM = 0, /* data/netlist/program.json: control.level program, on/off Р2 */
  PNEU_REF_CIRCUIT,     /* data/netlist/circuit.json: control.level circuit */
  PNEU_REF_PROPORTIONAL, /* data/netlist/proportional.json: the proportional Р2's strategies */
  PNEU_REF_COUNT
} pneu_reference_variant;

/** One embedded file: its path in the source tree (for the messages) and its bytes. */
typedef struct pneu_embedded_file {
  const char *path;
  const char *text; /* NUL-terminated */
  size_t len;       /* without the NUL */
} pneu_embedded_file;

extern const pneu_embedded_file pneu_reference_data[PNEU_REF_COUNT];

#endif
