# CAN HAL tests: codec, DBC tables, E2E, receiver, in-process bus, candump logs, SocketCAN logic.
ecodrive_add_gtest(hal_codec_test SOURCES test_codec.cpp LIBS ecodrive_hal)
ecodrive_add_gtest(hal_dbc_tables_test SOURCES test_dbc_tables.cpp LIBS ecodrive_hal)
target_compile_definitions(hal_dbc_tables_test PRIVATE
  ECODRIVE_DBC_PATH="${PROJECT_SOURCE_DIR}/hal/ecodrive.dbc")
ecodrive_add_gtest(hal_e2e_test SOURCES test_e2e.cpp LIBS ecodrive_hal_linux)
ecodrive_add_gtest(hal_receiver_test SOURCES test_receiver.cpp LIBS ecodrive_hal_linux)
ecodrive_add_gtest(hal_secoc_test SOURCES test_secoc.cpp LIBS ecodrive_hal_linux)
ecodrive_add_gtest(hal_linux_test SOURCES test_inproc_bus.cpp test_candump.cpp test_socketcan.cpp test_rx_drain.cpp
  test_bus_integration.cpp
  LIBS ecodrive_hal_linux)

# Bus load of the DBC at its bit rate, worst-case bit stuffing; fails above 30 %.
add_test(NAME hal_busload
  COMMAND ${ECODRIVE_PYTHON} ${PROJECT_SOURCE_DIR}/tools/dbc/busload.py
          ${PROJECT_SOURCE_DIR}/hal/ecodrive.dbc --max-load 0.30)

# The target-independent HAL builds for the Cortex-M7 with the firmware flags and links no heap,
# exceptions, stdio or OS symbols.
find_program(ECODRIVE_ARM_CXX arm-none-eabi-g++)
if(ECODRIVE_ARM_CXX)
  add_test(NAME hal_cortex_m7_build
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_m7_build.sh ${PROJECT_SOURCE_DIR}
            ${PROJECT_BINARY_DIR}/hal/generated ${CMAKE_CURRENT_BINARY_DIR}/m7)
  # Needs the generated codec: run after the host library has been built.
  set_tests_properties(hal_cortex_m7_build PROPERTIES
    ENVIRONMENT "ARM_CXX=${ECODRIVE_ARM_CXX}" REQUIRED_FILES ${PROJECT_BINARY_DIR}/hal/generated/messages.cpp)
endif()

# The DBC reader/generator reject bad definitions (overlap, outside payload, unrepresentable
# range, unknown unit, multiplexing, missing E2E fields, short frames) with a named error.
add_test(NAME hal_dbc_codegen_rejects_bad_dbc
  COMMAND ${ECODRIVE_PYTHON} ${PROJECT_SOURCE_DIR}/tools/dbc/test_dbc_codegen.py
          ${PROJECT_SOURCE_DIR}/hal/ecodrive.dbc)

# libFuzzer targets of the frame decoder / E2E checker and the candump parser, for a fixed time
# each with corpora seeded from encoded frames and candump lines (tools/run_fuzz.sh): any crash,
# sanitizer report or invariant break fails. Built with clang in its own build folder.
add_test(NAME hal_fuzz COMMAND ${PROJECT_SOURCE_DIR}/tools/run_fuzz.sh 45 fuzz_can_rx fuzz_candump)
set_tests_properties(hal_fuzz PROPERTIES
  ENVIRONMENT "FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz"
  TIMEOUT 600 LABELS fuzz RESOURCE_LOCK ecodrive_fuzz_build)
