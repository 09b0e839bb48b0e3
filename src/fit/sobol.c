/*
 * The Sobol' sequence, see sobol.h. Construction (Bratley and Fox, ACM TOMS 14 (1988) 88-100;
 * Joe and Kuo, SIAM J. Sci. Comput. 30 (2008) 2635-2654): dimension 1 has m_k = 1 for every k;
 * dimension j > 1 has a primitive polynomial of degree s over GF(2) with inner coefficients a
 * (bit s-1-i of a is coefficient i) and initial odd m_1 .. m_s < 2^k; for k > s,
 *   m_k = 2^s m_{k-s} XOR m_{k-s} XOR 2 a_1 m_{k-1} XOR 2^2 a_2 m_{k-2} ... XOR 2^(s-1) a_(s-1) m_(k-s+1)
 * and v_k = m_k 2^(32-k). Point n is the XOR of v_k over the bits k of its Gray code n ^ (n >> 1),
 * so the first 2^m points of every dimension fill the 2^m dyadic intervals once each.
 */
#include "fit/sobol.h"

#include <stddef.h>

/* Joe and Kuo's table new-joe-kuo-6.21201, dimensions 2 to 16 (columns d, s, a, m_i):
 * data from the published table (https://web.maths.unsw.edu.au/~fkuo/sobol/). */
static const struct {
  int s;
  unsigned a;
  unsigned m[6];
} joe_kuo[PNEU_SOBOL_MAX_DIM - 1] = {
    {1, 0, {1}},                   /* d = 2 */
    {2, 1, {1, 3}},                /* 3 */
    {3, 1, {1, 3, 1}},             /* 4 */
    {3, 2, {1, 1, 1}},             /* 5 */
    {4, 1, {1, 1, 3, 3}},          /* 6 */
    {4, 4, {1, 3, 5, 13}},         /* 7 */
    {5, 2, {1, 1, 5, 5, 17}},      /* 8 */
    {5, 4, {1, 1, 5, 5, 5}},       /* 9 */
    {5, 7, {1, 1, 7, 11, 19}},     /* 10 */
    {5, 11, {1, 1, 5, 1, 1}},      /* 11 */
    {5, 13, {1, 1, 1, 3, 11}},     /* 12 */
    {5, 14, {1, 3, 5, 5, 31}},     /* 13 */
    {6, 1, {1, 3, 3, 9, 7, 49}},   /* 14 */
    {6, 13, {1, 1, 1, 15, 21, 21}}, /* 15 */
    {6, 16, {1, 3, 1, 13, 27, 49}}, /* 16 */
};

int pneu_sobol_init(pneu_sobol *s, int dim) {
  if (dim < 1 || dim > PNEU_SOBOL_MAX_DIM) return -1;
  s->dim = dim;
  for (int k = 0; k < 32; ++k) s->v[0][k] = 1u << (31 - k);
  for (int j = 1; j < dim; ++j) {
    const int deg = joe_kuo[j - 1].s;
    const unsigned a = joe_kuo[j - 1].a;
    uint32_t m[32];
    for (int k = 0; k < deg; ++k) m[k] = joe_kuo[j - 1].m[k];
    for (int k = deg; k < 32; ++k) {
      uint32_t v = m[k - deg] ^ (m[k - deg] << deg);
      for (int i = 1; i < deg; ++i)
        if ((a >> (deg - 1 - i)) & 1u) v ^= m[k - i] << i;
      m[k] = v;
    }
    for (int k = 0; k < 32; ++k) s->v[j][k] = m[k] << (31 - k);
  }
  return 0;
}

void pneu_sobol_point(const pneu_sobol *s, uint32_t index, const uint32_t *shift, double *u) {
  const uint32_t gray = index ^ (index >> 1);
  for (int j = 0; j < s->dim; ++j) {
    uint32_t x = shift ? shift[j] : 0u;
    for (int k = 0; k < 32; ++k)
      if ((gray >> k) & 1u) x ^= s->v[j][k];
    u[j] = (double)x * 0x1.0p-32;
  }
}
