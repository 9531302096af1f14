// Self-test of the SocketCAN backend on a real (v)can interface: open, filters, send/receive,
// timestamps, E2E + receiver over the wire, own-message loopback, extended/RTR frames, bursts with
// drop accounting, candump logging, reopen, and failure paths. Statically linked for the vcan VM.
// Usage: can_selftest IFNAME [LOG_DIR] (kUsage below). Prints "N passed, N failed"; exit 1 on any
// failure, 2 on a usage error. Writes only LOG_DIR/can_selftest.log, and only when LOG_DIR is given.
#include <poll.h>
#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "ecodrive_hal/candump.hpp"
#include "ecodrive_hal/receiver.hpp"
#include "ecodrive_hal/tx.hpp"
#include "ecodrive_hal_linux/candump_file.hpp"
#include "ecodrive_hal_linux/key_file.hpp"
#include "ecodrive_hal_linux/socketcan.hpp"

using namespace ecodrive::hal;

namespace {

int g_passed = 0;
int g_failed = 0;

void check(bool ok, const char* what) {
  if (ok) {
    ++g_passed;
    std::printf("PASS %s\n", what);
  } else {
    ++g_failed;
    std::printf("FAIL %s\n", what);
  }
}

// Receive with a deadline (the port itself never blocks; poll() waits for readability).
PortStatus recv_wait(SocketCan& s, CanFrame& f, int timeout_ms) {
  for (int i = 0; i < 4; ++i) {
    const PortStatus st = s.receive(f);
    if (st != PortStatus::kEmpty) return st;
    pollfd p{s.fd(), POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return s.receive(f);
  }
  return PortStatus::kEmpty;
}

SocketCanConfig config(const char* ifname) {
  SocketCanConfig c{};
  std::snprintf(c.ifname, sizeof(c.ifname), "%s", ifname);
  return c;
}

constexpr const char* kUsage =
    "usage: can_selftest IFNAME [LOG_DIR]\n"
    "       can_selftest --help\n"
    "Self-test of the SocketCAN backend on the (v)can interface IFNAME (1 to 15 characters).\n"
    "LOG_DIR: an existing directory for the candump round trip's can_selftest.log; without it\n"
    "that check is skipped and nothing is written.\n"
    "exit status: 0 all checks pass, 1 a check failed, 2 usage error\n";

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "can_selftest: %s\nrun 'can_selftest --help' for the options\n", msg.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string positional[2];
  int n_pos = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (!a.empty() && a[0] == '-') { return usage_error("unknown option '" + a + "'"); }
    if (n_pos == 2) { return usage_error("unexpected argument '" + a + "'"); }
    positional[n_pos++] = a;
  }
  if (n_pos == 0) { return usage_error("no IFNAME given"); }
  if (positional[0].empty() || positional[0].size() >= 16) {
    return usage_error("IFNAME must have 1 to 15 characters, not '" + positional[0] + "'");
  }
  const std::string log_dir = positional[1];
  struct stat dir_st {};
  if (n_pos == 2 && (::stat(log_dir.c_str(), &dir_st) != 0 || !S_ISDIR(dir_st.st_mode))) {
    return usage_error("LOG_DIR '" + log_dir + "' is not an existing directory");
  }
  const char* ifn = positional[0].c_str();

  // 1. Open: a sender (no filters) and a controller-side receiver filtering ego + object list.
  SocketCan tx;
  SocketCan rx;
  check(tx.open(config(ifn)) == PortStatus::kOk, "open sender socket");
  SocketCanConfig rc = config(ifn);
  rc.filters[0] = SocketCanFilter{kEgoStateId, 0x7FF, false};
  rc.filters[1] = SocketCanFilter{kObjectIds[0], 0x7F8, false};  // 0x110..0x117
  rc.num_filters = 2;
  check(rx.open(rc) == PortStatus::kOk, "open receiver socket with filters");
  if (!tx.is_open() || !rx.is_open()) {
    std::printf("errno %d (%s)\n", tx.stats().last_errno, std::strerror(tx.stats().last_errno));
    std::printf("%d passed, %d failed\n", g_passed, g_failed);
    return 1;
  }
  CanFrame f{};
  check(rx.receive(f) == PortStatus::kEmpty, "receive on an idle bus returns kEmpty");

  // 2. E2E-protected frames through the kernel (EgoState: a CAN FD frame with its SecOC trailer,
  // under a random key of this run), validated by the receiver.
  ScopedMac mac;
  std::uint8_t key[kAes128KeyBytes] = {};
  std::random_device rd;
  for (std::uint8_t& b : key) { b = static_cast<std::uint8_t>(rd() & 0xFFU); }
  check(mbedtls_mac_init(mac.mac, key), "CMAC key set up");
  const MacEngine engine = mbedtls_mac_engine(mac.mac);
  Transmitter t = tx_for(kAllNodes, &engine);
  Receiver r{};
  ReceiverConfig cfg{};
  cfg.mac = &engine;
  cfg.expected_mask = 0;  // this test checks frames, not timeouts
  receiver_init(r, cfg, socketcan_now_us());
  EgoState ego{};
  ego.ego_speed_mps = 19.99;
  ego.ego_accel_mps2 = -0.5;
  CanFrame out{};
  tx_encode(t, ego, out);
  check(tx.send(out) == PortStatus::kOk, "send EgoState");
  Heartbeat hb{};
  tx_encode(t, hb, out);
  check(tx.send(out) == PortStatus::kOk, "send Heartbeat (filtered out at the receiver)");
  for (std::size_t s = 0; s < kNumObjectSlots; ++s) {
    Object o{};
    o.obj_quality = 7;
    o.obj_id = static_cast<std::uint8_t>(s + 1);
    o.obj_dist_long_m = 10.0 * static_cast<double>(s + 1);
    tx_encode_object(t, o, s, out);
    tx.send(out);
  }
  int got = 0;
  int accepted = 0;
  bool order_ok = true;
  bool stamps_ok = true;
  std::uint64_t last_t = 0;
  CanFrame logged[16];
  while (got < 16 && recv_wait(rx, f, 200) == PortStatus::kOk) {
    const bool expected_slot = got <= static_cast<int>(kNumObjectSlots);
    const std::uint32_t want =
        got == 0 ? kEgoStateId : (expected_slot ? kObjectIds[got - 1] : 0xFFFFFFFFU);
    order_ok = order_ok && f.id == want;
    stamps_ok = stamps_ok && f.timestamp_us > 0U &&
                f.timestamp_us >= last_t;
    last_t = f.timestamp_us;
    logged[got] = f;
    accepted += rx_accepted(receiver_on_frame(r, f)) ? 1 : 0;
    ++got;
  }
  check(got == 1 + static_cast<int>(kNumObjectSlots), "filters pass ego + 8 objects only");
  check(order_ok, "frames arrive in send order");
  check(stamps_ok, "kernel timestamps present and non-decreasing");
  check(accepted == got && rejected_frames(r.rejects) == 0U, "receiver accepts every frame");
  check(std::fabs(r.inputs.ego.value.ego_speed_mps - 19.99) < 0.006 &&
            std::fabs(r.inputs.objects[7].value.obj_dist_long_m - 80.0) < 0.011,
        "decoded values match what was sent");

  // 3. A corrupted frame on the wire is rejected and counted.
  tx_encode(t, ego, out);
  out.data[4] ^= 0x01U;
  tx.send(out);
  const bool rx_bad = recv_wait(rx, f, 200) == PortStatus::kOk;
  check(rx_bad && receiver_on_frame(r, f) == RxVerdict::kBadCrc && r.rejects.bad_crc == 1U,
        "corrupted frame rejected as bad CRC");

  // 4. The sender does not hear itself by default; a recv_own_msgs socket does.
  check(tx.receive(f) == PortStatus::kEmpty, "sender does not receive its own frames");
  SocketCan own;
  SocketCanConfig oc = config(ifn);
  oc.recv_own_msgs = true;
  check(own.open(oc) == PortStatus::kOk, "open recv_own_msgs socket");
  CanFrame ping{};
  ping.id = 0x7AA;
  ping.dlc = 1;
  ping.data[0] = 0x5A;
  own.send(ping);
  check(recv_wait(own, f, 200) == PortStatus::kOk && f.id == 0x7AA && f.data[0] == 0x5A,
        "recv_own_msgs delivers our own frame");

  // 5. Extended and RTR frames, extended filter.
  SocketCan ext;
  SocketCanConfig ec = config(ifn);
  ec.filters[0] = SocketCanFilter{0x1ABCDEF0U, 0x1FFFFFFFU, true};
  ec.num_filters = 1;
  check(ext.open(ec) == PortStatus::kOk, "open socket with an extended-id filter");
  CanFrame e{};
  e.id = 0x1ABCDEF0U;
  e.flags = kCanFlagExtended;
  e.dlc = 3;
  e.data[0] = 1; e.data[1] = 2; e.data[2] = 3;
  CanFrame std_same{};
  std_same.id = 0x6F0;  // low bits equal, but an 11-bit frame: must not pass
  std_same.dlc = 1;
  tx.send(std_same);
  tx.send(e);
  check(recv_wait(ext, f, 200) == PortStatus::kOk && f.id == e.id &&
            f.flags == kCanFlagExtended && f.dlc == 3 && f.data[2] == 3,
        "extended frame passes the extended filter, standard frame does not");
  // Filters pass data frames only; an unfiltered socket sees RTR frames with their flag.
  while (own.receive(f) == PortStatus::kOk) {
  }
  CanFrame rtr{};
  rtr.id = 0x111;
  rtr.flags = kCanFlagRtr;
  rtr.dlc = 8;
  tx.send(rtr);
  check(recv_wait(own, f, 200) == PortStatus::kOk && f.flags == kCanFlagRtr && f.id == 0x111 &&
            f.dlc == 8,
        "RTR frame received with its flag on an unfiltered socket");
  check(receiver_on_frame(r, f) == RxVerdict::kWrongFormat, "receiver rejects RTR frame");
  check(recv_wait(rx, f, 50) == PortStatus::kEmpty, "id filters do not pass RTR frames");
  CanFrame bad{};
  bad.id = 0x800;
  check(tx.send(bad) == PortStatus::kInvalidFrame, "send refuses a malformed frame");

  // 6. Burst: every frame sent is either received in order or counted as a drop.
  while (rx.receive(f) == PortStatus::kOk) {
  }
  const int burst = 2000;
  int sent = 0;
  int would_block = 0;
  for (int k = 0; k < burst; ++k) {
    CanFrame b{};
    b.id = kEgoStateId;
    b.dlc = 8;
    b.data[1] = static_cast<std::uint8_t>(k & 0xFF);
    b.data[2] = static_cast<std::uint8_t>(k >> 8);
    const PortStatus st = tx.send(b);
    if (st == PortStatus::kOk) ++sent;
    if (st == PortStatus::kWouldBlock) ++would_block;
  }
  int received = 0;
  bool burst_order = true;
  int last = -1;
  while (recv_wait(rx, f, 100) == PortStatus::kOk) {
    const int k = f.data[1] | (f.data[2] << 8);
    burst_order = burst_order && k > last;
    last = k;
    ++received;
  }
  // The kernel reports socket-buffer drops with the next frame queued after them: a marker.
  CanFrame marker{};
  marker.id = kEgoStateId;
  marker.dlc = 8;
  marker.data[1] = 0xFF;
  marker.data[2] = 0xFF;
  tx.send(marker);
  check(recv_wait(rx, f, 200) == PortStatus::kOk && f.data[1] == 0xFF && f.data[2] == 0xFF,
        "marker frame after the burst received");
  std::printf("burst: %d sent, %d would-block, %d received, %llu kernel drops\n", sent,
              would_block, received,
              static_cast<unsigned long long>(rx.stats().rx_kernel_drops));
  check(sent + would_block == burst, "every send is ok or would-block");
  check(burst_order, "burst frames in order");
  check(static_cast<std::uint64_t>(received) + rx.stats().rx_kernel_drops ==
            static_cast<std::uint64_t>(sent),
        "received + kernel drops == sent (no silent loss)");

  // 6b. Batched draining (recvmmsg): a backlog of 500 frames queued while nobody reads is handed
  // out by one drain() in send order, in full batches, with non-decreasing monotonic stamps
  // taken when the kernel queued them (before the drain), and none dropped; a drain bounded to 4
  // batches takes 128 and leaves the rest for the next.
  {
    SocketCanConfig bc = config(ifn);
    bc.filters[0] = SocketCanFilter{0x123, 0x7FF, false};
    bc.num_filters = 1;
    bc.rx_buffer_bytes = 1 << 21;
    SocketCan back;
    check(back.open(bc) == PortStatus::kOk, "open backlog socket with a 2 MB receive buffer");
    struct Seen {
      int n = 0;
      int last = -1;
      bool order = true;
      std::uint64_t last_t = 0;
      bool stamps = true;
      std::uint64_t t_min = 0;
      std::uint64_t t_max = 0;
    };
    auto run_backlog = [&](int count, std::size_t max_batches, Seen& seen, DrainResult& d) {
      const std::uint64_t t_before = socketcan_now_us();
      int queued = 0;
      for (int k = 0; k < count; ++k) {
        CanFrame b{};
        b.id = 0x123;
        b.dlc = 8;
        b.data[1] = static_cast<std::uint8_t>(k & 0xFF);
        b.data[2] = static_cast<std::uint8_t>(k >> 8);
        PortStatus st = tx.send(b);
        for (int retry = 0; retry < 100 && st == PortStatus::kWouldBlock; ++retry) {
          static_cast<void>(::poll(nullptr, 0, 1));  // let the kernel deliver what is queued
          st = tx.send(b);
        }
        if (st == PortStatus::kOk) { ++queued; }
      }
      const std::uint64_t t_sent = socketcan_now_us();
      seen.t_min = t_before;
      seen.t_max = t_sent;
      const FrameSink sink{&seen, [](void* self, const CanFrame& g) {
                             auto& s = *static_cast<Seen*>(self);
                             const int k = g.data[1] | (g.data[2] << 8);
                             s.order = s.order && k == s.last + 1;
                             s.last = k;
                             s.stamps = s.stamps && g.timestamp_us >= s.last_t && g.timestamp_us >= s.t_min &&
                                        g.timestamp_us <= s.t_max;
                             s.last_t = g.timestamp_us;
                             ++s.n;
                           }};
      d = back.drain(sink, max_batches);
      return queued;
    };
    Seen seen;
    DrainResult d{};
    const int queued = run_backlog(500, 64, seen, d);
    std::printf("backlog: %d queued, %zu drained in %zu batches (%zu reads), %llu kernel drops, rcvbuf %d\n", queued,
                d.frames, d.batches, d.reads, static_cast<unsigned long long>(back.stats().rx_kernel_drops),
                back.stats().rx_buffer_bytes);
    check(queued == 500 && d.frames == 500U && seen.n == 500, "drain takes a 500-frame backlog whole");
    check(seen.order, "backlog frames in send order");
    check(seen.stamps, "backlog stamps monotonic, non-decreasing, from before the drain");
    check(d.batches == (500U + kSocketCanBatch - 1U) / kSocketCanBatch && d.reads == d.batches && !d.limited,
          "backlog read in full batches of kSocketCanBatch and one short one, no extra read");
    check(back.stats().rx_kernel_drops == 0U, "no kernel drops with the larger receive buffer");
    Seen part;
    DrainResult d1{};
    run_backlog(500, 4, part, d1);
    const std::size_t first = d1.frames;
    const bool limited = d1.limited;
    DrainResult d2 = back.drain(FrameSink{&part,
                                          [](void* self, const CanFrame& g) {
                                            auto& s = *static_cast<Seen*>(self);
                                            const int k = g.data[1] | (g.data[2] << 8);
                                            s.order = s.order && k == s.last + 1;
                                            s.last = k;
                                            ++s.n;
                                          }},
                                64);
    check(limited && first == 4U * kSocketCanBatch && back.stats().rx_drain_limited == 1U,
          "a drain bounded to 4 batches stops at 128 frames and is counted");
    check(first + d2.frames == 500U && part.order && !d2.limited, "the next drain takes the rest, in order");
  }

  // 7. candump logging of the received frames, read back (only into a LOG_DIR given).
  if (log_dir.empty()) { std::printf("SKIP candump log round trip (no LOG_DIR)\n"); }
  const std::string path = log_dir + "/can_selftest.log";
  CandumpWriter w;
  bool log_ok = !log_dir.empty() && w.open(path.c_str());
  for (int k = 0; k < 1 + static_cast<int>(kNumObjectSlots) && log_ok; ++k) {
    log_ok = w.write(logged[k], ifn) == CandumpStatus::kOk;
  }
  w.close();
  CandumpReader lr;
  int read_back = 0;
  if (log_ok && lr.open(path.c_str())) {
    char name[kCandumpIfnameSize];
    CanFrame g{};
    while (lr.next(g, name) == LogReadStatus::kOk) {
      log_ok = log_ok && g.id == logged[read_back].id &&
               g.timestamp_us == logged[read_back].timestamp_us &&
               std::memcmp(g.data, logged[read_back].data, 8) == 0 && std::strcmp(name, ifn) == 0;
      ++read_back;
    }
  }
  if (!log_dir.empty()) { check(log_ok && read_back == 1 + static_cast<int>(kNumObjectSlots), "candump log round trip"); }

  // 8. Reopen keeps working and is counted.
  check(rx.reopen() == PortStatus::kOk && rx.stats().reopens == 1U, "reopen");
  tx_encode(t, ego, out);
  tx.send(out);
  check(recv_wait(rx, f, 200) == PortStatus::kOk && f.id == kEgoStateId,
        "frames received after reopen (filters restored)");
  check(rx.state() == CanBusState::kErrorActive, "bus state error-active on vcan");

  // 9. Failure paths.
  SocketCan none;
  check(none.open(config("nosuchcan7")) == PortStatus::kIoError &&
            none.stats().last_errno == ENODEV,
        "open of a missing interface fails with ENODEV");
  rx.close();
  check(rx.receive(f) == PortStatus::kClosed && rx.send(out) == PortStatus::kClosed,
        "closed port reports kClosed");

  std::printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
