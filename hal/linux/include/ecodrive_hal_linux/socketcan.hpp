#pragma once
// SocketCAN backend of CanPort (Linux only): raw CAN socket, id filters, error frames with
// bus-off / error-passive tracking, kernel drop counting, clean reopen; batched reads (recvmmsg)
// into fixed buffers, drained each cycle within a bound (rx_drain.hpp).

#include <linux/can.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/uio.h>

#include <cstddef>
#include <cstdint>

#include "ecodrive_hal/can_frame.hpp"
#include "ecodrive_hal/can_port.hpp"
#include "ecodrive_hal_linux/rx_drain.hpp"

namespace ecodrive::hal {

/// Receive filter: a data frame passes if (id & mask) == (filter.id & mask) and its format
/// (11/29-bit) matches; RTR frames never pass a filter (only an unfiltered socket sees them).
struct SocketCanFilter {
  std::uint32_t id = 0;      ///< identifier bits to match
  std::uint32_t mask = 0;    ///< bits that must match (0 = all ids)
  bool extended = false;     ///< match 29-bit frames instead of 11-bit ones
};

/// Largest number of receive filters.
constexpr std::size_t kSocketCanMaxFilters = 32;

/// Messages one recvmmsg call takes at most (the fixed receive buffers of a SocketCan).
constexpr std::size_t kSocketCanBatch = 32;
/// Batches one SocketCan::drain takes at most by default: 8 x 32 = 256 messages per call, more
/// than a 500 kbit/s bus carries in a 10 ms cycle (about 110 of the shortest classic frames).
constexpr std::size_t kSocketCanMaxBatches = 8;
/// How to open a SocketCAN port.
struct SocketCanConfig {
  char ifname[16] = {};                              ///< interface, e.g. "vcan0"
  SocketCanFilter filters[kSocketCanMaxFilters] = {};///< receive filters
  std::size_t num_filters = 0;                       ///< 0 = receive every data frame
  bool error_frames = true;          ///< subscribe to controller error frames (state tracking)
  bool deliver_error_frames = false; ///< also hand error frames to receive() (for logging)
  bool recv_own_msgs = false;        ///< receive our own transmissions (CAN_RAW_RECV_OWN_MSGS)
  int rx_buffer_bytes = 0;           ///< socket receive buffer (SO_RCVBUFFORCE, else SO_RCVBUF capped by
                                     ///< rmem_max); 0 = the kernel's default
};

/// Fault-confinement state of the controller as told by error frames.
enum class CanBusState : std::uint8_t { kErrorActive, kErrorWarning, kErrorPassive, kBusOff };

/// Name of a CanBusState.
const char* can_bus_state_name(CanBusState s);

/// What one SocketCAN error frame reports (linux/can/error.h classes).
struct ErrorFrameInfo {
  bool bus_off = false;           ///< CAN_ERR_BUSOFF
  bool error_passive = false;     ///< CAN_ERR_CRTL_{RX,TX}_PASSIVE
  bool error_warning = false;     ///< CAN_ERR_CRTL_{RX,TX}_WARNING
  bool back_to_active = false;    ///< CAN_ERR_CRTL_ACTIVE (kernel >= 4.x)
  bool restarted = false;         ///< CAN_ERR_RESTARTED
  bool rx_overflow = false;       ///< CAN_ERR_CRTL_RX_OVERFLOW / TX_OVERFLOW
  bool tx_timeout = false;        ///< CAN_ERR_TX_TIMEOUT
  bool lost_arbitration = false;  ///< CAN_ERR_LOSTARB
  bool protocol = false;          ///< CAN_ERR_PROT
  bool no_ack = false;            ///< CAN_ERR_ACK
  bool bus_error = false;         ///< CAN_ERR_BUSERROR
  std::uint8_t tx_errors = 0;     ///< TX error counter (data[6], if CAN_ERR_CNT)
  std::uint8_t rx_errors = 0;     ///< RX error counter (data[7], if CAN_ERR_CNT)
};

/// Decode an error frame (flags has kCanFlagError; id holds the error class bits).
ErrorFrameInfo decode_error_frame(const CanFrame& f);
/// Controller state after an error frame.
CanBusState next_bus_state(CanBusState s, const ErrorFrameInfo& e);

/// Counters of a SocketCAN port since open (reopen keeps them).
struct SocketCanStats {
  std::uint64_t rx_frames = 0;          ///< data frames received
  std::uint64_t tx_frames = 0;          ///< frames written
  std::uint64_t tx_would_block = 0;     ///< sends refused: socket/driver queue full
  std::uint64_t tx_bus_off = 0;         ///< sends refused while bus-off
  std::uint64_t rx_error_frames = 0;    ///< error frames received
  std::uint64_t rx_stamp_fallbacks = 0; ///< frames stamped at read time: the wall clock stepped, or no kernel stamp
  std::uint64_t bus_off_events = 0;     ///< transitions into bus-off
  std::uint64_t error_passive_events = 0;  ///< transitions into error-passive
  std::uint64_t restarts = 0;           ///< controller restarts reported
  std::uint64_t rx_kernel_drops = 0;    ///< frames the kernel dropped for a full socket buffer
                                        ///< (SO_RXQ_OVFL; known when the next frame arrives)
  std::uint64_t rx_reads = 0;           ///< recvmmsg calls (batched reads)
  std::uint64_t rx_batches = 0;         ///< recvmmsg calls that returned messages
  std::uint64_t rx_max_batch = 0;       ///< most messages one recvmmsg returned
  std::uint64_t rx_drain_limited = 0;   ///< drain() calls that stopped at their batch bound
  int rx_buffer_bytes = 0;              ///< receive buffer the kernel granted at the last open (SO_RCVBUF)
  std::uint64_t io_errors = 0;          ///< failed system calls
  std::uint64_t reopens = 0;            ///< successful reopen() calls
  int last_errno = 0;                   ///< errno of the last failure
};

/// A raw SocketCAN socket bound to one interface; non-blocking.
class SocketCan {
 public:
  SocketCan() = default;
  /// Closes the file/socket.
  ~SocketCan();
  SocketCan(const SocketCan&) = delete;             ///< owns a descriptor: not copyable
  SocketCan& operator=(const SocketCan&) = delete;  ///< owns a descriptor: not copyable

  /// Open and bind the socket with the config's filters (closes a previous one first).
  PortStatus open(const SocketCanConfig& config);
  /// Close the socket (idempotent).
  void close();
  /// Close and open again with the same config (after bus-off, interface down/up, I/O errors).
  PortStatus reopen();
  /// True while a socket is open.
  bool is_open() const { return fd_ >= 0; }
  /// Write one frame; kWouldBlock if the queue is full, kBusOff while bus-off.
  PortStatus send(const CanFrame& f);
  /// Read one frame with its kernel receive timestamp converted to CLOCK_MONOTONIC [us] (see
  /// socketcan_to_monotonic_us); kEmpty if none. Reads a batch (recvmmsg) into the port's buffer
  /// when it is empty and hands it out frame by frame: call until kEmpty to empty both.
  /// Error frames update state() and are consumed unless deliver_error_frames is set.
  PortStatus receive(CanFrame& f);
  /// One recvmmsg (MSG_DONTWAIT) of up to min(capacity, kSocketCanBatch) queued messages into
  /// `out` (converted as receive() does, error frames consumed unless delivered).
  BatchRead read_batch(CanFrame* out, std::size_t capacity);
  /// Hand every queued frame to `sink` in order: first those receive() buffered, then batches of
  /// kSocketCanBatch until the socket is empty or max_batches were read (drain_batches; counted in
  /// stats().rx_drain_limited when the bound stops it).
  DrainResult drain(const FrameSink& sink, std::size_t max_batches = kSocketCanMaxBatches);
  /// Controller state from the error frames seen so far.
  CanBusState state() const { return state_; }
  /// Counters.
  const SocketCanStats& stats() const { return stats_; }
  /// This socket as a CanPort (valid while the object lives).
  CanPort port();
  /// Socket descriptor (for poll/select), -1 if closed.
  int fd() const { return fd_; }

 private:
  PortStatus fail(int err);
  /// Control buffer of one received message: SO_TIMESTAMP and SO_RXQ_OVFL.
  static constexpr std::size_t kControlBytes = CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t));
  /// Receive buffers of one message of a batch.
  struct RxSlot {
    canfd_frame frame;                                      ///< the kernel's frame
    alignas(cmsghdr) unsigned char control[kControlBytes];  ///< its ancillary data
  };
  SocketCanConfig config_{};
  RxSlot slots_[kSocketCanBatch] = {};
  iovec iov_[kSocketCanBatch] = {};
  mmsghdr msgs_[kSocketCanBatch] = {};
  CanFrame pending_[kSocketCanBatch] = {};  ///< frames of the last batch receive() has not handed out
  std::size_t pending_next_ = 0;
  std::size_t pending_count_ = 0;
  int fd_ = -1;
  CanBusState state_ = CanBusState::kErrorActive;
  std::uint32_t last_drop_count_ = 0;
  std::uint64_t last_rx_us_ = 0;  ///< monotonic stamp of the last frame received
  SocketCanStats stats_{};
};

/// Current CLOCK_MONOTONIC in microseconds (the clock of SocketCan timestamps; never stepped by
/// date, NTP or a GPS time fix).
std::uint64_t socketcan_now_us();
/// Convert a kernel receive stamp (SO_TIMESTAMP, CLOCK_REALTIME [us]) to CLOCK_MONOTONIC [us]: its
/// age on the wall clock now, subtracted from the monotonic clock now. If the wall clock was
/// stepped between the stamp and this call (negative age or older than 1 s), the monotonic read
/// time is used and `converted` is false. Never earlier than previous_us (updated).
std::uint64_t socketcan_to_monotonic_us(std::uint64_t realtime_us, std::uint64_t& previous_us, bool& converted);
/// The same with the two clocks read once by the caller (a batch of frames converts against one
/// pair of reads): realtime_now_us = CLOCK_REALTIME, monotonic_now_us = CLOCK_MONOTONIC [us].
std::uint64_t socketcan_to_monotonic_us(std::uint64_t realtime_us, std::uint64_t realtime_now_us,
                                        std::uint64_t monotonic_now_us, std::uint64_t& previous_us, bool& converted);

/// Receive filters of a node: one exact-id filter per DBC message that names a node of `nodes`
/// (node_bit set) as a receiver of its signals (SG_ receiver lists), so that every other id
/// (babble, foreign traffic) is dropped in the kernel. False (config untouched) if the set needs
/// more than kSocketCanMaxFilters filters or names no message (an empty list would pass all).
bool socketcan_filters_for(std::uint8_t nodes, SocketCanConfig& config);

}  // namespace ecodrive::hal
