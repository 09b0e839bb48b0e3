/* A step program's logic, see sequence.h. */
#include "control/sequence.h"

#include <stdio.h>
#include <string.h>

double pneu_seq_indicator(const pneu_seq_transition *tr, double ref, double t, double t_enter) {
  if (tr->kind == PNEU_SEQ_AFTER) return t - t_enter - tr->value;
  return tr->above ? ref - tr->value : tr->value - ref;
}

void pneu_seq_enter(const pneu_sequence_def *q, int step, double *stored) {
  for (int k = 0; k < q->nactions; ++k)
    if (q->action[k].step == step && q->action[k].stored)
      stored[q->action[k].output] = q->action[k].value;
}

void pneu_seq_outputs(const pneu_sequence_def *q, int step, const double *stored, double *out) {
  for (int j = 0; j < q->noutputs; ++j) out[j] = stored[j];
  for (int k = 0; k < q->nactions; ++k)
    if (q->action[k].step == step && !q->action[k].stored)
      out[q->action[k].output] = q->action[k].value;
}

int pneu_seq_step_find(const pneu_sequence_def *q, const char *name) {
  for (int i = 0; i < q->nsteps; ++i)
    if (strcmp(q->step[i], name) == 0) return i;
  return -1;
}

int pneu_seq_check(const pneu_sequence_def *q, char *why, size_t n, int *step, int *trans) {
  *step = *trans = -1;
  if (q->nsteps < 1) {
    snprintf(why, n, "a step program needs at least one step (\"steps\": [{\"name\": ...}])");
    return 0;
  }
  int reached[PNEU_SEQ_STEPS] = {0}, queue[PNEU_SEQ_STEPS], head = 0, tail = 0;
  reached[0] = 1;
  queue[tail++] = 0;
  while (head < tail) { /* breadth first from the initial step */
    const int s = queue[head++];
    for (int k = 0; k < q->ntrans; ++k)
      if (q->trans[k].from == s && !reached[q->trans[k].to]) {
        reached[q->trans[k].to] = 1;
        queue[tail++] = q->trans[k].to;
      }
  }
  for (int s = 0; s < q->nsteps; ++s) {
    if (!reached[s]) {
      *step = s;
      snprintf(why, n, "step %s is unreachable: no chain of transitions leads to it from the "
               "initial step %s", q->step[s], q->step[0]);
      return 0;
    }
    int out = 0;
    for (int k = 0; k < q->ntrans; ++k) out |= q->trans[k].from == s;
    if (!out && !q->final[s]) {
      *step = s;
      snprintf(why, n, "step %s has no successor: no transition leaves it (give it one, or mark "
               "it \"final\": true if the program is to end there)", q->step[s]);
      return 0;
    }
  }
  return 1;
}
