# hal/: CAN message set (ecodrive.dbc), generated codec, E2E protection, receiver validation and
# CAN ports.
#   ecodrive_hal       target-independent, heap/exception/RTTI-free, firmware flags; builds for the
#                      Cortex-M7 too (no OS headers).
#   ecodrive_hal_linux host only: SocketCAN backend, in-process bus, candump log files/replay.
# The codec (messages.hpp/.cpp) is generated from the DBC at build time by tools/dbc/dbc_codegen.py.

set(ECODRIVE_PYTHON /usr/bin/python3 CACHE FILEPATH "Python used by build-time generators")
set(ECODRIVE_DBC ${CMAKE_CURRENT_SOURCE_DIR}/ecodrive.dbc)
set(ECODRIVE_DBC_TOOLS ${PROJECT_SOURCE_DIR}/tools/dbc)
set(HAL_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_custom_command(
  OUTPUT ${HAL_GEN_DIR}/ecodrive_hal/messages.hpp ${HAL_GEN_DIR}/messages.cpp
  COMMAND ${ECODRIVE_PYTHON} ${ECODRIVE_DBC_TOOLS}/dbc_codegen.py ${ECODRIVE_DBC} ${HAL_GEN_DIR}
  DEPENDS ${ECODRIVE_DBC} ${ECODRIVE_DBC_TOOLS}/dbc_codegen.py ${ECODRIVE_DBC_TOOLS}/dbc.py
  COMMENT "Generating the CAN codec from ecodrive.dbc"
  VERBATIM)

add_library(ecodrive_hal STATIC
  src/signal.cpp
  src/e2e.cpp
  src/e2e_sm.cpp
  src/secoc.cpp
  src/tx.cpp
  src/receiver.cpp
  src/candump.cpp
  src/can_port.cpp
  ${HAL_GEN_DIR}/messages.cpp)
target_include_directories(ecodrive_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${HAL_GEN_DIR})
ecodrive_firmware_target(ecodrive_hal)

# The mbedtls backend of the MAC seam (hal/crypto/): the host links Debian's libmbedcrypto
# (tools/install_deps.sh build), the Cortex-M7 image the library built from Debian's source
# package (target/mbedtls/, defines the target ecodrive_mbedcrypto).
if(CMAKE_CROSSCOMPILING)
  include(${PROJECT_SOURCE_DIR}/target/mbedtls/mbedcrypto.cmake)
  set(ECODRIVE_MBEDCRYPTO ecodrive_mbedcrypto)
else()
  find_path(ECODRIVE_MBEDTLS_INCLUDE mbedtls/cmac.h)
  # The static archive: ecu and sil link statically for the vcan VM.
  find_library(ECODRIVE_MBEDCRYPTO_LIB NAMES libmbedcrypto.a mbedcrypto)
  if(NOT ECODRIVE_MBEDTLS_INCLUDE OR NOT ECODRIVE_MBEDCRYPTO_LIB)
    message(FATAL_ERROR "mbedtls not found: run tools/install_deps.sh build (libmbedtls-dev)")
  endif()
  add_library(ecodrive_mbedcrypto INTERFACE)
  target_include_directories(ecodrive_mbedcrypto SYSTEM INTERFACE ${ECODRIVE_MBEDTLS_INCLUDE})
  target_link_libraries(ecodrive_mbedcrypto INTERFACE ${ECODRIVE_MBEDCRYPTO_LIB})
  set(ECODRIVE_MBEDCRYPTO ecodrive_mbedcrypto)
endif()
if(TARGET ${ECODRIVE_MBEDCRYPTO})
  add_library(ecodrive_hal_crypto STATIC crypto/mbedtls_mac.cpp)
  target_include_directories(ecodrive_hal_crypto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/crypto/include)
  target_link_libraries(ecodrive_hal_crypto PUBLIC ecodrive_hal ${ECODRIVE_MBEDCRYPTO})
  ecodrive_firmware_target(ecodrive_hal_crypto)
endif()

if(NOT CMAKE_CROSSCOMPILING)
  add_library(ecodrive_hal_linux STATIC
    linux/socketcan.cpp
    linux/rx_drain.cpp
    linux/inproc_bus.cpp
    linux/candump_file.cpp
    linux/key_file.cpp)
  target_include_directories(ecodrive_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/linux/include)
  target_link_libraries(ecodrive_hal_linux PUBLIC ecodrive_hal ecodrive_hal_crypto)
  target_compile_options(ecodrive_hal_linux PRIVATE ${ECODRIVE_HOST_WARNINGS} -Wconversion -Werror)

  # Self-test of the SocketCAN backend against a real (v)can interface; statically linked so the
  # vcan VM (tools/vcan_vm) can run it. Usage: can_selftest <ifname>
  add_executable(can_selftest apps/can_selftest.cpp)
  target_link_libraries(can_selftest PRIVATE ecodrive_hal_linux)
  target_compile_options(can_selftest PRIVATE ${ECODRIVE_HOST_WARNINGS} -Werror)
  if(NOT ECODRIVE_SANITIZE AND NOT ECODRIVE_BUILD_FUZZ)
    target_link_options(can_selftest PRIVATE -static)  # sanitizer runtimes cannot link statically
  endif()

  # Writes the fuzz seed corpus and a sample candump log from encoded frames.
  add_executable(can_seed_corpus apps/can_seed_corpus.cpp)
  target_link_libraries(can_seed_corpus PRIVATE ecodrive_hal_linux)
  target_compile_options(can_seed_corpus PRIVATE ${ECODRIVE_HOST_WARNINGS} -Werror)

  option(ECODRIVE_BUILD_FUZZ "Build the libFuzzer targets of the CAN HAL (needs clang)" OFF)
  if(ECODRIVE_BUILD_FUZZ)
    add_subdirectory(fuzz)
  endif()
endif()
