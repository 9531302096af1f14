# Dense QP solver tests: solver behaviour (planted random QPs, degeneracy, infeasibility, warm
# start, caps, invalid input, soft rows), the no-heap guard, and the Maros-Meszaros subset with
# the QPS reader (host capacity 500 x 400 in static storage: Eigen's compile-time stack-size
# guard is lifted for that target only).
ecodrive_add_gtest(test_qp_solver SOURCES test_qp_solver.cpp LIBS ecodrive_firmware)
# Structured (integrator) rows against the dense solver (qp/integrator_rows.hpp).
ecodrive_add_gtest(test_qp_integrator_rows SOURCES test_qp_integrator_rows.cpp LIBS ecodrive_firmware)
ecodrive_add_gtest(test_qp_nomalloc SOURCES test_qp_nomalloc.cpp LIBS ecodrive_firmware)
ecodrive_add_gtest(test_qp_maros SOURCES test_qp_maros.cpp LIBS ecodrive_qps)
target_compile_definitions(test_qp_maros PRIVATE EIGEN_STACK_ALLOCATION_LIMIT=0)

# QPS reader hardening (sections, capacity, fixed format, duplicates, strict numbers) and the
# qp_solve command line (statuses, exit codes, options), on the regression inputs in qps/ (also
# the seeds of the QPS fuzz target, tools/qp_solve/fuzz).
set(ECODRIVE_TEST_QPS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/qps)
ecodrive_add_gtest(test_qps_reader SOURCES test_qps_reader.cpp LIBS ecodrive_qps ecodrive_parse)
target_compile_definitions(test_qps_reader PRIVATE ECODRIVE_TEST_QPS_DIR="${ECODRIVE_TEST_QPS_DIR}")
ecodrive_add_gtest(test_qp_solve_cli SOURCES test_qp_solve_cli.cpp LIBS ecodrive_parse)
target_compile_definitions(test_qp_solve_cli PRIVATE ECODRIVE_TEST_QPS_DIR="${ECODRIVE_TEST_QPS_DIR}"
  QP_SOLVE_EXE="$<TARGET_FILE:qp_solve>")
add_dependencies(test_qp_solve_cli qp_solve)

# libFuzzer target of the QPS reader and the solver behind it (tools/qp_solve/fuzz), 40 s with a
# corpus seeded from the Maros-Meszaros files and qps/ (tools/run_fuzz.sh): any crash, sanitizer
# report or invariant break fails. Built with clang in the fuzz build folder shared with hal_fuzz.
add_test(NAME qp_fuzz COMMAND ${PROJECT_SOURCE_DIR}/tools/run_fuzz.sh 40 fuzz_qps)
set_tests_properties(qp_fuzz PROPERTIES
  ENVIRONMENT "FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz"
  TIMEOUT 600 LABELS fuzz RESOURCE_LOCK ecodrive_fuzz_build)
