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
