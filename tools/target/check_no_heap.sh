#!/usr/bin/env bash
# No-heap proof 2 (post-link): fail when an ELF image defines or references any allocator,
# operator new/delete, _sbrk or exception allocation/throw. Usage: check_no_heap.sh <nm> <elf>
set -euo pipefail
nm_tool=${1:?usage: check_no_heap.sh <nm> <elf>}
elf=${2:?usage: check_no_heap.sh <nm> <elf>}
pattern='^(_?_?(malloc|free|calloc|realloc|memalign|aligned_alloc|posix_memalign|valloc|pvalloc)(_r)?|_sbrk(_r)?|sbrk|_Zn[wa][jmy].*|_Zd[la]Pv.*|__cxa_allocate_exception|__cxa_free_exception|__cxa_throw|__cxa_rethrow|__wrap_.*|_malloc_r|_free_r|_calloc_r|_realloc_r|_mallinfo_r|__malloc_.*)$'
found=$("$nm_tool" "$elf" | awk '{print $NF}' | grep -E "$pattern" | sort -u || true)
if [[ -n "$found" ]]; then
  echo "check_no_heap: FAIL: $elf refers to heap/exception symbols:" >&2
  echo "$found" | sed 's/^/  /' >&2
  exit 1
fi
echo "check_no_heap: OK: $(basename "$elf") has no heap or exception-allocation symbols"
