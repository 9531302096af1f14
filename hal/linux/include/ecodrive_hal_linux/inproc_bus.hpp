#pragma once
// In-process CAN bus: several CanPorts on one simulated bus, deterministic (frames are delivered
// in send order, timestamps from the bus's virtual clock), bounded receive queues with drop
// counting. For the SIL harness and tests; heap-free although it lives in the host library.

#include <cstddef>
#include <cstdint>

#include "ecodrive_hal/can_frame.hpp"
#include "ecodrive_hal/can_port.hpp"

namespace ecodrive::hal {

/// Receive filter of a bus port: a frame passes if (id & mask) == (filter.id & mask).
struct InProcFilter {
  std::uint32_t id = 0;    ///< identifier bits to match
  std::uint32_t mask = 0;  ///< bits that must match (0 = every id)
};

/// Limits of the in-process bus.
constexpr std::size_t kInProcMaxPorts = 8;
constexpr std::size_t kInProcMaxFilters = 16;
constexpr std::size_t kInProcMaxQueue = 256;

/// Counters of one bus port.
struct InProcPortStats {
  std::uint64_t sent = 0;         ///< frames this port put on the bus
  std::uint64_t received = 0;     ///< frames taken out of its queue
  std::uint64_t dropped = 0;      ///< frames for this port lost because its queue was full
  std::uint64_t filtered = 0;     ///< frames on the bus its filters rejected
  std::uint64_t tx_bus_off = 0;   ///< sends refused while the port was forced bus-off
};

/// The bus. A frame sent by one port goes to every other attached port whose filters pass it
/// (the sender does not receive its own frame, like a SocketCAN socket by default).
class InProcBus {
 public:
  /// Attach a port with optional filters (none = every frame) and a receive queue depth
  /// (1..kInProcMaxQueue). Returns the port index, or -1 if the bus is full or arguments bad.
  int attach(const InProcFilter* filters, std::size_t num_filters, std::size_t queue_depth);
  /// Put a frame on the bus from `port`, stamped with the bus time.
  PortStatus send(int port, const CanFrame& f);
  /// Take the oldest frame queued for `port`; kEmpty if none.
  PortStatus receive(int port, CanFrame& f);
  /// Frames waiting in a port's queue.
  std::size_t pending(int port) const;
  /// Set the virtual clock that stamps frames [us].
  void set_time_us(std::uint64_t t_us) { now_us_ = t_us; }
  /// Current virtual time [us].
  std::uint64_t time_us() const { return now_us_; }
  /// Force a port bus-off (its sends fail with kBusOff) or bring it back; for fault tests.
  void set_bus_off(int port, bool bus_off);
  /// Counters of a port (zeros for a bad index).
  InProcPortStats stats(int port) const;
  /// A CanPort bound to one attached port of this bus (valid while the bus lives).
  CanPort port(int index);
  /// Number of attached ports.
  std::size_t num_ports() const { return num_ports_; }

 private:
  struct Endpoint {
    InProcBus* bus = nullptr;
    int index = -1;
    InProcFilter filters[kInProcMaxFilters] = {};
    std::size_t num_filters = 0;
    CanFrame queue[kInProcMaxQueue] = {};
    std::size_t depth = 0;
    std::size_t head = 0;
    std::size_t count = 0;
    bool bus_off = false;
    InProcPortStats stats{};
  };
  bool valid(int port) const { return port >= 0 && static_cast<std::size_t>(port) < num_ports_; }
  static PortStatus send_cb(void* self, const CanFrame& f);
  static PortStatus receive_cb(void* self, CanFrame& f);
  Endpoint ports_[kInProcMaxPorts] = {};
  std::size_t num_ports_ = 0;
  std::uint64_t now_us_ = 0;
};

}  // namespace ecodrive::hal
