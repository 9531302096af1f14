#pragma once
// Binary trace files exchanged between the SIL (host) and the ECU image (target): the per-step
// controller inputs the SIL recorded, the commands the controller produced, and the per-step
// instruction counts of the image. Header-only, no I/O: the same code on host and target.
//
// File  = header (24 bytes) followed by records until end of file.
// Header: magic "EDTRACE\0" (8 bytes), then four little-endian uint32: version (1), kind
//         (TraceKind), fields per record, config (the controller configuration the trace was
//         recorded with, see ecu_step.hpp: bits 0-7 ControllerKind, 8-15 MPC delay steps q,
//         16-23 parameter preset 0 = paper_fit, 1 = paper_literal; 0 in output/profile traces).
// Record: `fields` little-endian 8-byte values: IEEE-754 binary64 for kInput/kOutput,
//         uint64 for kProfile. Both the host (x86-64) and the Cortex-M7 are little-endian with
//         IEEE doubles, so records are the in-memory arrays written as they are.
// The meaning of each field is fixed by target/common/ecu_step.hpp (kInputFields/kOutputFields)
// and for kProfile by ecodrive::ProfilePart: [step index, instructions of part 0..kCount-1].

#include <cstddef>
#include <cstdint>

namespace ecodrive::target {

/// What a trace file holds.
enum class TraceKind : std::uint32_t {
  kInput = 1U,    ///< per-step controller inputs (written by the SIL)
  kOutput = 2U,   ///< per-step controller outputs (written by the image or the host replay)
  kProfile = 3U,  ///< per-step instruction counts per part (written by the image)
};

/// Version of the trace layout described above.
inline constexpr std::uint32_t kTraceVersion = 1U;
/// Size of the header in bytes.
inline constexpr std::size_t kTraceHeaderBytes = 24U;
/// Magic bytes at the start of every trace.
inline constexpr char kTraceMagic[8] = {'E', 'D', 'T', 'R', 'A', 'C', 'E', '\0'};

/// Decoded trace header.
struct TraceHeader {
  std::uint32_t version = kTraceVersion;
  TraceKind kind = TraceKind::kInput;
  std::uint32_t fields = 0U;  ///< 8-byte values per record
  std::uint32_t config = 0U;  ///< controller configuration word (input traces)
};

/// Why a header was rejected.
enum class TraceError : std::uint8_t {
  kNone = 0,
  kBadMagic = 1,
  kBadVersion = 2,
  kBadKind = 3,
  kBadFields = 4,
};

/// Write the 24 header bytes of `h` into out.
inline void encode_trace_header(const TraceHeader& h, std::uint8_t (&out)[kTraceHeaderBytes]) noexcept {
  for (std::size_t i = 0U; i < 8U; ++i) { out[i] = static_cast<std::uint8_t>(kTraceMagic[i]); }
  const std::uint32_t words[4] = {h.version, static_cast<std::uint32_t>(h.kind), h.fields, h.config};
  for (std::size_t w = 0U; w < 4U; ++w) {
    for (std::size_t b = 0U; b < 4U; ++b) {
      out[8U + (4U * w) + b] = static_cast<std::uint8_t>((words[w] >> (8U * b)) & 0xFFU);
    }
  }
}

/// Decode and check a header: magic, version, expected kind and field count.
inline TraceError decode_trace_header(const std::uint8_t (&in)[kTraceHeaderBytes], TraceKind expected_kind,
                                      std::uint32_t expected_fields, TraceHeader& h) noexcept {
  for (std::size_t i = 0U; i < 8U; ++i) {
    if (in[i] != static_cast<std::uint8_t>(kTraceMagic[i])) { return TraceError::kBadMagic; }
  }
  std::uint32_t words[4] = {0U, 0U, 0U, 0U};
  for (std::size_t w = 0U; w < 4U; ++w) {
    for (std::size_t b = 0U; b < 4U; ++b) {
      words[w] |= static_cast<std::uint32_t>(in[8U + (4U * w) + b]) << (8U * b);
    }
  }
  h.version = words[0];
  h.kind = static_cast<TraceKind>(words[1]);
  h.fields = words[2];
  h.config = words[3];
  if (h.version != kTraceVersion) { return TraceError::kBadVersion; }
  if (h.kind != expected_kind) { return TraceError::kBadKind; }
  if (h.fields != expected_fields) { return TraceError::kBadFields; }
  return TraceError::kNone;
}

}  // namespace ecodrive::target
