/* Private: the Sobol' sequence (robust.h's sobol design). */
#ifndef PNEU_FIT_SOBOL_H
#define PNEU_FIT_SOBOL_H

#include <stdint.h>

/** Dimensions with direction numbers (the first of new-joe-kuo-6.21201). */
#define PNEU_SOBOL_MAX_DIM 16

/** Direction numbers v[j][k] of dimension j for bit k, 32-bit (2^32 points). */
typedef struct pneu_sobol {
  int dim;
  uint32_t v[PNEU_SOBOL_MAX_DIM][32];
} pneu_sobol;

/** Direction numbers for dim dimensions (1 .. PNEU_SOBOL_MAX_DIM); returns 0, -1 if too many. */
int pneu_sobol_init(pneu_sobol *s, int dim);

/** Point `index` (0: the origin) in Gray-code order, each coordinate XOR-ed with shift[j]
 * (NULL: none): u[j] = (x_j ^ shift_j) / 2^32. */
void pneu_sobol_point(const pneu_sobol *s, uint32_t index, const uint32_t *shift, double *u);

#endif
