// Reset and exception entry of the ECU image on mps2-an500 (Cortex-M7): vector table, FPU
// enable, .data copy, .bss clear, stack painting for the high-water mark, static constructors,
// then image_main(). Any fault ends the emulation with a named exit code (target/include/
// ecodrive_target/image.hpp) instead of hanging.

#include <cstdint>

#include "ecodrive_target/image.hpp"
#include "ecodrive_target/semihosting.hpp"

// Symbols of the linker script (target/mps2_an500.ld).
extern "C" {
extern std::uint32_t __stack_limit[];
extern std::uint32_t __stack_top[];
extern std::uint32_t __data_start[];
extern std::uint32_t __data_end[];
extern const std::uint32_t __data_load[];
extern std::uint32_t __bss_start[];
extern std::uint32_t __bss_end[];
using InitFn = void (*)();
extern const InitFn __preinit_array_start[];
extern const InitFn __preinit_array_end[];
extern const InitFn __init_array_start[];
extern const InitFn __init_array_end[];

[[noreturn]] void Reset_Handler();
[[noreturn]] void Fault_Handler();
}

namespace ecodrive::target {

// Pattern written into the unused stack before image_main; the first overwritten word from the bottom
// gives the high-water mark (stack_high_water_bytes).
constexpr std::uint32_t kStackPaint = 0xC5AC5AC5U;
// Bytes below the current stack pointer left unpainted while painting (the painter's own frame).
constexpr std::uintptr_t kPaintGuardBytes = 64U;

namespace {

// Address of a linker symbol as an integer (regions are walked by index, not by comparing
// pointers to different objects).
std::uintptr_t addr_of(const void* p) noexcept { return reinterpret_cast<std::uintptr_t>(p); }

// Number of 32-bit words between two linker symbols.
std::uintptr_t words_between(const void* begin, const void* end) noexcept {
  return (addr_of(end) - addr_of(begin)) / sizeof(std::uint32_t);
}

}  // namespace

std::uint32_t stack_high_water_bytes() noexcept {
  const std::uintptr_t words = words_between(__stack_limit, __stack_top);
  std::uintptr_t untouched = 0U;
  while ((untouched < words) && (__stack_limit[untouched] == kStackPaint)) { ++untouched; }
  return static_cast<std::uint32_t>((words - untouched) * sizeof(std::uint32_t));
}

std::uint32_t stack_reserved_bytes() noexcept {
  return static_cast<std::uint32_t>(words_between(__stack_limit, __stack_top) * sizeof(std::uint32_t));
}

}  // namespace ecodrive::target

namespace {

// Coprocessor access control register: CP10/CP11 full access enables the FPU.
volatile std::uint32_t* const kCpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88U);
constexpr std::uint32_t kCpacrFpuFullAccess = 0xFU << 20U;

std::uintptr_t addr_of_fn(const InitFn* table) noexcept { return reinterpret_cast<std::uintptr_t>(table); }

// Integer-only start-up work; noinline so that no FP instruction can be scheduled before the
// FPU is on.
[[gnu::noinline]] void init_memory() noexcept {
  using ecodrive::target::words_between;
  const std::uintptr_t data_words = words_between(__data_start, __data_end);
  for (std::uintptr_t i = 0U; i < data_words; ++i) { __data_start[i] = __data_load[i]; }
  const std::uintptr_t bss_words = words_between(__bss_start, __bss_end);
  for (std::uintptr_t i = 0U; i < bss_words; ++i) { __bss_start[i] = 0U; }
  // Paint the stack from its limit up to just below the current stack pointer.
  std::uint32_t marker = 0U;
  const std::uintptr_t sp_now = ecodrive::target::addr_of(&marker);
  const std::uintptr_t paint_end = sp_now - ecodrive::target::kPaintGuardBytes;
  const std::uintptr_t paint_words = words_between(__stack_limit, reinterpret_cast<const void*>(paint_end));
  for (std::uintptr_t i = 0U; i < paint_words; ++i) { __stack_limit[i] = ecodrive::target::kStackPaint; }
}

[[gnu::noinline]] void run_constructors() noexcept {
  const std::uintptr_t n_pre = (addr_of_fn(__preinit_array_end) - addr_of_fn(__preinit_array_start)) / sizeof(InitFn);
  for (std::uintptr_t i = 0U; i < n_pre; ++i) { __preinit_array_start[i](); }
  const std::uintptr_t n_init = (addr_of_fn(__init_array_end) - addr_of_fn(__init_array_start)) / sizeof(InitFn);
  for (std::uintptr_t i = 0U; i < n_init; ++i) { __init_array_start[i](); }
}

}  // namespace

extern "C" [[noreturn]] void Reset_Handler() {
  *kCpacr = *kCpacr | kCpacrFpuFullAccess;
  asm volatile("dsb\n\tisb" ::: "memory");
  init_memory();
  run_constructors();
  const int rc = ecodrive::target::image_main();
  ecodrive::target::sh_exit(rc);
}

extern "C" [[noreturn]] void Fault_Handler() {
  ecodrive::target::sh_write0("ecodrive-target: FAULT (hard fault, bus fault, usage fault or unexpected IRQ)\n");
  ecodrive::target::sh_exit(static_cast<int>(ecodrive::target::ImageExit::kFault));
}

using Vector = void (*)();
constexpr unsigned kVectorCount = 16U + 32U;  // core exceptions + the board's external IRQs

// Initial stack pointer followed by the exception vectors (Armv7-M vector table).
struct VectorTable {
  // cppcheck-suppress unusedStructMember ; read by the core at reset, not by code
  const void* initial_sp;
  Vector entries[kVectorCount - 1U];
};

namespace {

constexpr VectorTable make_vectors() {
  VectorTable t{__stack_top, {}};
  t.entries[0] = &Reset_Handler;
  for (unsigned i = 1U; i < (kVectorCount - 1U); ++i) { t.entries[i] = &Fault_Handler; }
  return t;
}

// The vector table at flash address 0 (section kept by the linker script).
[[gnu::section(".isr_vector"), gnu::used]] const VectorTable g_vector_table = make_vectors();

}  // namespace
