// Host side of the CAN log replay (docs/target.md, "CAN log replay"): the ECU core on a candump
// log through the same mailbox CanPort and driver loop as the ECU image (target/src/can_main.cpp),
// built with the target's floating-point flags (ecodrive_firmware_scalar), so both transmit the
// same frames bit for bit.
//   ecu_can_replay <in.log> <out.log> <key file> <config word> <lockstep|realtime>
// Exit: 0 done, 1 the log or an output file failed, 2 usage / key / configuration.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "can_mailbox.hpp"
#include "ecodrive_ecu/ecu_replay.hpp"
#include "ecodrive_hal_linux/key_file.hpp"
#include "ecodrive_tools/parse_number.hpp"

namespace {

std::size_t file_read(void* self, char* buf, std::size_t cap) {
  return std::fread(buf, 1U, cap, static_cast<std::FILE*>(self));
}
bool file_write(void* self, const char* buf, std::size_t len) {
  return std::fwrite(buf, 1U, len, static_cast<std::FILE*>(self)) == len;
}

int usage(const char* msg) {
  std::fprintf(
      stderr,
      "ecu_can_replay: %s\nusage: ecu_can_replay <in.log> <out.log> <key file> <config word> <lockstep|realtime>\n",
      msg);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ecodrive;
  if (argc != 6) { return usage("expected 5 arguments"); }
  std::uint32_t word = 0U;
  if (tools::parse_int<std::uint32_t>(argv[4], word, 0U, 0xFFFFFFFFU) != tools::ParseError::kOk) {
    return usage("config word: not an unsigned 32-bit number");
  }
  const std::string clock = argv[5];
  if (clock != "lockstep" && clock != "realtime") { return usage("clock must be lockstep or realtime"); }
  const std::uint32_t kind = word & 0xFFU, q = (word >> 8U) & 0xFFU, preset = (word >> 16U) & 0xFFU;
  if (kind > static_cast<std::uint32_t>(ControllerKind::kCutinAware) ||
      q > static_cast<std::uint32_t>(kMaxDelaySteps) || preset > 1U) {
    return usage("config word rejected (kind, q or preset)");
  }
  hal::ScopedMac mac;
  std::string key_error;
  if (!hal::load_key_mac(argv[3], mac.mac, key_error)) {
    std::fprintf(stderr, "ecu_can_replay: %s\n", key_error.c_str());
    return 2;
  }
  const hal::MacEngine engine = hal::mbedtls_mac_engine(mac.mac);
  ecu::EcuConfig config{};
  config.controller.params = (preset == 0U) ? paper_fit() : paper_literal();
  config.controller.kind = static_cast<ControllerKind>(kind);
  config.controller.mpc_delay_steps = static_cast<int>(q);
  config.clock = (clock == "lockstep") ? ecu::EcuClock::kLockstep : ecu::EcuClock::kRealTime;
  config.ego_lateral_m = config.controller.params.game.l_target_m;
  config.mac = &engine;

  std::FILE* in = std::fopen(argv[1], "rb");
  if (in == nullptr) {
    std::fprintf(stderr, "ecu_can_replay: cannot read '%s' (%s)\n", argv[1], std::strerror(errno));
    return 1;
  }
  std::FILE* out = std::fopen(argv[2], "wb");
  if (out == nullptr) {
    std::fprintf(stderr, "ecu_can_replay: cannot write '%s' (%s)\n", argv[2], std::strerror(errno));
    std::fclose(in);
    return 1;
  }
  auto core = std::make_unique<ecu::EcuCore>();
  auto box = std::make_unique<target::CandumpMailbox>();
  target::mailbox_init(*box, target::ByteSource{in, &file_read}, target::ByteSink{out, &file_write});
  const hal::CanPort port = target::mailbox_port(*box);
  ecu::ReplayStats stats{};
  const ecu::ReplayEnd end = ecu::ecu_replay(*core, config, port, ecu::ReplayProbe{}, stats);
  const bool flushed = target::mailbox_flush(*box);
  const bool read_error = std::ferror(in) != 0;
  std::fclose(in);
  const bool closed = std::fclose(out) == 0;
  std::printf(
      "ecu_can_replay: replay_end=%s mailbox_error=%s log_line=%u frames_read=%u frames_ecu=%u frames_sent=%u "
      "steps=%u resets=%u\n",
      ecu::replay_end_name(end), target::mailbox_error_name(box->error), box->line, stats.frames_read, stats.frames_ecu,
      stats.frames_sent, stats.steps, stats.resets);
  if (box->error == target::MailboxError::kBadLine) {
    std::fprintf(stderr, "ecu_can_replay: %s line %u: %s\n", argv[1], box->line,
                 hal::candump_status_name(box->parse_status));
  }
  const bool log_ok = end == ecu::ReplayEnd::kEndOfLog || end == ecu::ReplayEnd::kStop;
  if (!log_ok || read_error || !flushed || !closed) { return end == ecu::ReplayEnd::kInitFailed ? 2 : 1; }
  return 0;
}
