/*
 * abcde: the article's PLC program (Fig. 1, Fig. 5) as a Modbus TCP client of `pneudrive plant`.
 *
 * It knows the drive only through the plant's register map (docs/plant.md): it writes the
 * commands (coils) and reads the position, the pressure sensor ДД and the brake. Its logic is
 * the switching program of the cycle:
 *   A  at t = 0: supply chamber 1, drain chamber 2 through the open throttle, feed the jet sensor
 *   B  program level: x >= x_slow; circuit level: ДД P3 - P4 >= dp_slow: drain throttled
 *   D  program: x >= x_brake; circuit: ДД P4 - p_a >= dp_brake: brake (circuit: with C)
 *   C  program: x >= x_close; circuit: with D: supply and drain closed
 * and it ends when the carriage is at rest with the brake engaged.
 *
 * Lockstep (default): after each step it asks the plant for the next one (a write of 1 to
 * step_count) and reads the outputs; a command it writes acts from the next step boundary, so
 * its switch times are the article's rounded up to the plant's step. Real time (--realtime):
 * it polls the plant as fast as it answers and never writes step_count.
 *
 * Addresses: by default those of examples/paper.json's map (program level) or of
 * examples/paper_circuit.json (--level circuit); with --map FILE (the output of
 * `pneudrive plant CONFIG --map`) every address is looked up by its name, so the program
 * follows a drive whose netlist differs.
 *
 * Output, one line per command and one at the end (times in s, position in m):
 *   A t=0.000000 x=-0.000040
 *   B t=0.376000 x=0.310591
 *   D t=0.578000 x=0.363014
 *   stop t=0.589000 x=0.363366
 * With --cycles N it runs N cycles, resetting the plant (register reset) before each after the
 * first (real time: before every cycle, the plant runs from its start). Exit status: 0 at rest braked (every cycle), 1 not at rest by --t-end or a Modbus
 * error, 2 usage.
 */
#define _POSIX_C_SOURCE 200809L /* nanosleep */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <modbus/modbus.h>

enum { T_COIL, T_DISCRETE, T_HOLDING, T_INPUT };

typedef struct addr_of {
  const char *name;
  int table;
  int address;
} addr_of;

/* The names the program uses; addresses of examples/paper.json (program level). */
static addr_of program_map[] = {
    {"R2.supply", T_COIL, 0},    {"R1.sensor", T_COIL, 1},      {"PLC.feed2", T_COIL, 2},
    {"R2.drain_fast", T_COIL, 3}, {"R2.drain", T_COIL, 4},      {"R3.brake", T_COIL, 5},
    {"brake_engaged", T_DISCRETE, 0}, {"at_rest", T_DISCRETE, 1}, {"step_count", T_HOLDING, 0},
    {"reset", T_HOLDING, 1},      {"time", T_INPUT, 0},         {"x", T_INPUT, 2},
    {"dd_slow", T_INPUT, 6},      {"dd_brake", T_INPUT, 8},     {"status", T_INPUT, 16},
};
/* examples/paper_circuit.json: Р1, Р2 energised, the pilot of Р3 */
static addr_of circuit_map[] = {
    {"R2.supply", T_COIL, 0},     {"R1.sensor", T_COIL, 1},     {"PLC.brake", T_COIL, 2},
    {"brake_engaged", T_DISCRETE, 0}, {"at_rest", T_DISCRETE, 1}, {"step_count", T_HOLDING, 0},
    {"reset", T_HOLDING, 1},      {"time", T_INPUT, 0},         {"x", T_INPUT, 2},
    {"dd_slow", T_INPUT, 6},      {"dd_brake", T_INPUT, 8},     {"status", T_INPUT, 16},
};

static addr_of *map;
static size_t map_n;

static int addr(const char *name) {
  for (size_t i = 0; i < map_n; ++i)
    if (strcmp(map[i].name, name) == 0) return map[i].address;
  return -1;
}

/* Read the addresses from a `pneudrive plant --map` table: "| TABLE | ADDR | TYPE | `NAME` |". */
static int load_map(const char *path) {
  FILE *f = fopen(path, "r");
  if (!f) {
    fprintf(stderr, "abcde: %s: %s\n", path, strerror(errno));
    return -1;
  }
  char line[512];
  for (size_t i = 0; i < map_n; ++i) map[i].address = -1;
  while (fgets(line, sizeof line, f)) {
    char table[32], name[64];
    int a;
    if (sscanf(line, "| %31[a-z ] | %d%*[-0-9] | %*s | `%63[^`]` |", table, &a, name) != 3 &&
        sscanf(line, "| %31[a-z ] | %d | %*s | `%63[^`]` |", table, &a, name) != 3)
      continue;
    for (size_t i = 0; i < map_n; ++i)
      if (strcmp(map[i].name, name) == 0) map[i].address = a;
  }
  fclose(f);
  for (size_t i = 0; i < map_n; ++i)
    if (map[i].address < 0 && strcmp(map[i].name, "PLC.feed2") != 0) {
      fprintf(stderr, "abcde: %s: no register named %s\n", path, map[i].name);
      return -1;
    }
  return 0;
}

typedef struct reading {
  double t, x, dd_slow, dd_brake;
  int brake, rest, status;
} reading;

static int32_t s32(const uint16_t *r) { return (int32_t)((uint32_t)r[0] << 16 | r[1]); }
static uint32_t u32(const uint16_t *r) { return (uint32_t)r[0] << 16 | r[1]; }

static int read_plant(modbus_t *mb, reading *o) {
  uint16_t r[32];
  uint8_t b[2];
  const int lo = addr("time"), hi = addr("status");
  if (lo < 0 || hi < lo || hi - lo >= 32) return -1;
  if (modbus_read_input_registers(mb, lo, hi - lo + 1, r) < 0) return -1;
  if (modbus_read_input_bits(mb, addr("brake_engaged"), 2, b) < 0) return -1;
  o->t = 1e-6 * u32(r + addr("time") - lo);
  o->x = 1e-6 * s32(r + addr("x") - lo);
  o->dd_slow = s32(r + addr("dd_slow") - lo);
  o->dd_brake = s32(r + addr("dd_brake") - lo);
  o->status = r[hi - lo];
  o->brake = b[0];
  o->rest = b[1];
  return 0;
}

static int coil(modbus_t *mb, const char *name, int on) {
  const int a = addr(name);
  if (a < 0) return 0; /* this drive has no such command */
  return modbus_write_bit(mb, a, on) < 0 ? -1 : 0;
}

static void usage(void) {
  fputs("usage: abcde [--host H] [--port P] [--unit-id N] [--map FILE] [--level program|circuit]\n"
        "             [--x-slow M] [--x-brake M] [--x-close M] [--dp-slow PA] [--dp-brake PA]\n"
        "             [--t-end S] [--realtime] [--cycles N]\n",
        stderr);
}

int main(int argc, char **argv) {
  const char *host = "127.0.0.1", *map_file = NULL;
  int port = 1502, unit = 1, circuit = 0, realtime = 0;
  double x_slow = 0.310, x_brake = 0.363, x_close = 0.3677, dp_slow = 1e5, dp_brake = 1e5;
  double t_end = 2.0;
  long cycles = 1;
  for (int i = 1; i < argc; ++i) {
    const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (strcmp(o, "--realtime") == 0) {
      realtime = 1;
      continue;
    }
    if (!v) {
      usage();
      return 2;
    }
    ++i;
    if (strcmp(o, "--host") == 0) host = v;
    else if (strcmp(o, "--port") == 0) port = atoi(v);
    else if (strcmp(o, "--unit-id") == 0) unit = atoi(v);
    else if (strcmp(o, "--map") == 0) map_file = v;
    else if (strcmp(o, "--level") == 0) circuit = strcmp(v, "circuit") == 0;
    else if (strcmp(o, "--x-slow") == 0) x_slow = atof(v);
    else if (strcmp(o, "--x-brake") == 0) x_brake = atof(v);
    else if (strcmp(o, "--x-close") == 0) x_close = atof(v);
    else if (strcmp(o, "--dp-slow") == 0) dp_slow = atof(v);
    else if (strcmp(o, "--dp-brake") == 0) dp_brake = atof(v);
    else if (strcmp(o, "--t-end") == 0) t_end = atof(v);
    else if (strcmp(o, "--cycles") == 0) cycles = atol(v);
    else {
      usage();
      return 2;
    }
  }
  map = circuit ? circuit_map : program_map;
  map_n = circuit ? sizeof circuit_map / sizeof circuit_map[0]
                  : sizeof program_map / sizeof program_map[0];
  if (map_file && load_map(map_file)) return 1;

  modbus_t *mb = modbus_new_tcp(host, port);
  if (!mb || modbus_set_slave(mb, unit) < 0 || modbus_connect(mb) < 0) {
    fprintf(stderr, "abcde: cannot connect to %s:%d: %s\n", host, port, modbus_strerror(errno));
    if (mb) modbus_free(mb);
    return 1;
  }
  modbus_set_response_timeout(mb, 10, 0); /* lockstep: a long request may take a while */
  int rc = 1;
  for (long cyc = 0; cyc < cycles; ++cyc) {
    int b = 0, c = 0, d = 0;
    reading o;
    rc = 1;
    /* A: the commands before the first step (a cycle after the first: from a reset drive) */
    if (coil(mb, "R2.supply", 1) || coil(mb, "R2.drain_fast", 1) || coil(mb, "R2.drain", 1) ||
        coil(mb, "R1.sensor", 1) || coil(mb, "PLC.feed2", 0) ||
        coil(mb, circuit ? "PLC.brake" : "R3.brake", 0))
      goto fail;
    if ((cyc > 0 || realtime) && modbus_write_register(mb, addr("reset"), 1) < 0) goto fail;
    if (read_plant(mb, &o)) goto fail;
    printf("A t=%.6f x=%.6f\n", o.t, o.x);
    for (;;) {
      if (!realtime && modbus_write_register(mb, addr("step_count"), 1) < 0) goto fail;
      if (read_plant(mb, &o)) goto fail;
      if (o.status) {
        fprintf(stderr, "abcde: the plant reports status %d at t = %.6f s\n", o.status, o.t);
        break;
      }
      const double g_slow = circuit ? o.dd_slow - dp_slow : o.x - x_slow;
      const double g_brake = circuit ? o.dd_brake - dp_brake : o.x - x_brake;
      if (!b && g_slow >= 0) { /* B */
        b = 1;
        if (coil(mb, "R2.drain_fast", 0) || coil(mb, "PLC.feed2", 1)) goto fail;
        printf("B t=%.6f x=%.6f\n", o.t, o.x);
      }
      if (!d && g_brake >= 0) { /* D; at the circuit level C with it */
        d = 1;
        if (coil(mb, circuit ? "PLC.brake" : "R3.brake", 1)) goto fail;
        printf("D t=%.6f x=%.6f\n", o.t, o.x);
        if (circuit) {
          c = 1;
          if (coil(mb, "R2.supply", 0)) goto fail;
          printf("C t=%.6f x=%.6f\n", o.t, o.x);
        }
      }
      if (!circuit && !c && o.x >= x_close) { /* C */
        c = 1;
        if (coil(mb, "R2.supply", 0) || coil(mb, "R2.drain", 0) || coil(mb, "R2.drain_fast", 0))
          goto fail;
        printf("C t=%.6f x=%.6f\n", o.t, o.x);
      }
      if (d && o.rest && o.brake) {
        printf("stop t=%.6f x=%.6f\n", o.t, o.x);
        rc = 0;
        break;
      }
      if (o.t >= t_end) {
        fprintf(stderr, "abcde: not at rest by t = %.3f s (x = %.6f m)\n", o.t, o.x);
        break;
      }
      if (realtime) {
        const struct timespec pause = {0, 200000L};
        nanosleep(&pause, NULL);
      }
    }
    if (rc) break;
  }
  modbus_close(mb);
  modbus_free(mb);
  return rc;
fail:
  fprintf(stderr, "abcde: Modbus: %s\n", modbus_strerror(errno));
  modbus_close(mb);
  modbus_free(mb);
  return 1;
}
