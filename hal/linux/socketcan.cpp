// SocketCAN backend of CanPort.
#include "ecodrive_hal_linux/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

#include "ecodrive_hal/messages.hpp"

namespace ecodrive::hal {

const char* can_bus_state_name(CanBusState s) {
  switch (s) {
    case CanBusState::kErrorActive: return "error_active";
    case CanBusState::kErrorWarning: return "error_warning";
    case CanBusState::kErrorPassive: return "error_passive";
    case CanBusState::kBusOff: return "bus_off";
  }
  return "unknown";
}

ErrorFrameInfo decode_error_frame(const CanFrame& f) {
  ErrorFrameInfo e{};
  if ((f.flags & kCanFlagError) == 0U) {
    return e;
  }
  const std::uint32_t cls = f.id;
  e.bus_off = (cls & CAN_ERR_BUSOFF) != 0U;
  e.restarted = (cls & CAN_ERR_RESTARTED) != 0U;
  e.tx_timeout = (cls & CAN_ERR_TX_TIMEOUT) != 0U;
  e.lost_arbitration = (cls & CAN_ERR_LOSTARB) != 0U;
  e.protocol = (cls & CAN_ERR_PROT) != 0U;
  e.no_ack = (cls & CAN_ERR_ACK) != 0U;
  e.bus_error = (cls & CAN_ERR_BUSERROR) != 0U;
  if ((cls & CAN_ERR_CRTL) != 0U) {
    const unsigned c = f.data[1];
    e.error_passive = (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0U;
    e.error_warning = (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0U;
    e.rx_overflow = (c & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0U;
    e.back_to_active = (c & CAN_ERR_CRTL_ACTIVE) != 0U;
  }
  if ((cls & CAN_ERR_CNT) != 0U) {
    e.tx_errors = f.data[6];
    e.rx_errors = f.data[7];
  }
  return e;
}

CanBusState next_bus_state(CanBusState s, const ErrorFrameInfo& e) {
  if (e.bus_off) {
    return CanBusState::kBusOff;
  }
  if (e.restarted || e.back_to_active) {
    return CanBusState::kErrorActive;
  }
  if (s == CanBusState::kBusOff) {
    return s;  // only a restart leaves bus-off
  }
  if (e.error_passive) {
    return CanBusState::kErrorPassive;
  }
  if (e.error_warning && s == CanBusState::kErrorActive) {
    return CanBusState::kErrorWarning;
  }
  return s;
}

namespace {

std::uint64_t clock_us(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000U +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000U;
}

}  // namespace

std::uint64_t socketcan_now_us() { return clock_us(CLOCK_MONOTONIC); }

std::uint64_t socketcan_to_monotonic_us(std::uint64_t realtime_us, std::uint64_t realtime_now_us,
                                        std::uint64_t monotonic_now_us, std::uint64_t& previous_us, bool& converted) {
  // Age of the stamp measured on the wall clock right now, applied to the monotonic clock. A wall
  // clock step between the kernel's stamp and this read shows as a negative or implausibly large
  // age: then the read time itself is used (off by at most the drain period).
  constexpr std::uint64_t kMaxAgeUs = 1000000U;
  converted = realtime_us != 0U && realtime_us <= realtime_now_us && realtime_now_us - realtime_us <= kMaxAgeUs &&
              realtime_now_us - realtime_us <= monotonic_now_us;
  std::uint64_t t = converted ? monotonic_now_us - (realtime_now_us - realtime_us) : monotonic_now_us;
  if (t < previous_us) { t = previous_us; }  // frames leave the socket in order: never backwards
  previous_us = t;
  return t;
}

std::uint64_t socketcan_to_monotonic_us(std::uint64_t realtime_us, std::uint64_t& previous_us, bool& converted) {
  const std::uint64_t mono_now = clock_us(CLOCK_MONOTONIC);
  const std::uint64_t rt_now = clock_us(CLOCK_REALTIME);
  return socketcan_to_monotonic_us(realtime_us, rt_now, mono_now, previous_us, converted);
}

bool socketcan_filters_for(std::uint8_t nodes, SocketCanConfig& config) {
  SocketCanFilter filters[kSocketCanMaxFilters] = {};
  std::size_t n = 0;
  for (const MessageSpec& m : kMessages) {
    if ((m.receivers & nodes) == 0U) { continue; }
    if (n == kSocketCanMaxFilters) { return false; }
    filters[n] = SocketCanFilter{m.id, 0x7FFU, false};
    ++n;
  }
  if (n == 0U) { return false; }
  std::copy(filters, filters + n, config.filters);
  config.num_filters = n;
  return true;
}

SocketCan::~SocketCan() { close(); }

PortStatus SocketCan::fail(int err) {
  stats_.last_errno = err;
  ++stats_.io_errors;
  return PortStatus::kIoError;
}

PortStatus SocketCan::open(const SocketCanConfig& config) {
  close();
  config_ = config;
  config_.ifname[sizeof(config_.ifname) - 1U] = '\0';
  if (config_.num_filters > kSocketCanMaxFilters) {
    return fail(EINVAL);
  }
  const int sock = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (sock < 0) {
    return fail(errno);
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, config_.ifname, sizeof(config_.ifname) < IFNAMSIZ ? sizeof(config_.ifname) : IFNAMSIZ);
  ifr.ifr_name[IFNAMSIZ - 1] = '\0';
  if (::ioctl(sock, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    ::close(sock);
    return fail(err);
  }
  // Filters (an empty list means every data frame).
  if (config_.num_filters > 0U) {
    can_filter filters[kSocketCanMaxFilters] = {};
    for (std::size_t i = 0; i < config_.num_filters; ++i) {
      const SocketCanFilter& in = config_.filters[i];
      if (in.extended) {
        filters[i].can_id = (in.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
        filters[i].can_mask = (in.mask & CAN_EFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
      } else {
        filters[i].can_id = in.id & CAN_SFF_MASK;
        filters[i].can_mask = (in.mask & CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
      }
    }
    if (::setsockopt(sock, SOL_CAN_RAW, CAN_RAW_FILTER, filters,
                     static_cast<socklen_t>(sizeof(can_filter) * config_.num_filters)) < 0) {
      const int err = errno;
      ::close(sock);
      return fail(err);
    }
  }
  const can_err_mask_t err_mask = config_.error_frames ? CAN_ERR_MASK : 0U;
  const int own = config_.recv_own_msgs ? 1 : 0;
  const int one = 1;
  if (::setsockopt(sock, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0 ||
      ::setsockopt(sock, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof(own)) < 0 ||
      // CAN FD frames (CANFD_MTU) in both directions: EgoState and ControllerOutput are FD.
      ::setsockopt(sock, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof(one)) < 0 ||
      ::setsockopt(sock, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof(one)) < 0 ||
      ::setsockopt(sock, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof(one)) < 0) {
    const int err = errno;
    ::close(sock);
    return fail(err);
  }
  if (config_.rx_buffer_bytes > 0) {
    // Privileged processes (the VM runs as root) may exceed rmem_max; others get at most it.
    if (::setsockopt(sock, SOL_SOCKET, SO_RCVBUFFORCE, &config_.rx_buffer_bytes, sizeof(int)) < 0 &&
        ::setsockopt(sock, SOL_SOCKET, SO_RCVBUF, &config_.rx_buffer_bytes, sizeof(int)) < 0) {
      const int err = errno;
      ::close(sock);
      return fail(err);
    }
  }
  int granted = 0;
  socklen_t granted_len = sizeof(granted);
  if (::getsockopt(sock, SOL_SOCKET, SO_RCVBUF, &granted, &granted_len) == 0) { stats_.rx_buffer_bytes = granted; }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(sock, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) < 0) {
    const int err = errno;
    ::close(sock);
    return fail(err);
  }
  fd_ = sock;
  state_ = CanBusState::kErrorActive;
  last_drop_count_ = 0;
  return PortStatus::kOk;
}

void SocketCan::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  pending_next_ = 0;  // frames of a closed socket are not handed out after a reopen
  pending_count_ = 0;
}

PortStatus SocketCan::reopen() {
  const SocketCanConfig cfg = config_;
  const PortStatus st = open(cfg);
  if (st == PortStatus::kOk) {
    ++stats_.reopens;
  }
  return st;
}

PortStatus SocketCan::send(const CanFrame& f) {
  if (fd_ < 0) {
    return PortStatus::kClosed;
  }
  if (!can_frame_well_formed(f) || (f.flags & kCanFlagError) != 0U) {
    return PortStatus::kInvalidFrame;
  }
  if (state_ == CanBusState::kBusOff) {
    ++stats_.tx_bus_off;
    return PortStatus::kBusOff;
  }
  // canfd_frame shares can_frame's layout: a classic frame is its first CAN_MTU bytes.
  canfd_frame cf{};
  cf.can_id = f.id;
  if ((f.flags & kCanFlagExtended) != 0U) {
    cf.can_id |= CAN_EFF_FLAG;
  }
  if ((f.flags & kCanFlagRtr) != 0U) {
    cf.can_id |= CAN_RTR_FLAG;
  }
  const bool fd = (f.flags & kCanFlagFd) != 0U;
  cf.len = f.dlc;
  if (fd && (f.flags & kCanFlagBrs) != 0U) { cf.flags = CANFD_BRS; }
  std::memcpy(cf.data, f.data, f.dlc);
  const std::size_t mtu = fd ? CANFD_MTU : CAN_MTU;
  const ssize_t n = ::write(fd_, &cf, mtu);
  if (n == static_cast<ssize_t>(mtu)) {
    ++stats_.tx_frames;
    return PortStatus::kOk;
  }
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    ++stats_.tx_would_block;
    return PortStatus::kWouldBlock;
  }
  if (n < 0 && errno == ENETDOWN) {
    // Interface down or controller stopped (bus-off without auto restart).
    stats_.last_errno = errno;
    ++stats_.tx_bus_off;
    return PortStatus::kBusOff;
  }
  return fail(n < 0 ? errno : EIO);
}

BatchRead SocketCan::read_batch(CanFrame* out, std::size_t capacity) {
  BatchRead r{};
  if (fd_ < 0) {
    r.status = PortStatus::kClosed;
    return r;
  }
  const std::size_t want = (capacity < kSocketCanBatch) ? capacity : kSocketCanBatch;
  if (out == nullptr || want == 0U) {
    r.status = PortStatus::kIoError;
    return r;
  }
  for (std::size_t i = 0; i < want; ++i) {
    iov_[i] = iovec{&slots_[i].frame, sizeof(canfd_frame)};
    msgs_[i] = mmsghdr{};
    msgs_[i].msg_hdr.msg_iov = &iov_[i];
    msgs_[i].msg_hdr.msg_iovlen = 1;
    msgs_[i].msg_hdr.msg_control = slots_[i].control;
    msgs_[i].msg_hdr.msg_controllen = sizeof(slots_[i].control);
  }
  int got = -1;
  for (int attempt = 0; attempt < 4 && got < 0; ++attempt) {  // bounded EINTR retries
    got = ::recvmmsg(fd_, msgs_, static_cast<unsigned>(want), MSG_DONTWAIT, nullptr);
    if (got < 0 && errno != EINTR) { break; }
  }
  ++stats_.rx_reads;
  if (got < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
      r.status = PortStatus::kEmpty;
      return r;
    }
    r.status = fail(errno);
    return r;
  }
  if (got == 0) {
    r.status = PortStatus::kEmpty;
    return r;
  }
  r.status = PortStatus::kOk;
  r.messages = static_cast<std::size_t>(got);
  ++stats_.rx_batches;
  if (r.messages > stats_.rx_max_batch) { stats_.rx_max_batch = r.messages; }
  // One pair of clock reads converts the whole batch (the frames were queued before this call).
  const std::uint64_t mono_now = clock_us(CLOCK_MONOTONIC);
  const std::uint64_t rt_now = clock_us(CLOCK_REALTIME);
  for (std::size_t i = 0; i < r.messages; ++i) {
    msghdr& msg = msgs_[i].msg_hdr;
    const canfd_frame& cf = slots_[i].frame;
    const auto n = static_cast<std::size_t>(msgs_[i].msg_len);
    const bool fd = n == CANFD_MTU;
    if ((!fd && n != CAN_MTU) || cf.len > (fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN) || (fd && !can_fd_length_ok(cf.len))) {
      static_cast<void>(fail(EPROTO));  // a malformed message is counted and skipped, never delivered
      continue;
    }
    std::uint64_t t_us = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
        timeval tv{};
        std::memcpy(&tv, CMSG_DATA(c), sizeof(tv));
        t_us = static_cast<std::uint64_t>(tv.tv_sec) * 1000000U + static_cast<std::uint64_t>(tv.tv_usec);
      } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
        stats_.rx_kernel_drops += static_cast<std::uint32_t>(drops - last_drop_count_);
        last_drop_count_ = drops;
      }
    }
    bool converted = false;
    t_us = socketcan_to_monotonic_us(t_us, rt_now, mono_now, last_rx_us_, converted);
    if (!converted) { ++stats_.rx_stamp_fallbacks; }
    CanFrame f{};
    f.timestamp_us = t_us;
    f.dlc = cf.len;
    std::memcpy(f.data, cf.data, cf.len);
    if (fd) { f.flags = static_cast<std::uint8_t>(kCanFlagFd | (((cf.flags & CANFD_BRS) != 0U) ? kCanFlagBrs : 0U)); }
    if ((cf.can_id & CAN_ERR_FLAG) != 0U) {
      f.flags = kCanFlagError;  // error frames are classic frames
      f.id = cf.can_id & CAN_ERR_MASK;
      ++stats_.rx_error_frames;
      const ErrorFrameInfo e = decode_error_frame(f);
      const CanBusState before = state_;
      state_ = next_bus_state(state_, e);
      if (state_ == CanBusState::kBusOff && before != CanBusState::kBusOff) { ++stats_.bus_off_events; }
      if (state_ == CanBusState::kErrorPassive && before != CanBusState::kErrorPassive) {
        ++stats_.error_passive_events;
      }
      if (e.restarted) { ++stats_.restarts; }
      if (config_.deliver_error_frames) { out[r.frames++] = f; }
      continue;
    }
    if ((cf.can_id & CAN_EFF_FLAG) != 0U) {
      f.flags = static_cast<std::uint8_t>(f.flags | kCanFlagExtended);
      f.id = cf.can_id & CAN_EFF_MASK;
    } else {
      f.id = cf.can_id & CAN_SFF_MASK;
    }
    if ((cf.can_id & CAN_RTR_FLAG) != 0U) { f.flags = static_cast<std::uint8_t>(f.flags | kCanFlagRtr); }
    ++stats_.rx_frames;
    out[r.frames++] = f;
  }
  return r;
}

PortStatus SocketCan::receive(CanFrame& f) {
  if (fd_ < 0) { return PortStatus::kClosed; }
  // Bounded: at most two batches (64 messages) of consumed error frames per call before kEmpty.
  for (int attempt = 0; attempt < 2 && pending_next_ == pending_count_; ++attempt) {
    pending_next_ = 0;
    pending_count_ = 0;
    const BatchRead r = read_batch(pending_, kSocketCanBatch);
    if (r.status != PortStatus::kOk) { return r.status; }
    pending_count_ = r.frames;
  }
  if (pending_next_ == pending_count_) { return PortStatus::kEmpty; }
  f = pending_[pending_next_];
  ++pending_next_;
  return PortStatus::kOk;
}

namespace {
BatchRead socketcan_read_batch(void* self, CanFrame* out, std::size_t capacity) {
  return static_cast<SocketCan*>(self)->read_batch(out, capacity);
}
}  // namespace

DrainResult SocketCan::drain(const FrameSink& sink, std::size_t max_batches) {
  DrainResult d{};
  if (fd_ < 0) {
    d.status = PortStatus::kClosed;
    return d;
  }
  if (sink.on_frame == nullptr) {
    d.status = PortStatus::kIoError;
    return d;
  }
  const std::size_t buffered = pending_count_ - pending_next_;
  for (std::size_t i = pending_next_; i < pending_count_; ++i) { sink.on_frame(sink.self, pending_[i]); }
  pending_next_ = 0;
  pending_count_ = 0;
  const BatchSource src{this, &socketcan_read_batch};
  d = drain_batches(src, sink, pending_, kSocketCanBatch, max_batches);
  d.frames += buffered;
  if (d.limited) { ++stats_.rx_drain_limited; }
  return d;
}

namespace {
PortStatus socketcan_send(void* self, const CanFrame& f) {
  return static_cast<SocketCan*>(self)->send(f);
}
PortStatus socketcan_receive(void* self, CanFrame& f) {
  return static_cast<SocketCan*>(self)->receive(f);
}
}  // namespace

CanPort SocketCan::port() {
  CanPort p{};
  p.self = this;
  p.send = &socketcan_send;
  p.receive = &socketcan_receive;
  return p;
}

}  // namespace ecodrive::hal
