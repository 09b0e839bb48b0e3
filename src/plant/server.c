/*
 * The plant's Modbus TCP server (pneudrive/plant.h).
 *
 * Sockets and framing are our own: non-blocking sockets, poll(2), one fixed 260-byte buffer per
 * client, a frame handed on only once complete (its MBAP length says how long it is), so a slow,
 * silent or half-sent client never blocks the loop (libmodbus's modbus_receive would wait for
 * the rest of a frame). Every complete frame in a buffer is answered, in order, at most
 * FRAMES_PER_TURN per poll; while one waits the next poll does not (pipelined requests are
 * never left waiting for more bytes). Each complete request is checked here (unit id, function,
 * PDU length, quantity, byte count, address range, written values) and answered with libmodbus's
 * modbus_reply (valid) or an exception built here (send_exception), so libmodbus never meets a
 * request it would flush the socket for.
 *
 * Connections. A connection that sent no complete request for the idle timeout is closed; when
 * all PNEU_PLANT_MAX_CLIENTS slots are taken, a new connection replaces the oldest one that
 * never sent a whole request, else the one whose last request is oldest (victim), at most
 * ACCEPTS_PER_TURN per poll: idle or half-sent sockets cannot lock out a client that sends
 * whole requests.
 *
 * Time. Real time: step k starts at the absolute deadline t0 + k·dt of CLOCK_MONOTONIC
 * (clock_nanosleep TIMER_ABSTIME after serving the network until shortly before it); the
 * commands are sampled from the coils, the drive is advanced by one step, the outputs are
 * published; a step that ends after the next deadline is an overrun (counted and shown in a
 * register); the loop then catches up without sleeping. Lockstep: the loop serves the network
 * only; a write to step_count runs that many steps (commands sampled before each) before the
 * write is answered, all of them even if stop is set meanwhile.
 *
 * Statistics of step cost and lateness are fixed-size histograms of 1 µs bins (p99 from them),
 * so memory stays what create allocated however long the plant runs.
 */
#define _GNU_SOURCE /* ppoll */
#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <modbus/modbus.h>

#include "plant/plant_internal.h"

#define FRAME_MAX 260 /* MODBUS_TCP_MAX_ADU_LENGTH */
#define FRAMES_PER_TURN 8 /* per client per poll: a busy client cannot starve the steps; the
                             rest of its buffer is served at the next poll, which then does not
                             wait */
#define ACCEPTS_PER_TURN 4 /* per poll: a burst of new connections cannot push out one accepted
                              in the same burst before its first request has been read */
#define HIST_BINS 20000   /* 1 µs bins up to 20 ms; beyond: the last bin (max kept exactly) */
#define SERVE_MARGIN_NS 100000L /* stop serving 100 µs before a deadline, then sleep to it */

typedef struct client {
  int fd; /* -1: free */
  size_t len;
  double last;   /* [s] CLOCK_MONOTONIC of its last complete request (or of its accept) */
  long answered; /* requests answered: 0 for a connection that never sent a whole one */
  uint8_t buf[FRAME_MAX];
} client;

typedef struct hist {
  long n;
  double sum, max;
  unsigned count[HIST_BINS];
} hist;

struct pneu_plant {
  pneu_stepper *sp;
  pneu_plant_options opt;
  plant_map map;
  modbus_t *ctx;
  modbus_mapping_t *mb;
  int lfd, port;
  client cl[PNEU_PLANT_MAX_CLIENTS];
  struct pollfd pfd[PNEU_PLANT_MAX_CLIENTS + 1];
  long steps; /* since start or reset */
  int status;
  int reset_pending;
  const volatile sig_atomic_t *stop;
  pneu_plant_stats st;
  hist cost, late;
};

/* ---- small helpers ------------------------------------------------------------------------- */

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void hist_add(hist *h, double v) {
  if (v < 0) v = 0;
  long b = (long)(v * 1e6);
  if (b >= HIST_BINS) b = HIST_BINS - 1;
  h->count[b]++;
  h->n++;
  h->sum += v;
  if (v > h->max) h->max = v;
}

static double hist_quantile(const hist *h, double q) {
  if (h->n == 0) return 0.0;
  const long want = (long)ceil(q * (double)h->n);
  long acc = 0;
  for (long b = 0; b < HIST_BINS; ++b) {
    acc += h->count[b];
    if (acc >= want) return b == HIST_BINS - 1 ? h->max : (double)(b + 1) * 1e-6;
  }
  return h->max;
}

const char *pneu_plant_table_name(pneu_plant_table t) {
  static const char *n[] = {"coil", "discrete input", "holding register", "input register"};
  return t >= 0 && t <= 3 ? n[t] : "?";
}

const char *pneu_plant_type_name(pneu_plant_type t) {
  static const char *n[] = {"bit", "uint16", "int16", "uint32", "int32"};
  return t >= 0 && t <= 4 ? n[t] : "?";
}

void pneu_plant_default_options(pneu_plant_options *o) {
  *o = (pneu_plant_options){.step = 1e-3, .lockstep = 0, .unit_id = 1, .idle_timeout = 5.0};
}

int pneu_plant_map_count(const pneu_plant *pl) { return pl->map.n; }

pneu_status pneu_plant_map_entry(const pneu_plant *pl, int i, pneu_plant_entry *out) {
  if (i < 0 || i >= pl->map.n) return PNEU_EINVAL;
  *out = pl->map.entry[i].e;
  return PNEU_OK;
}

const pneu_stepper *pneu_plant_stepper(const pneu_plant *pl) { return pl->sp; }

int pneu_plant_port(const pneu_plant *pl) { return pl->port; }

void pneu_plant_get_stats(const pneu_plant *pl, pneu_plant_stats *out) {
  *out = pl->st;
  out->steps = pl->cost.n;
  out->cost_mean = pl->cost.n ? pl->cost.sum / (double)pl->cost.n : 0.0;
  out->cost_p99 = hist_quantile(&pl->cost, 0.99);
  out->cost_max = pl->cost.max;
  out->late_p99 = hist_quantile(&pl->late, 0.99);
  out->late_max = pl->late.max;
  if (pl->opt.lockstep) out->steps = pl->st.steps;
}

/* ---- create / destroy ---------------------------------------------------------------------- */

pneu_status pneu_plant_create(pneu_plant **out, const pneu_params *p, const pneu_plant_options *o,
                              pneu_error *err) {
  *out = NULL;
  if (!(o->step >= 1e-6 && o->step <= 1.0))
    return pneu_error_set(err, PNEU_ERANGE, "step: %g s is out of range [1e-06, 1] s", o->step);
  if (o->unit_id < 1 || o->unit_id > 255)
    return pneu_error_set(err, PNEU_ERANGE, "unit id: %d is out of range [1, 255]", o->unit_id);
  if (!(o->idle_timeout >= 0 && o->idle_timeout <= 86400))
    return pneu_error_set(err, PNEU_ERANGE, "idle timeout: %g s is out of range [0, 86400] s",
                          o->idle_timeout);
  pneu_plant *pl = calloc(1, sizeof *pl);
  if (!pl) return pneu_error_set(err, PNEU_ENOMEM, "out of memory");
  pl->opt = *o;
  pl->lfd = -1;
  for (int i = 0; i < PNEU_PLANT_MAX_CLIENTS; ++i) pl->cl[i].fd = -1;
  pneu_status st = pneu_stepper_create(&pl->sp, p, err);
  if (st) {
    free(pl);
    return st;
  }
  pneu_plant_map_build(pl->sp, &pl->map);
  const int *sz = pl->map.size;
  pl->mb = modbus_mapping_new(sz[PNEU_PLANT_COIL], sz[PNEU_PLANT_DISCRETE_INPUT],
                              sz[PNEU_PLANT_HOLDING], sz[PNEU_PLANT_INPUT_REGISTER]);
  /* a protocol context only: it never connects; replies go to the socket set per request */
  pl->ctx = modbus_new_tcp("127.0.0.1", 0);
  if (!pl->mb || !pl->ctx) {
    pneu_plant_destroy(pl);
    return pneu_error_set(err, PNEU_ENOMEM, "out of memory (Modbus mapping)");
  }
  /* libmodbus sleeps for the response timeout before flushing after some exceptions; every
   * request it sees is checked here first, and the timeout is the least it takes anyway */
  (void)modbus_set_response_timeout(pl->ctx, 0, 1);
  *out = pl;
  return PNEU_OK;
}

static void close_client(client *c) {
  if (c->fd >= 0) close(c->fd);
  c->fd = -1;
  c->len = 0;
}

void pneu_plant_destroy(pneu_plant *pl) {
  if (!pl) return;
  for (int i = 0; i < PNEU_PLANT_MAX_CLIENTS; ++i) close_client(&pl->cl[i]);
  if (pl->lfd >= 0) close(pl->lfd);
  if (pl->ctx) modbus_free(pl->ctx);
  if (pl->mb) modbus_mapping_free(pl->mb);
  pneu_stepper_destroy(pl->sp);
  free(pl);
}

pneu_status pneu_plant_listen(pneu_plant *pl, const char *addr, int port, pneu_error *err) {
  struct sockaddr_in sa;
  memset(&sa, 0, sizeof sa);
  sa.sin_family = AF_INET;
  sa.sin_port = htons((uint16_t)port);
  if (port < 0 || port > 65535 || inet_pton(AF_INET, addr, &sa.sin_addr) != 1)
    return pneu_error_set(err, PNEU_EINVAL, "listen: %s:%d is not an IPv4 address and port",
                          addr, port);
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return pneu_error_set(err, PNEU_EIO, "listen: socket: %s", strerror(errno));
  const int one = 1;
  (void)setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  socklen_t len = sizeof sa;
  if (bind(fd, (struct sockaddr *)&sa, sizeof sa) != 0 || listen(fd, 64) != 0 ||
      getsockname(fd, (struct sockaddr *)&sa, &len) != 0) {
    const int e = errno;
    close(fd);
    return pneu_error_set(err, PNEU_EIO, "listen on %s:%d: %s", addr, port, strerror(e));
  }
  if (pl->lfd >= 0) close(pl->lfd);
  pl->lfd = fd;
  pl->port = ntohs(sa.sin_port);
  return PNEU_OK;
}

/* ---- the drive: sampling, stepping, publishing ---------------------------------------------- */

static void put_reg(uint16_t *tab, const pneu_plant_entry *e, double si) {
  double v = nearbyint(si * e->scale);
  if (!isfinite(v)) v = 0;
  switch (e->type) {
    case PNEU_PLANT_U16: tab[e->address] = (uint16_t)fmin(fmax(v, 0), 65535); break;
    case PNEU_PLANT_S16:
      tab[e->address] = (uint16_t)(int16_t)fmin(fmax(v, -32768), 32767);
      break;
    case PNEU_PLANT_U32: {
      const uint32_t u = (uint32_t)fmod(fmax(v, 0), 4294967296.0); /* time wraps */
      tab[e->address] = (uint16_t)(u >> 16);
      tab[e->address + 1] = (uint16_t)(u & 0xFFFF);
      break;
    }
    case PNEU_PLANT_S32: {
      const int32_t s = (int32_t)fmin(fmax(v, -2147483648.0), 2147483647.0);
      const uint32_t u = (uint32_t)s;
      tab[e->address] = (uint16_t)(u >> 16);
      tab[e->address + 1] = (uint16_t)(u & 0xFFFF);
      break;
    }
    default: break;
  }
}

static void publish(pneu_plant *pl, const pneu_step_outputs *o) {
  for (int i = 0; i < pl->map.n; ++i) {
    const plant_entry *pe = &pl->map.entry[i];
    const pneu_plant_entry *e = &pe->e;
    double v = 0;
    switch (pe->q) {
      case Q_BRAKE: pl->mb->tab_input_bits[e->address] = (uint8_t)o->brake_engaged; continue;
      case Q_REST: pl->mb->tab_input_bits[e->address] = (uint8_t)o->at_rest; continue;
      case Q_STOP_LO: pl->mb->tab_input_bits[e->address] = o->at_end_stop < 0; continue;
      case Q_STOP_HI: pl->mb->tab_input_bits[e->address] = o->at_end_stop > 0; continue;
      case Q_FAULT: pl->mb->tab_input_bits[e->address] = pl->status != 0; continue;
      case Q_TIME: v = o->t; break;
      case Q_X: v = o->x; break;
      case Q_V: v = o->v; break;
      case Q_DD_SLOW: v = o->dd_slow; break;
      case Q_DD_BRAKE: v = o->dd_brake; break;
      case Q_STEPS: v = (double)pl->steps; break;
      case Q_OVERRUNS: v = (double)pl->st.overruns; break;
      case Q_EVENTS: v = (double)o->events; break;
      case Q_STATUS: v = pl->status; break;
      case Q_SPOOL: v = o->spool; break;
      case Q_PRESSURE: v = pneu_stepper_pressure(pl->sp, pe->index); break;
      case Q_FLOW: v = pneu_stepper_flow(pl->sp, pe->index); break;
      default: continue; /* coils and holding registers are the client's */
    }
    put_reg(pl->mb->tab_input_registers, e, v);
  }
}

static void publish_now(pneu_plant *pl) {
  pneu_step_outputs o;
  pneu_stepper_outputs(pl->sp, &o);
  publish(pl, &o);
}

static void do_reset(pneu_plant *pl) {
  pneu_error err;
  pl->status = pneu_stepper_reset(pl->sp, &err) ? PLANT_STATUS_SOLVER_FAILED : PLANT_STATUS_OK;
  pl->steps = 0;
  pl->reset_pending = 0;
  publish_now(pl);
}

/* One step: the coils sampled into the commands, the drive advanced by dt, the outputs
 * published, the callback told. */
static void step_once(pneu_plant *pl, double lateness, double t_wake) {
  double cmd[PNEU_STEP_MAX_COMMANDS], pr[PNEU_STEP_MAX_PRESSURES];
  const int nc = pneu_stepper_command_count(pl->sp);
  pneu_error err;
  if (pl->reset_pending) do_reset(pl);
  for (int i = 0; i < pl->map.n; ++i) {
    const plant_entry *pe = &pl->map.entry[i];
    if (pe->q != Q_COMMAND) continue;
    if (pe->e.table == PNEU_PLANT_COIL)
      cmd[pe->index] = pl->mb->tab_bits[pe->e.address] ? 1.0 : 0.0;
    else /* a signed spool position; writes beyond ±1 were refused */
      cmd[pe->index] = (double)(int16_t)pl->mb->tab_registers[pe->e.address] / pe->e.scale;
    (void)pneu_stepper_set_command(pl->sp, pe->index, cmd[pe->index], &err);
  }
  if (pl->status == PLANT_STATUS_OK) {
    /* the time of step n as n·dt, not a running sum: no drift over long runs */
    const double t = (double)(pl->steps + 1) * pl->opt.step;
    if (pneu_stepper_advance(pl->sp, t, &err) == PNEU_OK)
      ++pl->steps;
    else
      pl->status = PLANT_STATUS_SOLVER_FAILED;
  }
  pneu_step_outputs o;
  pneu_stepper_outputs(pl->sp, &o);
  publish(pl, &o);
  if (pl->opt.on_step) {
    const int np = pneu_stepper_pressure_count(pl->sp);
    for (int i = 0; i < np; ++i) pr[i] = pneu_stepper_pressure(pl->sp, i);
    pl->opt.on_step(pl->opt.user, &o, cmd, nc, pr, np, lateness,
                    t_wake > 0 ? now_s() - t_wake : 0.0);
  }
  if (pl->opt.lockstep) ++pl->st.steps;
}

/* ---- requests ------------------------------------------------------------------------------- */

static uint16_t be16(const uint8_t *b) { return (uint16_t)(b[0] << 8 | b[1]); }

/* The exception a request deserves (0: valid). pdu[0] is the function, n the PDU length. */
static int check_request(const pneu_plant *pl, const uint8_t *pdu, size_t n) {
  const int fc = pdu[0];
  const int *sz = pl->map.size;
  int table, max_q;
  switch (fc) {
    case 1: table = PNEU_PLANT_COIL; max_q = 2000; break;
    case 2: table = PNEU_PLANT_DISCRETE_INPUT; max_q = 2000; break;
    case 3: table = PNEU_PLANT_HOLDING; max_q = 125; break;
    case 4: table = PNEU_PLANT_INPUT_REGISTER; max_q = 125; break;
    case 5: table = PNEU_PLANT_COIL; max_q = 1; break;
    case 6: table = PNEU_PLANT_HOLDING; max_q = 1; break;
    case 15: table = PNEU_PLANT_COIL; max_q = 1968; break;
    case 16: table = PNEU_PLANT_HOLDING; max_q = 123; break;
    default: return MODBUS_EXCEPTION_ILLEGAL_FUNCTION;
  }
  if (n < 5) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  const int addr = be16(pdu + 1);
  int q = be16(pdu + 3);
  if (fc == 5 || fc == 6) {
    if (n != 5) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    if (fc == 5 && q != 0 && q != 0xFF00) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    q = 1;
  } else if (fc == 15 || fc == 16) {
    if (n < 6) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    const size_t bytes = fc == 15 ? (size_t)(q + 7) / 8 : (size_t)q * 2;
    if (q < 1 || q > max_q || pdu[5] != bytes || n != 6 + bytes)
      return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  } else if (n != 5 || q < 1 || q > max_q) {
    return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  }
  if (addr + q > sz[table]) return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
  return 0;
}

static const plant_entry *holding(const pneu_plant *pl, plant_quantity q) {
  for (int i = 0; i < pl->map.n; ++i)
    if (pl->map.entry[i].q == q) return &pl->map.entry[i];
  return NULL;
}

/* The value a valid write request puts into holding register `reg`, or -1 if it does not. */
static long written_value(const uint8_t *pdu, int reg) {
  const int fc = pdu[0], addr = be16(pdu + 1);
  if (fc == 6) return addr == reg ? be16(pdu + 3) : -1;
  if (fc == 16) {
    const int q = be16(pdu + 3);
    return reg >= addr && reg < addr + q ? be16(pdu + 6 + 2 * (reg - addr)) : -1;
  }
  return -1;
}

/* The exception response to request req (an MBAP frame), built here: the function byte is the
 * request's with its most significant bit set (Modbus Application Protocol V1.1b3, section 7),
 * so a request whose function code is already 128..255 (reserved for exception responses,
 * section 4.1) gets that same byte back, never a wrapped one (libmodbus's function + 0x80 would
 * answer 0x81 with 0x01, a read-coils reply). */
static int send_exception(const client *c, const uint8_t *req, int code) {
  const uint8_t rsp[9] = {req[0], req[1], 0, 0, 0, 3, req[6], (uint8_t)(req[7] | 0x80),
                          (uint8_t)code};
  return send(c->fd, rsp, sizeof rsp, MSG_NOSIGNAL | MSG_DONTWAIT) == (ssize_t)sizeof rsp ? 0
                                                                                         : -1;
}

/* The exception a valid-looking request still deserves for what it writes (0: none): a
 * step_count of 0 or any in real time, a reset other than 0/1, a spool beyond ±1. */
static int check_writes(const pneu_plant *pl, const uint8_t *pdu, long steps, long reset) {
  if (steps == 0) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE; /* the map: 1..65535 */
  if (steps > 0 && !pl->opt.lockstep)
    return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE; /* real time: time is the clock's */
  if (reset > 1) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  for (int i = 0; i < pl->map.n; ++i) { /* spool positions within ±1 */
    const plant_entry *pe = &pl->map.entry[i];
    if (pe->q != Q_COMMAND || pe->e.table != PNEU_PLANT_HOLDING) continue;
    const long w = written_value(pdu, pe->e.address);
    if (w >= 0 && fabs((double)(int16_t)w) > pe->e.scale) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  }
  return 0;
}

/* Answer one complete frame of client c; returns -1 if the client must be closed. A step_count
 * write runs all its steps before the reply, a stop request notwithstanding: an acknowledged
 * write has taken every step it asked for (at most 65535). */
static int handle_frame(pneu_plant *pl, client *c, const uint8_t *req, size_t len) {
  const uint8_t *pdu = req + 7;
  const size_t n = len - 7;
  const int unit = req[6];
  int exc = 0;
  if (unit != pl->opt.unit_id && unit != 0xFF)
    exc = MODBUS_EXCEPTION_GATEWAY_TARGET;
  else
    exc = check_request(pl, pdu, n);
  long steps = -1, reset = -1;
  const plant_entry *sc = holding(pl, Q_STEP_COUNT), *rs = holding(pl, Q_RESET);
  if (!exc) {
    steps = sc ? written_value(pdu, sc->e.address) : -1;
    reset = rs ? written_value(pdu, rs->e.address) : -1;
    exc = check_writes(pl, pdu, steps, reset);
  }
  ++pl->st.requests;
  int rc;
  if (exc) {
    ++pl->st.exceptions;
    rc = send_exception(c, req, exc);
  } else {
    if (modbus_set_socket(pl->ctx, c->fd) != 0) return -1;
    /* a full frame in a fixed buffer: libmodbus reads the request within FRAME_MAX bytes */
    uint8_t frame[FRAME_MAX];
    memset(frame, 0, sizeof frame);
    memcpy(frame, req, len);
    if (reset == 1) do_reset(pl);
    for (long k = 0; k < steps; ++k) step_once(pl, 0.0, 0.0);
    rc = modbus_reply(pl->ctx, frame, (int)len, pl->mb);
    /* the holding registers read back 0 once acted on */
    if (sc) pl->mb->tab_registers[sc->e.address] = 0;
    if (rs) pl->mb->tab_registers[rs->e.address] = 0;
  }
  c->answered++;
  c->last = now_s();
  return rc < 0 ? -1 : 0;
}

/* What the buffer of c starts with: 1 a complete frame (or a header that cannot be resynchronised,
 * which closes it), 0 nothing to answer yet. */
static int frame_ready(const client *c) {
  if (c->len < 7) return 0;
  const unsigned proto = be16(c->buf + 2), mlen = be16(c->buf + 4);
  return proto != 0 || mlen < 2 || mlen > 254 || c->len >= 6 + (size_t)mlen;
}

/* Read what client c sent and answer its complete frames, in order, FRAMES_PER_TURN at most
 * (frame_ready says whether more wait); returns -1 to close it. No frame is started once stop
 * is set: the requests left are not answered (the plant is ending). */
static int serve_client(pneu_plant *pl, client *c) {
  for (;;) {
    if (c->len == sizeof c->buf) break;
    const ssize_t r = recv(c->fd, c->buf + c->len, sizeof c->buf - c->len, 0);
    if (r == 0) return -1; /* the client closed, maybe mid-frame: nothing to answer */
    if (r < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      return -1;
    }
    c->len += (size_t)r;
  }
  for (int k = 0; k < FRAMES_PER_TURN && frame_ready(c) && !*pl->stop; ++k) {
    const unsigned proto = be16(c->buf + 2), mlen = be16(c->buf + 4);
    if (proto != 0 || mlen < 2 || mlen > 254) { /* the stream cannot be resynchronised */
      ++pl->st.dropped;
      return -1;
    }
    const size_t total = 6 + (size_t)mlen;
    if (handle_frame(pl, c, c->buf, total) < 0) {
      ++pl->st.dropped;
      return -1;
    }
    memmove(c->buf, c->buf + total, c->len - total);
    c->len -= total;
  }
  return 0;
}

/* The connection to close for a new one when the table is full: one that never sent a whole
 * request (idle, half a frame), the oldest first; else the one whose last request is oldest. A
 * client that sends whole requests goes only when every other one does too. */
static int victim(const pneu_plant *pl) {
  int v = 0;
  for (int i = 1; i < PNEU_PLANT_MAX_CLIENTS; ++i) {
    const client *a = &pl->cl[i], *b = &pl->cl[v];
    if ((a->answered == 0) != (b->answered == 0) ? a->answered == 0 : a->last < b->last) v = i;
  }
  return v;
}

static void accept_clients(pneu_plant *pl) {
  for (int k = 0; k < ACCEPTS_PER_TURN; ++k) {
    const int fd = accept4(pl->lfd, NULL, NULL, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return; /* EAGAIN, or a connection that went away: nothing to do */
    int slot = -1;
    for (int i = 0; i < PNEU_PLANT_MAX_CLIENTS && slot < 0; ++i)
      if (pl->cl[i].fd < 0) slot = i;
    if (slot < 0) {
      slot = victim(pl);
      close_client(&pl->cl[slot]);
      ++pl->st.evicted;
    }
    const int one = 1;
    (void)setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    pl->cl[slot] = (client){.fd = fd, .last = now_s()};
    ++pl->st.connections;
  }
}

/* Close the connections that sent no complete request for the idle timeout; what one sent
 * meanwhile (while the plant was busy with another's steps) is read and answered first. */
static void close_idle(pneu_plant *pl) {
  if (!(pl->opt.idle_timeout > 0)) return;
  const double oldest = now_s() - pl->opt.idle_timeout;
  for (int i = 0; i < PNEU_PLANT_MAX_CLIENTS; ++i) {
    client *c = &pl->cl[i];
    if (c->fd < 0 || c->last >= oldest) continue;
    if (serve_client(pl, c) < 0) {
      close_client(c);
    } else if (c->last < oldest) {
      close_client(c);
      ++pl->st.idle_closed;
    }
  }
}

/* Wait for the network at most timeout (NULL: until a signal or traffic) and serve it; not at
 * all while a client has a complete frame waiting in its buffer. */
static pneu_status serve_network(pneu_plant *pl, const struct timespec *timeout, pneu_error *err) {
  int n = 0, ready = 0;
  int who[PNEU_PLANT_MAX_CLIENTS + 1];
  pl->pfd[n] = (struct pollfd){.fd = pl->lfd, .events = POLLIN};
  who[n++] = -1;
  for (int i = 0; i < PNEU_PLANT_MAX_CLIENTS; ++i)
    if (pl->cl[i].fd >= 0) {
      pl->pfd[n] = (struct pollfd){.fd = pl->cl[i].fd, .events = POLLIN};
      ready |= frame_ready(&pl->cl[i]);
      who[n++] = i;
    }
  static const struct timespec no_wait = {0, 0};
  const int r = ppoll(pl->pfd, (nfds_t)n, ready ? &no_wait : timeout, NULL);
  if (r < 0) {
    if (errno == EINTR) return PNEU_OK;
    return pneu_error_set(err, PNEU_EIO, "poll: %s", strerror(errno));
  }
  for (int k = 1; k < n; ++k) {
    client *c = &pl->cl[who[k]];
    if (!pl->pfd[k].revents && !frame_ready(c)) continue;
    if (c->fd >= 0 && serve_client(pl, c) < 0) close_client(c);
  }
  close_idle(pl);
  if (pl->pfd[0].revents & POLLIN) accept_clients(pl);
  if (pl->pfd[0].revents & (POLLERR | POLLNVAL))
    return pneu_error_set(err, PNEU_EIO, "the listening socket failed");
  return PNEU_OK;
}

/* ---- the loops ------------------------------------------------------------------------------ */

static struct timespec ts_of(double s) {
  struct timespec ts;
  ts.tv_sec = (time_t)floor(s);
  ts.tv_nsec = (long)((s - floor(s)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ts.tv_sec++;
    ts.tv_nsec -= 1000000000L;
  }
  return ts;
}

static pneu_status serve_lockstep(pneu_plant *pl, pneu_error *err) {
  const struct timespec tick = {0, 100000000L}; /* 100 ms: the stop flag is seen even without
                                                   a signal's EINTR */
  while (!*pl->stop) {
    const pneu_status st = serve_network(pl, &tick, err);
    if (st) return st;
    if (pl->reset_pending) do_reset(pl);
  }
  return PNEU_OK;
}

static pneu_status serve_realtime(pneu_plant *pl, pneu_error *err) {
  const double dt = pl->opt.step;
  struct timespec t0;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  const double start = (double)t0.tv_sec + 1e-9 * (double)t0.tv_nsec;
  for (long k = 1; !*pl->stop; ++k) {
    const double deadline = start + (double)k * dt;
    /* serve the network until shortly before the deadline, then sleep to it exactly */
    for (int first = 1; !*pl->stop; first = 0) {
      const double left = deadline - now_s() - 1e-9 * (double)SERVE_MARGIN_NS;
      if (left <= 0 && !first) break;
      /* behind time: one look at the network without waiting, so clients are never starved */
      const struct timespec to = left > 0 ? ts_of(left) : (struct timespec){0, 0};
      const pneu_status st = serve_network(pl, &to, err);
      if (st) return st;
      if (left <= 0) break;
    }
    if (*pl->stop) break;
    const struct timespec dl = ts_of(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &dl, NULL) == EINTR && !*pl->stop) {
    }
    const double wake = now_s();
    const double late = wake - deadline;
    step_once(pl, late, wake);
    const double end = now_s();
    hist_add(&pl->late, late);
    hist_add(&pl->cost, end - wake);
    if (end > deadline + dt) ++pl->st.overruns;
  }
  return PNEU_OK;
}

pneu_status pneu_plant_serve(pneu_plant *pl, const volatile sig_atomic_t *stop, pneu_error *err) {
  if (pl->lfd < 0) return pneu_error_set(err, PNEU_EINVAL, "serve: not listening");
  pl->stop = stop;
  publish_now(pl);
  return pl->opt.lockstep ? serve_lockstep(pl, err) : serve_realtime(pl, err);
}
