# The CAN path: ECU core, SIL over the in-process bus, tables through CAN, fault injection,
# and the full SIL over real vcan in the VM (tools/run_sil_vcan.sh).
ecodrive_add_gtest(test_ecu_core SOURCES test_ecu_core.cpp LIBS ecodrive_sil_can)
ecodrive_add_gtest(test_can_tables SOURCES test_can_tables.cpp LIBS ecodrive_sil_can)
ecodrive_add_gtest(test_can_faults SOURCES test_can_faults.cpp LIBS ecodrive_sil_can)
ecodrive_add_gtest(test_scenario_files SOURCES test_scenario_files.cpp LIBS ecodrive_sil_can)
target_compile_definitions(test_scenario_files PRIVATE ECODRIVE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sil/scenarios")

# Full SIL over vcan inside the qemu VM (skipped, exit 77, only when the VM cannot boot).
add_test(NAME sil_vcan_vm
         COMMAND ${PROJECT_SOURCE_DIR}/tools/run_sil_vcan.sh --mode vm --build ${PROJECT_BINARY_DIR} --check
                 --out ${CMAKE_CURRENT_BINARY_DIR}/sil_vcan_vm)
set_tests_properties(sil_vcan_vm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS "vm" RESOURCE_LOCK vcan_vm)
