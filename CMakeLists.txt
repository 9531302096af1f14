cmake_minimum_required(VERSION 3.25)
project(ecodrive VERSION 0.1.0 LANGUAGES C CXX)

# ecodrive: eco-driving controller firmware accounting for interactive cut-in vehicles,
# plus the software-in-the-loop harness that exercises it. See README.md.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(EcodriveOptions)
include(EcodriveWarnings)
include(EcodriveSubdirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE NO_CMAKE_FIND_ROOT_PATH)

add_subdirectory(firmware)
add_subdirectory(hal)

# The ECU application (ecu/): its core builds for the host and the Cortex-M7 image alike.
add_subdirectory(ecu)

if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(sil)
  add_subdirectory(tools)
  if(ECODRIVE_BUILD_TESTS)
    enable_testing()
    find_package(GTest REQUIRED)
    add_subdirectory(tests)
  endif()
  if(ECODRIVE_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
    add_subdirectory(bench)
  endif()
else()
  add_subdirectory(target)
endif()
