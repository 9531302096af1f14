/* can_echo: self-test of a SocketCAN (v)can interface for the vcan VM runner (tools/vcan_vm).
 * Statically linked so it runs in the busybox initramfs. See docs/vcan_vm.md.
 *
 *   can_echo [--iface IF] [--frames N] [--out FILE]          in-process checks (two raw sockets)
 *   can_echo --serve [--iface IF] [--idle-ms MS] [--out FILE] responder process (echo requests)
 *   can_echo --ping  [--iface IF] [--frames N] [--out FILE]  initiator process (round trip via
 *                                                            the responder)
 * Every mode prints one line per check ("PASS name" / "FAIL name: why"), a round-trip statistics
 * line where it measures one, and the closing line "N passed, M failed"; exit status 0 iff M == 0.
 * --out FILE receives a copy of that report.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

enum { MAX_FRAMES = 100000 };
enum { REQ_ID = 0x321, RSP_ID = 0x322, STOP_ID = 0x323 }; /* --serve/--ping protocol ids */

static int g_passed;
static int g_failed;
static FILE *g_out; /* optional copy of the report (--out) */

/* report: print one report line to stdout and to the --out copy. */
static void report(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  va_list ap2;
  va_copy(ap2, ap);
  vprintf(fmt, ap);
  fputc('\n', stdout);
  fflush(stdout);
  if (g_out != NULL) {
    vfprintf(g_out, fmt, ap2);
    fputc('\n', g_out);
    fflush(g_out);
  }
  va_end(ap2);
  va_end(ap);
}

/* check: count and print one named check; returns ok. */
static int check(int ok, const char *name, const char *why) {
  if (ok) {
    ++g_passed;
    report("PASS %s", name);
  } else {
    ++g_failed;
    report("FAIL %s: %s", name, why);
  }
  return ok;
}

static int64_t now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000LL + (int64_t)ts.tv_nsec;
}

/* open_raw: raw CAN socket bound to iface; -errno on failure. */
static int open_raw(const char *iface) {
  int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) return -errno;
  struct ifreq ifr;
  memset(&ifr, 0, sizeof ifr);
  if (strlen(iface) >= sizeof ifr.ifr_name) {
    close(s);
    return -ENAMETOOLONG;
  }
  strcpy(ifr.ifr_name, iface);
  if (ioctl(s, SIOCGIFINDEX, &ifr) < 0) {
    int e = errno;
    close(s);
    return -e;
  }
  struct sockaddr_can addr;
  memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(s, (struct sockaddr *)&addr, sizeof addr) < 0) {
    int e = errno;
    close(s);
    return -e;
  }
  return s;
}

/* recv_frame: wait up to timeout_ms for one frame; 1 = got one, 0 = timeout, -errno = error. */
static int recv_frame(int s, struct can_frame *f, int timeout_ms) {
  struct pollfd p = {.fd = s, .events = POLLIN, .revents = 0};
  int r = poll(&p, 1, timeout_ms);
  if (r < 0) return -errno;
  if (r == 0) return 0;
  ssize_t n = read(s, f, sizeof *f);
  if (n < 0) return -errno;
  if ((size_t)n != sizeof *f) return -EPROTO;
  return 1;
}

/* send_frame: write one classic frame; 0 or -errno. Retries briefly when the queue is full. */
static int send_frame(int s, const struct can_frame *f) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    ssize_t n = write(s, f, sizeof *f);
    if (n == (ssize_t)sizeof *f) return 0;
    if (n < 0 && errno != ENOBUFS && errno != EAGAIN) return -errno;
    usleep(100);
  }
  return -ENOBUFS;
}

/* make_frame: deterministic test frame number i (id, flags, dlc and payload all vary with i). */
static struct can_frame make_frame(int i, int extended) {
  struct can_frame f;
  memset(&f, 0, sizeof f);
  uint32_t u = (uint32_t)i;
  f.can_id = extended ? (((u * 2654435761u) & CAN_EFF_MASK) | CAN_EFF_FLAG) : ((u * 37u + 1u) & CAN_SFF_MASK);
  f.can_dlc = (uint8_t)(u % 9u);
  for (uint32_t k = 0; k < f.can_dlc; ++k) f.data[k] = (uint8_t)((u >> (k % 4u * 8u)) ^ (k * 0x5Bu));
  return f;
}

static int same_frame(const struct can_frame *a, const struct can_frame *b) {
  return a->can_id == b->can_id && a->can_dlc == b->can_dlc && memcmp(a->data, b->data, a->can_dlc) == 0;
}

static int cmp_i64(const void *a, const void *b) {
  int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
  return (x > y) - (x < y);
}

/* report_rtt: sort the samples and print min/median/p99/max in microseconds. */
static void report_rtt(const char *what, int64_t *ns, int n) {
  if (n <= 0) {
    report("rtt_us %s: no samples", what);
    return;
  }
  qsort(ns, (size_t)n, sizeof ns[0], cmp_i64);
  int p99 = (int)((long)(n - 1) * 99 / 100);
  report("rtt_us %s: n=%d min=%.1f median=%.1f p99=%.1f max=%.1f", what, n, (double)ns[0] / 1e3,
         (double)ns[n / 2] / 1e3, (double)ns[p99] / 1e3, (double)ns[n - 1] / 1e3);
}

/* roundtrip: send n frames on tx, expect each one, unchanged and in order, on rx. */
static void roundtrip(int tx, int rx, int n, int extended, const char *name, int64_t *rtt) {
  char why[160] = "";
  int good = 0;
  for (int i = 0; i < n; ++i) {
    struct can_frame f = make_frame(i, extended), g;
    int64_t t0 = now_ns();
    int e = send_frame(tx, &f);
    if (e < 0) {
      snprintf(why, sizeof why, "frame %d: write: %s", i, strerror(-e));
      break;
    }
    int r = recv_frame(rx, &g, 1000);
    int64_t t1 = now_ns();
    if (r <= 0) {
      snprintf(why, sizeof why, "frame %d: %s", i, r == 0 ? "not received within 1 s" : strerror(-r));
      break;
    }
    if (!same_frame(&f, &g)) {
      snprintf(why, sizeof why, "frame %d: sent id 0x%X dlc %d, got id 0x%X dlc %d", i, f.can_id, f.can_dlc,
               g.can_id, g.can_dlc);
      break;
    }
    rtt[good++] = t1 - t0;
  }
  check(good == n, name, why);
  report_rtt(name, rtt, good);
}

/* selftest: in-process checks with two sockets on one interface. */
static void selftest(const char *iface, int n, int64_t *rtt) {
  int bad = open_raw("nosuchcan9");
  check(bad == -ENODEV, "unknown_interface_is_ENODEV", bad >= 0 ? "opened a missing interface" : strerror(-bad));
  if (bad >= 0) close(bad);

  int tx = open_raw(iface), rx = open_raw(iface);
  char why[160];
  snprintf(why, sizeof why, "%s: %s", iface, strerror(tx < 0 ? -tx : -rx));
  if (!check(tx >= 0 && rx >= 0, "open_two_raw_sockets", why)) return;

  roundtrip(tx, rx, n, 0, "roundtrip_standard_ids", rtt);
  roundtrip(tx, rx, n, 1, "roundtrip_extended_ids", rtt);

  /* Remote frames keep their RTR flag. */
  struct can_frame f = {.can_id = 0x7FF | CAN_RTR_FLAG, .can_dlc = 2}, g;
  int ok = send_frame(tx, &f) == 0 && recv_frame(rx, &g, 1000) == 1 && g.can_id == f.can_id && g.can_dlc == 2;
  check(ok, "remote_frame_keeps_rtr_flag", "RTR frame lost or changed");

  /* The sender does not see its own frames (CAN_RAW_RECV_OWN_MSGS defaults to off). */
  int r = recv_frame(tx, &g, 50);
  check(r == 0, "sender_does_not_receive_own_frames", r == 1 ? "got an own frame" : strerror(-r));

  /* A receive filter passes the matching id only. */
  int fs = open_raw(iface);
  struct can_filter flt = {.can_id = 0x200, .can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
  ok = fs >= 0 && setsockopt(fs, SOL_CAN_RAW, CAN_RAW_FILTER, &flt, sizeof flt) == 0;
  struct can_frame other = {.can_id = 0x201, .can_dlc = 1, .data = {1}};
  struct can_frame match = {.can_id = 0x200, .can_dlc = 1, .data = {2}};
  ok = ok && send_frame(tx, &other) == 0 && send_frame(tx, &match) == 0;
  ok = ok && recv_frame(fs, &g, 1000) == 1 && same_frame(&g, &match) && recv_frame(fs, &g, 50) == 0;
  check(ok, "filter_passes_matching_id_only", "filtered socket saw 0x201 or missed 0x200");
  if (fs >= 0) close(fs);
  while (recv_frame(rx, &g, 0) == 1) {
  } /* drain */
  close(tx);
  close(rx);
}

/* serve: echo every REQ_ID frame back as RSP_ID until STOP_ID or idle_ms without traffic. */
static void serve(const char *iface, int idle_ms) {
  int s = open_raw(iface);
  if (!check(s >= 0, "serve_open", s < 0 ? strerror(-s) : "")) return;
  report("serving on %s", iface);
  long echoed = 0;
  int stopped = 0, err = 0;
  for (;;) { /* ends on STOP_ID, idle timeout or error */
    struct can_frame f;
    int r = recv_frame(s, &f, idle_ms);
    if (r <= 0) {
      err = r;
      break;
    }
    if (f.can_id == STOP_ID) {
      stopped = 1;
      break;
    }
    if (f.can_id != REQ_ID) continue;
    f.can_id = RSP_ID;
    if (send_frame(s, &f) < 0) {
      err = -EIO;
      break;
    }
    ++echoed;
  }
  char why[96];
  snprintf(why, sizeof why, "%s after %ld echoes", err == 0 ? "no stop frame within idle time" : strerror(-err), echoed);
  check(stopped, "serve_until_stop_frame", why);
  report("served %ld frames", echoed);
  close(s);
}

/* ping: n request/response round trips through a --serve process (which may start later). */
static void ping(const char *iface, int n, int64_t *rtt) {
  int s = open_raw(iface);
  if (!check(s >= 0, "ping_open", s < 0 ? strerror(-s) : "")) return;
  struct can_filter flt = {.can_id = RSP_ID, .can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
  setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, &flt, sizeof flt);
  int good = 0, lost = 0, wrong = 0, found = 0;
  /* Wait for the responder: resend sequence 0 every 100 ms for up to 10 s. */
  for (int attempt = 0; attempt < 100 && !found; ++attempt) {
    struct can_frame f = {.can_id = REQ_ID, .can_dlc = 8}, g;
    memset(f.data, 0xFF, 8);
    if (send_frame(s, &f) < 0) break;
    found = recv_frame(s, &g, 100) == 1;
  }
  if (!check(found, "ping_responder_answers", "no reply from a --serve process within 10 s")) {
    close(s);
    return;
  }
  struct can_frame g;
  while (recv_frame(s, &g, 200) == 1) {
  } /* replies to the retries */
  for (int i = 0; i < n; ++i) {
    struct can_frame f = {.can_id = REQ_ID, .can_dlc = 8};
    uint32_t seq = (uint32_t)i;
    memcpy(f.data, &seq, 4);
    memcpy(f.data + 4, &seq, 4);
    f.data[7] ^= 0xA5;
    int64_t t0 = now_ns();
    if (send_frame(s, &f) < 0) {
      ++lost;
      continue;
    }
    int r = recv_frame(s, &g, 1000);
    int64_t t1 = now_ns();
    if (r != 1) {
      ++lost;
      continue;
    }
    if (g.can_dlc != 8 || memcmp(g.data, f.data, 8) != 0) {
      ++wrong;
      continue;
    }
    rtt[good++] = t1 - t0;
  }
  struct can_frame stop = {.can_id = STOP_ID, .can_dlc = 0};
  send_frame(s, &stop);
  char why[96];
  snprintf(why, sizeof why, "%d lost, %d wrong payload of %d", lost, wrong, n);
  check(good == n, "ping_all_round_trips_exact", why);
  report_rtt("two_process_request_response", rtt, good);
  close(s);
}

static int usage(void) {
  fprintf(stderr,
          "usage: can_echo [--serve|--ping] [--iface IF] [--frames N] [--idle-ms MS] [--out FILE]\n");
  return 2;
}

int main(int argc, char **argv) {
  const char *iface = "vcan0", *out = NULL;
  int n = 1000, idle_ms = 20000, mode = 0; /* 0 selftest, 1 serve, 2 ping */
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    int has = i + 1 < argc;
    if (strcmp(a, "--serve") == 0) mode = 1;
    else if (strcmp(a, "--ping") == 0) mode = 2;
    else if (strcmp(a, "--iface") == 0 && has) iface = argv[++i];
    else if (strcmp(a, "--out") == 0 && has) out = argv[++i];
    else if (strcmp(a, "--frames") == 0 && has) n = atoi(argv[++i]);
    else if (strcmp(a, "--idle-ms") == 0 && has) idle_ms = atoi(argv[++i]);
    else return usage();
  }
  if (n < 1 || n > MAX_FRAMES || idle_ms < 1) {
    fprintf(stderr, "can_echo: --frames must be 1..%d and --idle-ms positive\n", MAX_FRAMES);
    return 2;
  }
  if (out != NULL && (g_out = fopen(out, "w")) == NULL) {
    fprintf(stderr, "can_echo: cannot write %s: %s\n", out, strerror(errno));
    return 2;
  }
  static int64_t rtt[MAX_FRAMES];
  if (mode == 0) selftest(iface, n, rtt);
  else if (mode == 1) serve(iface, idle_ms);
  else ping(iface, n, rtt);
  report("%d passed, %d failed", g_passed, g_failed);
  if (g_out != NULL) fclose(g_out);
  return g_failed == 0 && g_passed > 0 ? 0 : 1;
}
