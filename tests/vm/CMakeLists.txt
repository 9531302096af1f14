# Tests of the vcan runner (tools/vcan_vm). Each case boots the qemu VM once (about 5-15 s on this
# machine; TCG, no KVM), except bad_input (no boot) and native (uses the host's vcan if any).
# Select them with `ctest -L vm`; exclude them with `ctest -LE vm`.
set(VCAN_VM_DIR ${PROJECT_SOURCE_DIR}/tools/vcan_vm)
foreach(case can_echo exit_status out_max timeout bad_input native)
  add_test(NAME vcan_vm.${case}
    COMMAND bash ${VCAN_VM_DIR}/selftest.sh ${case} --can-echo $<TARGET_FILE:vcan_can_echo>
            --work ${CMAKE_CURRENT_BINARY_DIR}/${case})
  # RESOURCE_LOCK: one VM at a time (2 shared cores); the cache is also flock-protected.
  set_tests_properties(vcan_vm.${case} PROPERTIES TIMEOUT 900 LABELS "vm" RESOURCE_LOCK vcan_vm)
endforeach()

# The HAL's SocketCAN backend against a real vcan0 (hal/apps/can_selftest: filters, send/receive,
# timestamps, error and bus-state handling, reopen; prints 'N passed, N failed'). Needs the static
# build of can_selftest, which sanitizer builds do not make: registered only without them.
if(NOT ECODRIVE_SANITIZE)
  add_test(NAME vcan_vm.hal_socketcan_selftest
    COMMAND ${VCAN_VM_DIR}/run_in_vm.sh --bin $<TARGET_FILE:can_selftest> --clean
            --out ${CMAKE_CURRENT_BINARY_DIR}/hal_socketcan_selftest -- "can_selftest vcan0 \$OUT_DIR")
  set_tests_properties(vcan_vm.hal_socketcan_selftest PROPERTIES TIMEOUT 900 LABELS "vm" RESOURCE_LOCK vcan_vm)
endif()
