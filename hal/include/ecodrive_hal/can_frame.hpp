#pragma once
// Classic CAN frame as the HAL moves it between ports, codec and receiver (target-independent).

#include <cstddef>
#include <cstdint>

namespace ecodrive::hal {

/// Largest classic CAN payload [bytes].
constexpr std::size_t kCanMaxDlc = 8;
/// Flag bits of CanFrame::flags.
constexpr std::uint8_t kCanFlagExtended = 0x01U;  ///< 29-bit identifier
constexpr std::uint8_t kCanFlagRtr = 0x02U;       ///< remote transmission request
constexpr std::uint8_t kCanFlagError = 0x04U;     ///< controller error frame (SocketCAN CAN_ERR_FLAG)
/// Largest 11-bit and 29-bit identifiers.
constexpr std::uint32_t kCanMaxStdId = 0x7FFU;
constexpr std::uint32_t kCanMaxExtId = 0x1FFFFFFFU;

/// One classic CAN frame with its receive (or transmit) timestamp in microseconds.
struct CanFrame {
  std::uint32_t id = 0;                 ///< 11- or 29-bit identifier (no flag bits)
  std::uint8_t dlc = 0;                 ///< payload length 0..8
  std::uint8_t flags = 0;               ///< kCanFlag* bits
  std::uint8_t data[kCanMaxDlc] = {};   ///< payload; bytes >= dlc are zero
  std::uint64_t timestamp_us = 0;       ///< port timestamp [us] (epoch defined by the port)
};

/// True if the frame's id, dlc and flags are a well-formed classic CAN data/RTR/error frame.
constexpr bool can_frame_well_formed(const CanFrame& f) {
  // Error frames carry SocketCAN's 29-bit error class in the id.
  const unsigned flags = f.flags;
  const unsigned ext_bits =
      static_cast<unsigned>(kCanFlagExtended) | static_cast<unsigned>(kCanFlagError);
  const unsigned known_bits = ext_bits | static_cast<unsigned>(kCanFlagRtr);
  const bool ext = (flags & ext_bits) != 0U;
  return f.dlc <= kCanMaxDlc && f.id <= (ext ? kCanMaxExtId : kCanMaxStdId) &&
         (flags & ~known_bits) == 0U;
}

}  // namespace ecodrive::hal
