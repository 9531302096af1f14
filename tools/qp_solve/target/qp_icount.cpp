// Measurement image: instructions of qp_setup / qp_solve at the MPC capacity <51, 200> on the
// Cortex-M7 (qemu mps2-an500, -icount shift=10), using target/'s runtime. Not in any CMake build
// (it belongs to target/ if kept); build and run by hand, from the repository root:
//   T=target; F="-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard -std=c++17 -O2 -DNDEBUG
//     -ffunction-sections -fdata-sections -ffp-contract=off -fno-math-errno -fno-exceptions
//     -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -Ifirmware/include -I$T/include
//     -isystem /usr/include/eigen3"
//   arm-none-eabi-g++ $F tools/qp_solve/target/qp_icount.cpp firmware/src/qp_instances.cpp
//     $T/src/startup.cpp $T/src/semihosting.cpp $T/src/fatal_target.cpp $T/src/profile_target.cpp
//     -T $T/mps2_an500.ld --specs=nano.specs -nostartfiles -Wl,--gc-sections
//     -Wl,--wrap=malloc,--wrap=free,--wrap=_sbrk,--wrap=_Znwj,--wrap=_ZdlPv -lm -o qp_icount.elf
//   qemu-system-arm -M mps2-an500 -display none -monitor none -serial none -chardev stdio,id=shc
//     -semihosting-config enable=on,target=native,chardev=shc -icount shift=10,align=off,sleep=off
//     -kernel qp_icount.elf
#include <cstdint>
#include "ecodrive/qp/dense_qp.hpp"
#include "ecodrive_target/image.hpp"
#include "ecodrive_target/profile_target.hpp"
#include "ecodrive_target/semihosting.hpp"
using namespace ecodrive;
namespace {
qp::Problem<51, 200> P;
qp::Workspace<51, 200> W;
std::uint32_t rng = 12345U;
double urand() { rng = rng * 1664525U + 1013904223U; return static_cast<double>(rng >> 8) / 16777216.0; }
double nrand() { double s = 0.0; for (int i = 0; i < 12; ++i) s += urand(); return s - 6.0; }
void put(const char* s) { target::sh_write0(s); }
void putu(std::uint64_t v) { char b[24]; int i = 22; b[23] = 0; if (v == 0) b[i--] = '0'; while (v > 0) { b[i--] = static_cast<char>('0' + v % 10); v /= 10; } put(&b[i + 1]); }
constexpr int kN = 50, kM = 200;
void fixed() {
  P.n = kN; P.m = kM; P.H.setZero(); P.A.setZero();
  for (int i = 0; i < kN; ++i) for (int j = 0; j < kN; ++j) { const int k = i > j ? i : j; P.H(i, j) = 0.01 * (kN - k) + (i == j ? 1.0 : 0.0); }
  for (int i = 0; i < kM; ++i) { const int k = i % kN;
    if (i < kN) { for (int j = 0; j <= k; ++j) P.A(i, j) = 0.1; }
    else if (i < 2 * kN) { for (int j = 0; j <= k; ++j) P.A(i, j) = 0.01 * (k - j + 0.5); }
    else { for (int j = 0; j < kN; ++j) P.A(i, j) = 0.1 * nrand(); P.A(i, k) += 1.0; } }
}
Eigen::Matrix<double, 51, 1> xs, lb_m; Eigen::Matrix<double, 200, 1> lr_m;
void plant(int active) {
  for (int j = 0; j < kN; ++j) { xs(j) = nrand(); lb_m(j) = 0.0; P.lb(j) = xs(j) - 1.0 - urand(); P.ub(j) = xs(j) + 1.0 + urand(); }
  for (int i = 0; i < kM; ++i) { lr_m(i) = 0.0; const double ax = P.A.row(i).head(kN).dot(xs.head(kN));
    P.bl(i) = (i % 3 == 0) ? ax - 0.5 - urand() : -qp::kInf; P.bu(i) = ax + 0.5 + urand(); }
  int placed = 0;
  for (int guard = 0; placed < active && guard < 10000; ++guard) {
    const int id = static_cast<int>(urand() * (kN + kM)); const bool up = urand() < 0.5; const double mag = 0.5 + urand();
    if (id < kN) { if (lb_m(id) != 0.0) continue; if (up) { P.ub(id) = xs(id); lb_m(id) = mag; } else { P.lb(id) = xs(id); lb_m(id) = -mag; } }
    else { const int i = id - kN; if (lr_m(i) != 0.0) continue; const double ax = P.A.row(i).head(kN).dot(xs.head(kN));
      if (up) { P.bu(i) = ax; lr_m(i) = mag; } else { P.bl(i) = ax; lr_m(i) = -mag; } }
    ++placed; }
  for (int j = 0; j < kN; ++j) { double s = P.H.row(j).head(kN).dot(xs.head(kN)); for (int i = 0; i < kM; ++i) s += P.A(i, j) * lr_m(i); P.f(j) = -s - lb_m(j); }
}
std::uint64_t timed_solve(const qp::Settings& s, qp::Result& r) {
  const std::uint64_t t0 = target::profile_ticks(); r = qp::qp_solve(W, P, s); const std::uint64_t t1 = target::profile_ticks();
  return target::ticks_to_instructions(t1 - t0);
}
void report(const char* what, std::uint64_t ins, const qp::Result& r) {
  put(what); put(": "); putu(ins); put(" instructions, iterations "); putu(static_cast<std::uint64_t>(r.iterations)); put(", status "); put(qp::status_name(r.status)); put("\n");
}
}  // namespace
int ecodrive::target::image_main() noexcept {
  target::profile_init();
  fixed();
  plant(3);
  std::uint64_t t0 = target::profile_ticks();
  const qp::Status st = qp::qp_setup(W, P);
  std::uint64_t t1 = target::profile_ticks();
  put("setup: "); putu(target::ticks_to_instructions(t1 - t0)); put(" instructions, status "); put(qp::status_name(st)); put("\n");
  qp::Settings cold; cold.warm_start = false; qp::Settings warm;
  qp::Result r;
  for (int a = 0; a <= 5; ++a) { plant(a); const std::uint64_t ins = timed_solve(cold, r); put("cold, "); putu(static_cast<std::uint64_t>(a)); report(" planted active", ins, r); }
  plant(3); (void)timed_solve(cold, r);
  for (int j = 0; j < kN; ++j) P.f(j) += 0.01 * nrand();
  report("warm after small change of f", timed_solve(warm, r), r);
  report("warm, same data", timed_solve(warm, r), r);
  std::uint64_t worst_per_it = 0;
  for (int t = 0; t < 3; ++t) { plant(kN); const std::uint64_t ins = timed_solve(cold, r); report("cold vertex (50 active)", ins, r);
    const std::uint64_t per = ins / static_cast<std::uint64_t>(r.iterations > 0 ? r.iterations : 1); worst_per_it = per > worst_per_it ? per : worst_per_it; }
  put("worst instructions per iteration (vertex): "); putu(worst_per_it); put("\n");
  plant(kN); qp::Settings capped = cold; capped.max_iterations = 20;
  report("cold vertex capped at 20", timed_solve(capped, r), r);
  return 0;
}
