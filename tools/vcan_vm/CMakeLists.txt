# tools/vcan_vm: runner for a real SocketCAN vcan0 (qemu VM or native), see docs/vcan_vm.md.
# vcan_can_echo: the runner's self-test program. Statically linked (the VM's initramfs has no libc),
# so the directory-wide sanitizer flags (ECODRIVE_SANITIZE) are dropped for it.
add_executable(vcan_can_echo can_echo.c)
set_target_properties(vcan_can_echo PROPERTIES OUTPUT_NAME can_echo C_STANDARD 11 C_STANDARD_REQUIRED ON
  COMPILE_OPTIONS "" LINK_OPTIONS "")
target_compile_options(vcan_can_echo PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)
target_link_options(vcan_can_echo PRIVATE -static)
