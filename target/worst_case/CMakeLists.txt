# Worst-case probe image (docs/target.md, "Worst case by construction"): instructions of one MPC
# QP solve driven to its iteration cap and of the leader-follower game on its all-pairs scenes,
# measured on qemu by tools/target/run_sil_trace_checks.sh. Built on demand only.
ecodrive_ecu_image(ecu_worst_case_probe SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/worst_case_probe.cpp
  LIBS ecodrive_firmware)
ecodrive_firmware_target(ecu_worst_case_probe)
set_target_properties(ecu_worst_case_probe PROPERTIES EXCLUDE_FROM_ALL ON)
