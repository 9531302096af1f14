# Build options of ecodrive, one place.
option(ECODRIVE_BUILD_TESTS "Build the GoogleTest suite (host only)" ON)
option(ECODRIVE_BUILD_BENCHMARKS "Build the Google Benchmark programs (host only)" ON)
option(ECODRIVE_SANITIZE "Build host code with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(ECODRIVE_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
