// One control step over trace records (see ecu_step.hpp).
#include "ecu_step.hpp"

#include <new>

namespace ecodrive::target {
namespace {

// The ECU's one controller (holds every workspace). Raw storage in .bss, constructed by
// ecu_init: a `Controller g{};` with its default member initialisers would land in .data and
// cost its full size (about 290 KB) in flash as well as a start-up copy.
alignas(Controller) unsigned char g_controller_storage[sizeof(Controller)];
Controller* g_controller = nullptr;
ControllerInput g_input{};     // decoded input of the current step
ControllerOutput g_output{};   // output of the current step

constexpr std::uint32_t kByte = 0xFFU;
constexpr int kMaxObjectId = 255;

void set(double (&rec)[kOutputFields], OutputField f, double v) noexcept {
  rec[static_cast<std::uint32_t>(f)] = v;
}

// Clamp a recorded count/id to [lo, hi] and convert; recorded values are exact small integers.
int to_int(double v, int lo, int hi) noexcept {
  if (!(v >= static_cast<double>(lo))) { return lo; }  // also NaN
  if (v > static_cast<double>(hi)) { return hi; }
  return static_cast<int>(v);
}

}  // namespace

std::uint32_t encode_config(ControllerKind kind, int mpc_delay_steps, std::uint32_t preset) noexcept {
  const auto q = static_cast<std::uint32_t>(mpc_delay_steps < 0 ? 0 : mpc_delay_steps) & kByte;
  return (static_cast<std::uint32_t>(kind) & kByte) | (q << 8U) | ((preset & kByte) << 16U);
}

ConfigError ecu_init(std::uint32_t config_word) noexcept {
  const std::uint32_t kind = config_word & kByte;
  const std::uint32_t q = (config_word >> 8U) & kByte;
  const std::uint32_t preset = (config_word >> 16U) & kByte;
  if (kind > static_cast<std::uint32_t>(ControllerKind::kCutinAware)) { return ConfigError::kBadKind; }
  if (q > static_cast<std::uint32_t>(kMaxDelaySteps)) { return ConfigError::kBadDelay; }
  if (preset > 1U) { return ConfigError::kBadPreset; }
  ControllerConfig config{};
  config.params = (preset == 0U) ? paper_fit() : paper_literal();
  config.kind = static_cast<ControllerKind>(kind);
  config.mpc_delay_steps = static_cast<int>(q);
  // Placement new into static storage: no allocation (the no-heap checks would reject one).
  g_controller = new (g_controller_storage) Controller();  // NOLINT(cppcoreguidelines-owning-memory): placement new into static storage, nothing to own or free
  return controller_init(*g_controller, config) ? ConfigError::kNone : ConfigError::kInitFailed;
}

void decode_input(const double (&rec)[kInputFields], ControllerInput& in) noexcept {
  in.t_s = rec[0];
  in.ego = VehicleState{rec[1], rec[2], rec[3]};
  in.n_objects = to_int(rec[4], 0, kMaxObjects);
  for (std::uint32_t i = 0U; i < static_cast<std::uint32_t>(kMaxObjects); ++i) {
    const double* o = &rec[5U + (kObjectFields * i)];
    in.objects[i].x = VehicleState{o[0], o[1], o[2]};
    in.objects[i].id = static_cast<std::uint8_t>(to_int(o[3], 0, kMaxObjectId));
    in.objects[i].valid = (o[4] != 0.0);
  }
}

void encode_input(const ControllerInput& in, double (&rec)[kInputFields]) noexcept {
  rec[0] = in.t_s;
  rec[1] = in.ego.s;
  rec[2] = in.ego.v;
  rec[3] = in.ego.l;
  rec[4] = static_cast<double>(in.n_objects);
  for (std::uint32_t i = 0U; i < static_cast<std::uint32_t>(kMaxObjects); ++i) {
    double* o = &rec[5U + (kObjectFields * i)];
    o[0] = in.objects[i].x.s;
    o[1] = in.objects[i].x.v;
    o[2] = in.objects[i].x.l;
    o[3] = static_cast<double>(in.objects[i].id);
    o[4] = in.objects[i].valid ? 1.0 : 0.0;
  }
}

void encode_output(const ControllerOutput& out, double (&rec)[kOutputFields]) noexcept {
  set(rec, OutputField::kAccelCommand, out.accel_command);
  set(rec, OutputField::kPowertrainCommand, out.powertrain_command);
  set(rec, OutputField::kMode, static_cast<double>(out.mode));
  set(rec, OutputField::kPLeader, out.p_leader);
  set(rec, OutputField::kCutinPredicted, out.cutin_predicted ? 1.0 : 0.0);
  set(rec, OutputField::kSigmaMask, static_cast<double>(out.sigma_mask));
  set(rec, OutputField::kPredecessorId, static_cast<double>(out.predecessor_id));
  set(rec, OutputField::kCutinId, static_cast<double>(out.cutin_id));
  set(rec, OutputField::kQp0Status, static_cast<double>(out.qp_nocutin.status));
  set(rec, OutputField::kQp0Iterations, static_cast<double>(out.qp_nocutin.iterations));
  set(rec, OutputField::kQp0Active, static_cast<double>(out.qp_nocutin.active));
  set(rec, OutputField::kQp0Objective, out.qp_nocutin.objective);
  set(rec, OutputField::kQp1Status, static_cast<double>(out.qp_cutin.status));
  set(rec, OutputField::kQp1Iterations, static_cast<double>(out.qp_cutin.iterations));
  set(rec, OutputField::kQp1Active, static_cast<double>(out.qp_cutin.active));
  set(rec, OutputField::kQp1Objective, out.qp_cutin.objective);
  set(rec, OutputField::kFallback, static_cast<double>(out.fallback));
}

void ecu_step(const double (&in)[kInputFields], double (&out)[kOutputFields]) noexcept {
  decode_input(in, g_input);
  g_output = ControllerOutput{};
  if (g_controller == nullptr) {
    g_output.fallback = MpcFallback::kNotConfigured;  // ecu_init not called: no command
  } else {
    controller_step(*g_controller, g_input, g_output);
  }
  encode_output(g_output, out);
}

}  // namespace ecodrive::target
