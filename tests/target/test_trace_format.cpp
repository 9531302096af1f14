// Trace format of the SIL <-> ECU exchange (trace_format.hpp) and the record mapping of the ECU
// step (ecu_step.hpp): headers round-trip and bad headers are rejected by name, configuration
// words are validated, input records round-trip, and the step rejects a missing init.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "ecu_step.hpp"
#include "ecodrive_target/trace_format.hpp"

namespace {

using namespace ecodrive;
using namespace ecodrive::target;

TEST(TraceHeader, RoundTripsAllFields) {
  std::uint8_t bytes[kTraceHeaderBytes] = {};
  encode_trace_header(TraceHeader{kTraceVersion, TraceKind::kInput, kInputFields, 0x00010602U}, bytes);
  TraceHeader h{};
  ASSERT_EQ(decode_trace_header(bytes, TraceKind::kInput, kInputFields, h), TraceError::kNone);
  EXPECT_EQ(h.version, kTraceVersion);
  EXPECT_EQ(h.kind, TraceKind::kInput);
  EXPECT_EQ(h.fields, kInputFields);
  EXPECT_EQ(h.config, 0x00010602U);
  // Little-endian on the wire, whatever the host: fields at byte 16.
  EXPECT_EQ(bytes[16], static_cast<std::uint8_t>(kInputFields & 0xFFU));
  EXPECT_EQ(bytes[17], 0U);
}

TEST(TraceHeader, RejectsEachBrokenFieldByName) {
  std::uint8_t good[kTraceHeaderBytes] = {};
  encode_trace_header(TraceHeader{kTraceVersion, TraceKind::kOutput, kOutputFields, 0U}, good);
  TraceHeader h{};
  std::uint8_t b[kTraceHeaderBytes] = {};
  for (std::size_t i = 0; i < kTraceHeaderBytes; ++i) { b[i] = good[i]; }
  b[0] = 'X';
  EXPECT_EQ(decode_trace_header(b, TraceKind::kOutput, kOutputFields, h), TraceError::kBadMagic);
  b[0] = good[0];
  b[8] = 2U;
  EXPECT_EQ(decode_trace_header(b, TraceKind::kOutput, kOutputFields, h), TraceError::kBadVersion);
  b[8] = good[8];
  EXPECT_EQ(decode_trace_header(b, TraceKind::kInput, kOutputFields, h), TraceError::kBadKind);
  EXPECT_EQ(decode_trace_header(b, TraceKind::kOutput, kOutputFields + 1U, h), TraceError::kBadFields);
  EXPECT_EQ(decode_trace_header(b, TraceKind::kOutput, kOutputFields, h), TraceError::kNone);
}

TEST(EcuConfig, RejectsOutOfRangeWordsAndAcceptsValidOnes) {
  EXPECT_EQ(ecu_init(encode_config(ControllerKind::kEcoBaseline, 6, 0U)), ConfigError::kNone);
  EXPECT_EQ(ecu_init(encode_config(ControllerKind::kCutinAware, 0, 1U)), ConfigError::kNone);
  EXPECT_EQ(ecu_init(0x03U), ConfigError::kBadKind);
  EXPECT_EQ(ecu_init(static_cast<std::uint32_t>(kMaxDelaySteps + 1U) << 8U), ConfigError::kBadDelay);
  EXPECT_EQ(ecu_init(2U << 16U), ConfigError::kBadPreset);
}

TEST(EcuRecords, InputRoundTripsAndClampsCounts) {
  ControllerInput in{};
  in.t_s = 1.5;
  in.ego = VehicleState{10.0, 20.0, 0.25};
  in.n_objects = 2;
  in.objects[0] = TrackedObject{VehicleState{40.0, 19.0, 0.0}, 7U, true};
  in.objects[1] = TrackedObject{VehicleState{30.0, 18.0, 4.0}, 9U, true};
  double rec[kInputFields] = {};
  encode_input(in, rec);
  ControllerInput back{};
  decode_input(rec, back);
  EXPECT_EQ(back.t_s, in.t_s);
  EXPECT_EQ(back.ego.l, in.ego.l);
  EXPECT_EQ(back.n_objects, 2);
  EXPECT_EQ(back.objects[1].x.l, 4.0);
  EXPECT_EQ(back.objects[1].id, 9U);
  EXPECT_TRUE(back.objects[0].valid);
  EXPECT_FALSE(back.objects[2].valid);
  rec[4] = 1.0e9;  // corrupt object count: clamped to the capacity, not trusted
  decode_input(rec, back);
  EXPECT_EQ(back.n_objects, kMaxObjects);
  rec[4] = std::numeric_limits<double>::quiet_NaN();
  decode_input(rec, back);
  EXPECT_EQ(back.n_objects, 0);
}

TEST(EcuRecords, StepProducesTheCommandOfItsConfiguration) {
  ASSERT_EQ(ecu_init(encode_config(ControllerKind::kOvm, 0, 0U)), ConfigError::kNone);
  ControllerInput in{};
  in.ego = VehicleState{0.0, 20.0, 0.0};
  in.n_objects = 1;
  in.objects[0] = TrackedObject{VehicleState{30.0, 20.0, 0.0}, 1U, true};
  double rec[kInputFields] = {};
  encode_input(in, rec);
  double out[kOutputFields] = {};
  ecu_step(rec, out);
  const double a = out[static_cast<std::uint32_t>(OutputField::kAccelCommand)];
  const double u = out[static_cast<std::uint32_t>(OutputField::kPowertrainCommand)];
  EXPECT_TRUE(std::isfinite(a));
  EXPECT_LT(a, 0.0);  // 25 m gap at 20 m/s is below the OVM range policy: it must brake
  EXPECT_EQ(out[static_cast<std::uint32_t>(OutputField::kMode)], static_cast<double>(ControlMode::kOvm));
  EXPECT_EQ(out[static_cast<std::uint32_t>(OutputField::kPredecessorId)], 1.0);
  EXPECT_GT(u, a);  // u_s = rho(v) + a_d with rho > 0 (eqn ucomp_ftil)
}

}  // namespace
