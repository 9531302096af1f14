#pragma once
// Sender side of the E2E protection: per-message alive counters (target-independent).

#include <cstddef>
#include <cstdint>

#include "ecodrive_hal/can_frame.hpp"
#include "ecodrive_hal/messages.hpp"

namespace ecodrive::hal {

/// Alive counters of a sending node, one per message.
struct Transmitter {
  std::uint8_t counter[kNumMessages] = {};  ///< next alive counter (0..15) per MessageIndex
  std::uint32_t sent[kNumMessages] = {};    ///< frames protected per MessageIndex
};

/// Stamp an encoded frame with its message's next alive counter and E2E CRC.
CodecStatus tx_protect(Transmitter& t, CanFrame& f);

/// Encode a message and E2E-protect it in one go (f written only on success).
template <typename M>
CodecResult tx_encode(Transmitter& t, const M& m, CanFrame& f) {
  CanFrame out{};
  CodecResult r = encode(m, out);
  if (r.ok()) {
    r.status = tx_protect(t, out);
  }
  if (r.ok()) {
    f = out;
  }
  return r;
}

/// Encode one object-list slot and E2E-protect it (f written only on success).
CodecResult tx_encode_object(Transmitter& t, const Object& m, std::size_t slot, CanFrame& f);

}  // namespace ecodrive::hal
