# Dense QP solver tests: solver behaviour (planted random QPs, degeneracy, infeasibility, warm
# start, caps, invalid input, soft rows), the no-heap guard, and the Maros-Meszaros subset with
# the QPS reader (host capacity 500 x 400 in static storage: Eigen's compile-time stack-size
# guard is lifted for that target only).
ecodrive_add_gtest(test_qp_solver SOURCES test_qp_solver.cpp LIBS ecodrive_firmware)
ecodrive_add_gtest(test_qp_nomalloc SOURCES test_qp_nomalloc.cpp LIBS ecodrive_firmware)
ecodrive_add_gtest(test_qp_maros SOURCES test_qp_maros.cpp LIBS ecodrive_qps)
target_compile_definitions(test_qp_maros PRIVATE EIGEN_STACK_ALLOCATION_LIMIT=0)
