# libFuzzer targets of the CAN HAL (ECODRIVE_BUILD_FUZZ=ON, clang only). Run with
# tools/run_fuzz.sh. The HAL libraries get the sanitizer/coverage flags too.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ECODRIVE_BUILD_FUZZ needs clang++ (-DCMAKE_CXX_COMPILER=clang++)")
endif()
set(HAL_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -g -O1)
target_compile_options(ecodrive_hal PRIVATE ${HAL_FUZZ_FLAGS})
target_compile_options(ecodrive_hal_linux PRIVATE ${HAL_FUZZ_FLAGS})
# Anything else linking the instrumented libraries (e.g. can_seed_corpus) needs the runtimes.
target_link_options(ecodrive_hal INTERFACE -fsanitize=address,undefined)
foreach(name fuzz_can_rx fuzz_candump)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ecodrive_hal)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=all -g -O1)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
