#pragma once
// The CAN port seen by the ECU runtime and the SIL harness: non-blocking send/receive with
// timestamps, as a plain struct of function pointers (target-independent; backends: SocketCAN,
// in-process bus, candump replay, and the ECU's own controller driver).

#include <cstdint>

#include "ecodrive_hal/can_frame.hpp"

namespace ecodrive::hal {

/// Outcome of a port operation.
enum class PortStatus : std::uint8_t {
  kOk = 0,
  kEmpty = 1,         ///< receive: no frame pending
  kWouldBlock = 2,    ///< send: transmit queue full, frame not sent (caller decides: retry/drop)
  kBusOff = 3,        ///< controller is bus-off; nothing is sent until it recovers / is reopened
  kClosed = 4,        ///< port not open
  kInvalidFrame = 5,  ///< send: frame not well-formed (id, dlc or flags)
  kIoError = 6,       ///< backend failure (see the backend's errno/stats); reopen to recover
  kEndOfLog = 7,      ///< replay: the log is exhausted
};

/// Name of a PortStatus for logs.
const char* port_status_name(PortStatus s);

/// A CAN port: `self` is the backend object; both calls never block.
struct CanPort {
  void* self = nullptr;                                          ///< backend state
  PortStatus (*send)(void* self, const CanFrame& f) = nullptr;   ///< queue one frame
  PortStatus (*receive)(void* self, CanFrame& f) = nullptr;      ///< take one frame (timestamped)
};

/// Send through a port (kClosed if the port has no backend).
inline PortStatus port_send(const CanPort& p, const CanFrame& f) {
  return (p.send == nullptr) ? PortStatus::kClosed : p.send(p.self, f);
}
/// Receive from a port (kClosed if the port has no backend).
inline PortStatus port_receive(const CanPort& p, CanFrame& f) {
  return (p.receive == nullptr) ? PortStatus::kClosed : p.receive(p.self, f);
}

}  // namespace ecodrive::hal
