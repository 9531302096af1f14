# tools/target: host side of the ECU target checks (docs/target.md).
#
# ecu_replay runs the ECU step (target/common/ecu_step.cpp, the same source as the image) on the
# host over an input trace, and writes a demo input trace until the SIL records real ones.
# It links a scalar build of the firmware sources: with Eigen's SSE2 code paths the host sums
# dot products in a different order than the Cortex-M7 (no SIMD) and results differ in the last
# bits; without vectorisation and without FP contraction (the target's flags) the host replay
# equals the ECU image bit for bit. The regular ecodrive_firmware (SIL, tests, benchmarks) keeps
# the host's default, vectorised flags.
file(GLOB ECODRIVE_REPLAY_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/src/*.cpp)
list(REMOVE_ITEM ECODRIVE_REPLAY_FIRMWARE_SOURCES ${PROJECT_SOURCE_DIR}/firmware/src/fatal_host.cpp)
add_library(ecodrive_firmware_scalar STATIC ${ECODRIVE_REPLAY_FIRMWARE_SOURCES})
target_include_directories(ecodrive_firmware_scalar PUBLIC ${PROJECT_SOURCE_DIR}/firmware/include)
target_link_libraries(ecodrive_firmware_scalar PUBLIC Eigen3::Eigen ecodrive_fatal_host)
target_compile_definitions(ecodrive_firmware_scalar PUBLIC EIGEN_DONT_VECTORIZE)
target_compile_options(ecodrive_firmware_scalar PUBLIC -ffp-contract=off)
ecodrive_firmware_target(ecodrive_firmware_scalar)

add_executable(ecu_replay ecu_replay/ecu_replay.cpp ${PROJECT_SOURCE_DIR}/target/common/ecu_step.cpp
  ${PROJECT_SOURCE_DIR}/sil/lib/plant.cpp)
target_include_directories(ecu_replay PRIVATE ${PROJECT_SOURCE_DIR}/target/common ${PROJECT_SOURCE_DIR}/target/include
  ${PROJECT_SOURCE_DIR}/sil/include)
target_link_libraries(ecu_replay PRIVATE ecodrive_firmware_scalar ecodrive_parse)
ecodrive_firmware_target(ecu_replay)

# ecu_can_replay: the ECU core on a candump log through the image's mailbox CanPort and driver loop
# (ecu/ecu_replay.cpp, target/common/can_mailbox.cpp), compiled here against the scalar firmware
# (the ECU core's Controller must have the scalar build's layout and arithmetic).
file(GLOB ECODRIVE_REPLAY_ECU_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/ecu/*.cpp)
add_executable(ecu_can_replay ecu_can_replay/ecu_can_replay.cpp ${ECODRIVE_REPLAY_ECU_SOURCES}
  ${PROJECT_SOURCE_DIR}/target/common/can_mailbox.cpp)
target_include_directories(ecu_can_replay PRIVATE ${PROJECT_SOURCE_DIR}/ecu/include ${PROJECT_SOURCE_DIR}/target/common
  ${PROJECT_SOURCE_DIR}/target/include)
target_link_libraries(ecu_can_replay PRIVATE ecodrive_firmware_scalar ecodrive_hal_linux ecodrive_parse)
ecodrive_firmware_target(ecu_can_replay)

# Subfolders with a CMakeLists.txt are further host tools (record_traces: SIL-recorded traces).
ecodrive_add_child_directories()
