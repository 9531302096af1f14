# The attack suite (docs/can.md, threat model): attacks through the CAN path on the in-process bus.
# ctest label `attack`; tools/run_attacks.sh runs it together with the VM attacks (clock steps,
# real-time babble) and prints the combined table.
add_executable(attack_suite attack_suite.cpp attacks.cpp)
target_link_libraries(attack_suite PRIVATE ecodrive_sil_can)
target_compile_options(attack_suite PRIVATE ${ECODRIVE_HOST_WARNINGS} -Werror)
add_test(NAME attack_suite COMMAND attack_suite)
set_tests_properties(attack_suite PROPERTIES LABELS "attack" TIMEOUT 900)

# The real-time attacks in the vcan VM: wall-clock steps (date -s) and babble at 50 % bus load on
# top of the DBC's traffic (tools/vcan_vm/realtime_attack.sh; skipped, exit 77, only when the VM
# cannot boot). They assert zero fallback steps, overruns and kernel drops: the guest runs on
# instruction-count time (qemu -icount, host load cannot make its deadlines late), and RUN_SERIAL
# keeps ctest from starting anything beside them (the VM's single TCG thread wants a host core).
if(NOT ECODRIVE_SANITIZE)
  foreach(kind clock babble)
    add_test(NAME attack_vm.${kind}
      COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan_vm/realtime_attack.sh ${kind} --build ${PROJECT_BINARY_DIR}
              --out ${CMAKE_CURRENT_BINARY_DIR}/vm_${kind})
    set_tests_properties(attack_vm.${kind} PROPERTIES LABELS "vm;attack" SKIP_RETURN_CODE 77 TIMEOUT 900
                         RESOURCE_LOCK vcan_vm RUN_SERIAL TRUE)
  endforeach()
endif()
