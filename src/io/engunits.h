/* Private: the engineering unit set of trace columns (src/io/engunits.c), shared by the CSV
 * writer and reader. */
#ifndef PNEU_IO_ENGUNITS_H
#define PNEU_IO_ENGUNITS_H

#include <stddef.h>

/* The name of SI column `si` in the engineering set (eng, size bytes) and its conversion
 * eng = si·scale + offset, or for a gauge pressure eng = (si - p_atm)·scale (*gauge = 1); 0 if
 * the column is shown in SI there too (time, speeds, forces, stage). */
int pneu_eng_column(const char *si, int gauge, char *eng, size_t size, double *scale,
                    double *offset, int *is_gauge);

/* The inverse: the SI name of engineering column `eng` and the same conversion; 0 if eng is no
 * engineering name. */
int pneu_eng_column_si(const char *eng, char *si, size_t size, double *scale, double *offset,
                       int *is_gauge);

/* The column an engineering-gauge CSV carries for its reference: p_atm [bar], every row. */
#define PNEU_ENG_PATM_COLUMN "p_atm_bar"

#endif
