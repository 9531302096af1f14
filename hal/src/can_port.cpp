// Names of CAN port statuses.
#include "ecodrive_hal/can_port.hpp"

namespace ecodrive::hal {

const char* port_status_name(PortStatus s) {
  switch (s) {
    case PortStatus::kOk: return "ok";
    case PortStatus::kEmpty: return "empty";
    case PortStatus::kWouldBlock: return "would_block";
    case PortStatus::kBusOff: return "bus_off";
    case PortStatus::kClosed: return "closed";
    case PortStatus::kInvalidFrame: return "invalid_frame";
    case PortStatus::kIoError: return "io_error";
    case PortStatus::kEndOfLog: return "end_of_log";
  }
  return "unknown";
}

}  // namespace ecodrive::hal
