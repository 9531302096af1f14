#pragma once
// Table-driven bit packing and fixed-point scaling of DBC signals (target-independent).
// The tables themselves are generated from hal/ecodrive.dbc by tools/dbc/dbc_codegen.py.

#include <cstddef>
#include <cstdint>

#include "ecodrive_hal/can_frame.hpp"

namespace ecodrive::hal {

/// Outcome of encoding or decoding one signal or one message; never silently clamped.
enum class CodecStatus : std::uint8_t {
  kOk = 0,
  kNotFinite = 1,   ///< encode: value is NaN or infinite
  kOutOfRange = 2,  ///< value (encode) or raw field (decode) outside the DBC range [min, max]
  kWrongDlc = 3,    ///< decode: frame length differs from the DBC's
  kWrongId = 4,     ///< decode: frame id (or extended/RTR/error flag) is not this message's
  kBadSlot = 5,     ///< encode: object slot index outside the object list
  kBadSpec = 6,     ///< encode/decode: the SignalSpec's length is outside 1..64 (bad table entry)
  kTxDenied = 7,    ///< transmit: the DBC does not name this node as the message's sender
  kNoKey = 8,       ///< transmit: authenticated message but no MAC engine (key), engine failure
                    ///< or freshness exhausted: not sent
};

/// Name of a CodecStatus for logs and test messages.
const char* codec_status_name(CodecStatus s);

/// Result of a message encode/decode: status and the index (in MessageSpec::signals) of the
/// signal that failed, -1 when the failure is not a signal's.
struct CodecResult {
  CodecStatus status = CodecStatus::kOk;  ///< what happened
  std::int8_t signal = -1;                ///< failing signal index or -1
  /// True on success.
  constexpr bool ok() const { return status == CodecStatus::kOk; }
};

/// Layout and scaling of one DBC signal: phys = raw * factor + offset, raw in [raw_min, raw_max].
struct SignalSpec {
  const char* name;        ///< DBC signal name
  std::uint8_t start_bit;  ///< DBC start bit (LSB for Intel, MSB in sawtooth order for Motorola)
  std::uint8_t length;     ///< bits, 1..64
  bool little_endian;      ///< true: Intel (@1), false: Motorola (@0)
  bool is_signed;          ///< two's complement raw value
  double factor;           ///< DBC scale
  double offset;           ///< DBC offset
  double minimum;          ///< DBC physical minimum
  double maximum;          ///< DBC physical maximum
  std::int64_t raw_min;    ///< raw value of minimum (exact)
  std::int64_t raw_max;    ///< raw value of maximum (exact)
};

/// Parameters of a message's E2E state machine (DBC attributes E2ESmWindow, E2ESmMinOk,
/// E2ESmMaxError; hal/include/ecodrive_hal/e2e_sm.hpp).
struct E2eSmParams {
  std::uint8_t window;     ///< number of recent check results considered (1..16)
  std::uint8_t min_ok;     ///< newest results that must all be OK to become VALID
  std::uint8_t max_error;  ///< more failed results than this in the window: INVALID
};

/// One DBC message: identifier, length, E2E data id, cycle time, signals, sender, E2E SM, frame
/// format and SecOC trailer (hal/include/ecodrive_hal/secoc.hpp).
struct MessageSpec {
  const char* name;            ///< DBC message name
  std::uint32_t id;            ///< 11-bit identifier
  std::uint8_t dlc;            ///< payload length
  std::uint16_t data_id;       ///< E2E data id (DBC attribute E2EDataId)
  std::uint16_t cycle_ms;      ///< transmission period (DBC attribute GenMsgCycleTime)
  const SignalSpec* signals;   ///< signals in DBC order
  std::uint8_t num_signals;    ///< number of signals
  std::uint8_t sender;         ///< NodeId (DBC BO_ sender) of the only node allowed to send it
  std::uint8_t receivers;      ///< node set (node_bit of NodeId) named as receivers of its signals (SG_)
  E2eSmParams sm;              ///< E2E state machine parameters
  std::uint8_t flags;          ///< CanFrame flags of the message (kCanFlagFd, kCanFlagBrs; 0: classic)
  std::uint8_t freshness_bits;  ///< SecOC freshness value in bytes 8.. (DBC SecOCFreshnessLength; 0: none)
  std::uint8_t mac_bits;        ///< SecOC truncated MAC after it (DBC SecOCMacLength; 0: not authenticated)
};

/// Read the raw bit field of a signal from a payload (no sign extension). Codec signals live in
/// the classic part, bytes 0..7; on CAN FD frames the bytes after it carry the SecOC trailer.
std::uint64_t signal_get_bits(const std::uint8_t (&data)[kCanFdMaxLen], const SignalSpec& s);
/// Write the low `length` bits of `bits` into the payload field of a signal; other bits untouched.
void signal_put_bits(std::uint8_t (&data)[kCanFdMaxLen], const SignalSpec& s, std::uint64_t bits);

/// Decode the raw integer of a signal (sign-extended), checked against [raw_min, raw_max];
/// kBadSpec (raw untouched) when the spec's length is outside 1..64.
CodecStatus signal_decode_raw(const std::uint8_t (&data)[kCanFdMaxLen], const SignalSpec& s, std::int64_t& raw);
/// Encode a raw integer, checked against [raw_min, raw_max]; kBadSpec (payload untouched) when
/// the spec's length is outside 1..64.
CodecStatus signal_encode_raw(std::uint8_t (&data)[kCanFdMaxLen], const SignalSpec& s, std::int64_t raw);
/// Physical value -> raw: round to nearest, reject NaN/inf and values outside the DBC range.
CodecStatus signal_quantize(const SignalSpec& s, double phys, std::int64_t& raw);
/// Raw -> physical value (raw * factor + offset).
double signal_scale(const SignalSpec& s, std::int64_t raw);

/// Decode a physical signal value (range-checked).
CodecStatus signal_decode(const std::uint8_t (&data)[kCanFdMaxLen], const SignalSpec& s, double& phys);
/// Encode a physical signal value (finite and range-checked, rounded to the nearest step).
CodecStatus signal_encode(std::uint8_t (&data)[kCanFdMaxLen], const SignalSpec& s, double phys);

/// Fresh frame for a message: id, dlc, zero payload, the message's frame flags.
void message_init_frame(const MessageSpec& m, CanFrame& f);
/// Check that a frame carries this message (standard data frame of its format, id and dlc match).
CodecStatus message_check_frame(const MessageSpec& m, const CanFrame& f);

}  // namespace ecodrive::hal
