#!/usr/bin/env bash
# check_m7_build.sh: compile the target-independent HAL (hal/src/*.cpp + the generated codec) for
# the Cortex-M7 with the firmware flags, link it into one relocatable object and check that it
# references no heap, exception, stdio or OS symbol.
# Usage: check_m7_build.sh <repo> <generated-dir> <work-dir>
set -euo pipefail
repo="$1"; gen="$2"; work="$3"
cxx="${ARM_CXX:-arm-none-eabi-g++}"
mkdir -p "$work"
flags=(-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard -std=c++17 -O2
       -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics
       -fno-use-cxa-atexit -fno-math-errno
       -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wdouble-promotion -Werror
       -I"$repo/hal/include" -I"$gen")
objs=()
for src in "$repo"/hal/src/*.cpp "$gen/messages.cpp"; do
  obj="$work/$(basename "$src" .cpp).o"
  "$cxx" "${flags[@]}" -c "$src" -o "$obj"
  objs+=("$obj")
done
"$cxx" -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard -nostdlib -r "${objs[@]}" \
  -o "$work/ecodrive_hal_m7.o"
undef="$(arm-none-eabi-nm -u "$work/ecodrive_hal_m7.o" | awk '{print $2}' | sort -u)"
echo "undefined symbols of the HAL on the M7:"; echo "$undef" | sed 's/^/  /'
bad="$(echo "$undef" | grep -E '^(malloc|free|calloc|realloc|_sbrk|_Zn[wa]|_Zd[la]|__cxa_|printf|puts|fopen|__assert|abort|_write|socket|__errno)' || true)"
if [[ -n "$bad" ]]; then
  echo "check_m7_build: forbidden symbols: $bad" >&2
  exit 1
fi
arm-none-eabi-size -A "$work/ecodrive_hal_m7.o" | awk '$1 ~ /^\.text/ {t += $2} $1 ~ /^\.rodata/ {r += $2}
  $1 ~ /^\.(data|bss)/ {d += $2} END {printf "  text %d, rodata %d, data+bss %d bytes\n", t, r, d}'
echo "check_m7_build: ok"
