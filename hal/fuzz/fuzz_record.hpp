#pragma once
// Byte layout of one fuzz-input record (shared by the fuzz targets and the seed-corpus writer):
// id (2 bytes LE) | dlc | flags | data[8] | dt_us (2 bytes LE) = 14 bytes per received frame.

#include <cstddef>
#include <cstdint>

#include "ecodrive_hal/can_frame.hpp"

namespace ecodrive::hal::fuzz {

/// Size of one record.
constexpr std::size_t kRecordSize = 14;

/// Serialise a frame and the time step before it into out[0..kRecordSize).
inline void write_record(const CanFrame& f, std::uint16_t dt_us, std::uint8_t* out) {
  out[0] = static_cast<std::uint8_t>(f.id & 0xFFU);
  out[1] = static_cast<std::uint8_t>((f.id >> 8U) & 0xFFU);
  out[2] = f.dlc;
  out[3] = f.flags;
  for (std::size_t i = 0; i < kCanMaxDlc; ++i) out[4 + i] = f.data[i];
  out[12] = static_cast<std::uint8_t>(dt_us & 0xFFU);
  out[13] = static_cast<std::uint8_t>(dt_us >> 8U);
}

/// Parse a record (fields are taken as they come: any byte value is allowed).
inline CanFrame read_record(const std::uint8_t* in, std::uint16_t& dt_us) {
  CanFrame f{};
  f.id = static_cast<std::uint32_t>(in[0]) | (static_cast<std::uint32_t>(in[1]) << 8U);
  f.dlc = in[2];
  f.flags = in[3];
  for (std::size_t i = 0; i < kCanMaxDlc; ++i) f.data[i] = in[4 + i];
  dt_us = static_cast<std::uint16_t>(in[12] | (in[13] << 8U));
  return f;
}

}  // namespace ecodrive::hal::fuzz
