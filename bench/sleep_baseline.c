/* The machine's own wake-up lateness: N absolute 1 ms deadlines of CLOCK_MONOTONIC slept to with
 * clock_nanosleep(TIMER_ABSTIME), under SCHED_FIFO PRIORITY (0: the normal scheduler). Prints
 * the lateness p50, p99 and max in µs: the floor under the plant's own lateness (bench/plant_rt.sh).
 * usage: sleep_baseline N PRIORITY */
#define _GNU_SOURCE
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static int cmp(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

int main(int argc, char **argv) {
  const int n = argc > 1 ? atoi(argv[1]) : 5000, prio = argc > 2 ? atoi(argv[2]) : 50;
  if (n < 100) return 2;
  if (prio > 0) {
    struct sched_param sp = {.sched_priority = prio};
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) perror("sleep_baseline: SCHED_FIFO");
  }
  double *late = malloc((size_t)n * sizeof *late);
  if (!late) return 1;
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  for (int k = 0; k < n; ++k) {
    t.tv_nsec += 1000000L;
    if (t.tv_nsec >= 1000000000L) {
      t.tv_nsec -= 1000000000L;
      t.tv_sec++;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL) != 0) {
    }
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    late[k] = 1e6 * (double)(now.tv_sec - t.tv_sec) + 1e-3 * (double)(now.tv_nsec - t.tv_nsec);
  }
  qsort(late, (size_t)n, sizeof *late, cmp);
  printf("baseline clock_nanosleep, %s: lateness p50 %.1f us, p99 %.1f us, max %.1f us (%d deadlines)\n",
         prio > 0 ? "SCHED_FIFO" : "normal scheduler", late[n / 2], late[n * 99 / 100],
         late[n - 1], n);
  free(late);
  return 0;
}
