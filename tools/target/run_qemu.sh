#!/usr/bin/env bash
# Run an ECU image on qemu's mps2-an500 (Cortex-M7) with semihosting on stdout and deterministic
# instruction counting (-icount shift=10: 1 instruction = 1.024 us of virtual time).
# Usage: run_qemu.sh <image.elf> [semihosting args...]   (the image sees "<image> args...")
# Exit status: the image's (SYS_EXIT_EXTENDED); 124 when the run exceeds ECODRIVE_QEMU_TIMEOUT s.
set -euo pipefail
elf=${1:?usage: run_qemu.sh <image.elf> [args...]}
shift
sh_args="enable=on,target=native,chardev=shc,arg=$(basename "$elf")"
for a in "$@"; do
  [[ "$a" != *,* && "$a" != *" "* ]] || { echo "run_qemu: argument '$a' may not contain ',' or ' '" >&2; exit 2; }
  sh_args+=",arg=$a"
done
exec timeout "${ECODRIVE_QEMU_TIMEOUT:-300}" qemu-system-arm -M mps2-an500 -display none -monitor none \
  -serial none -chardev stdio,id=shc -semihosting-config "$sh_args" \
  -icount shift=10,align=off,sleep=off -kernel "$elf"
