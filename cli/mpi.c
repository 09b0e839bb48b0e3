/*
 * Runs across MPI ranks (cli.h): `mpirun -n N pneudrive robust|sweep ...` gives each rank a
 * contiguous share of the samples; every rank runs its share on its own threads, the shares
 * are gathered on rank 0 and only rank 0 writes. A sample's cycle does not depend on which
 * process ran it (each sample is a fresh parametrisation of a simulator), so the file is the
 * same byte for byte as a single process's. The points travel as bytes: the ranks run the same
 * build on machines of one architecture (docs/cluster.md).
 *
 * Failures: a rank whose share fails (memory, threads) reports it; every rank learns of it
 * before any data moves (MPI_Allreduce) and the run ends with exit status 1 and no file. A
 * rank that dies takes the job down (MPI_ERRORS_ARE_FATAL, mpirun ends every rank and exits
 * non-zero); the output is written only after the gather, so no partial file is left.
 * PNEU_MPI_TEST_KILL_RANK=K in the environment makes rank K kill itself before the gather
 * (tests/cli/mpi.sh checks that case).
 *
 * Built only with the PNEU_MPI option (CMake, found by FindMPI); MPI starts only when the
 * environment says mpirun launched the process, so a plain run pays nothing.
 */
#define _POSIX_C_SOURCE 200809L /* kill, getpid, clock_gettime */
#include <limits.h>
#include <time.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

#ifdef PNEU_HAVE_MPI
#include <mpi.h>

static int active, world_rank, world_size = 1;

void cli_mpi_init(int *argc, char ***argv) {
  if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMI_SIZE") && !getenv("PMIX_RANK")) return;
  int provided = 0;
  /* the sweep's threads never call MPI: only the main thread does */
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) return;
  active = 1;
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_ARE_FATAL);
  MPI_Comm_rank(MPI_COMM_WORLD, &world_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &world_size);
}

void cli_mpi_finalize(void) {
  if (active) MPI_Finalize();
  active = 0;
}

int cli_mpi_rank(void) { return world_rank; }
int cli_mpi_size(void) { return world_size; }

int cli_mpi_gather(void *items, size_t n, size_t size, int rc) {
  if (world_size <= 1) return rc;
  const char *kill_rank = getenv("PNEU_MPI_TEST_KILL_RANK");
  if (kill_rank && atoi(kill_rank) == world_rank) kill(getpid(), SIGKILL);
  struct { int rc, rank; } mine = {rc, world_rank}, worst;
  MPI_Allreduce(&mine, &worst, 1, MPI_2INT, MPI_MAXLOC, MPI_COMM_WORLD);
  if (worst.rc) {
    if (world_rank == 0 && rc == CLI_OK)
      cli_error("MPI rank %d of %d failed (its message is above); nothing written", worst.rank,
                world_size);
    return worst.rc;
  }
  if (n > (size_t)INT_MAX || size > (size_t)INT_MAX) {
    if (world_rank == 0) cli_error("MPI: %zu items of %zu bytes are too many to gather", n, size);
    return CLI_FAIL;
  }
  MPI_Datatype item;
  MPI_Type_contiguous((int)size, MPI_BYTE, &item);
  MPI_Type_commit(&item);
  int *counts = malloc((size_t)world_size * sizeof *counts);
  int *displs = malloc((size_t)world_size * sizeof *displs);
  int ok = counts && displs, all_ok = 0;
  MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (!all_ok) {
    free(counts);
    free(displs);
    MPI_Type_free(&item);
    if (world_rank == 0) cli_error("MPI: out of memory for the gather");
    return CLI_FAIL;
  }
  size_t first, count;
  for (int r = 0; r < world_size; ++r) {
    const size_t base = n / (size_t)world_size, extra = n % (size_t)world_size;
    first = (size_t)r * base + ((size_t)r < extra ? (size_t)r : extra);
    count = base + ((size_t)r < extra ? 1 : 0);
    counts[r] = (int)count;
    displs[r] = (int)first;
  }
  cli_mpi_share(n, &first, &count);
  char *mine_at = (char *)items + first * size;
  if (world_rank == 0)
    MPI_Gatherv(MPI_IN_PLACE, 0, item, items, counts, displs, item, 0, MPI_COMM_WORLD);
  else
    MPI_Gatherv(mine_at, (int)count, item, NULL, NULL, NULL, item, 0, MPI_COMM_WORLD);
  MPI_Type_free(&item);
  free(counts);
  free(displs);
  return CLI_OK;
}

#else /* one process */

void cli_mpi_init(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
}
void cli_mpi_finalize(void) {}
int cli_mpi_rank(void) { return 0; }
int cli_mpi_size(void) { return 1; }
int cli_mpi_gather(void *items, size_t n, size_t size, int rc) {
  (void)items;
  (void)n;
  (void)size;
  return rc;
}

#endif

void cli_mpi_share(size_t n, size_t *first, size_t *count) {
  const size_t ranks = (size_t)cli_mpi_size(), r = (size_t)cli_mpi_rank();
  const size_t base = n / ranks, extra = n % ranks;
  *first = r * base + (r < extra ? r : extra);
  *count = base + (r < extra ? 1 : 0);
}

int cli_run_shared(const char *what, int quiet, size_t n, pneu_sweep_point *pt,
                   cli_share_fn run, void *user, double *seconds) {
  size_t first, count; /* this rank's share (one process: all) */
  cli_mpi_share(n, &first, &count);
  cli_meter meter;
  cli_meter_start(&meter, what, quiet);
  struct timespec t0, t1;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  pneu_error err;
  int rc = CLI_OK;
  if (run(user, count ? first : n, count, cli_meter_sweep, &meter, pt, &err)) {
    cli_meter_clear(&meter);
    cli_error("%s", err.message);
    rc = CLI_FAIL;
  }
  cli_meter_clear(&meter);
  rc = cli_mpi_gather(pt, n, sizeof *pt, rc);
  clock_gettime(CLOCK_MONOTONIC, &t1);
  *seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
  return rc;
}
