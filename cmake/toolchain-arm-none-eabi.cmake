# Cross toolchain for the ecodrive ECU target: Arm Cortex-M7 with the double-precision FPU
# (fpv5-d16, hard-float ABI), GNU Arm Embedded (arm-none-eabi-gcc 12) with newlib-nano.
# Usage: cmake -S . -B build/arm -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-arm-none-eabi.cmake
# (or the `arm-release` preset). The image runs on qemu-system-arm -M mps2-an500.

set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_AR arm-none-eabi-ar)
set(CMAKE_RANLIB arm-none-eabi-ranlib)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "objcopy of the cross toolchain")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "nm of the cross toolchain")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "size of the cross toolchain")

# The compiler check links a static library only (a full link would need _exit and a startup).
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Core and ABI. fpv5-d16 is the double-precision FPU: with fpv5-sp-d16 every double operation
# becomes a library call (about 35x the instructions).
set(ECODRIVE_ARM_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")

# Code generation shared by every target TU:
#  -ffp-contract=off   no fused multiply-add, so results equal the host's (x86-64 without FMA)
#                      bit for bit on the same inputs (see docs/target.md, "Equivalence").
#  -fno-math-errno     sqrt becomes vsqrt.f64 and pulls in neither errno nor data.
#  -fstack-usage -fcallgraph-info=su   .su/.ci files per object for the static stack bound.
set(ECODRIVE_ARM_CODEGEN_FLAGS
  "-ffunction-sections -fdata-sections -ffp-contract=off -fno-math-errno -fstack-usage -fcallgraph-info=su")

set(CMAKE_C_FLAGS_INIT "${ECODRIVE_ARM_CPU_FLAGS} ${ECODRIVE_ARM_CODEGEN_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT
  "${ECODRIVE_ARM_CPU_FLAGS} ${ECODRIVE_ARM_CODEGEN_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${ECODRIVE_ARM_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${ECODRIVE_ARM_CPU_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections")

# Find programs on the host, libraries/headers for the target; Eigen (header-only) is found
# with NO_CMAKE_FIND_ROOT_PATH by the top-level CMakeLists.txt.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# ctest runs target executables through qemu (semihosting on stdio, deterministic icount).
find_program(ECODRIVE_QEMU_ARM qemu-system-arm)
if(ECODRIVE_QEMU_ARM)
  set(CMAKE_CROSSCOMPILING_EMULATOR
    ${ECODRIVE_QEMU_ARM} -M mps2-an500 -display none -monitor none -serial none
    -chardev stdio,id=shc -semihosting-config enable=on,target=native,chardev=shc
    -icount shift=10,align=off,sleep=off -kernel)
endif()
