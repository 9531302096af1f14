#!/usr/bin/env bash
# probe.sh: say which SocketCAN transport this machine offers for run_in_vm.sh.
# Prints exactly one line on stdout:
#   "native vcan"  this kernel has vcan: vcan0 exists, or a vcan interface can be created here
#   "vm vcan"      no native vcan, but qemu-system-x86_64 and the cached Debian kernel/busybox are
#                  ready (the first probe downloads them with apt-get download, see docs/vcan_vm.md)
#   "none"         neither (the reason goes to stderr)
# Exit status: 0 = a transport is available (native or vm), 1 = none, 2 = bad arguments.
# Options:
#   --native-only  exit 0 only for "native vcan" (1 otherwise); used by run_in_vm.sh --auto
#   --quick        never download: "vm vcan" only if the VM cache is already prepared
#   --boot         also boot the VM once and check that vcan0 is up inside (about 10 s)
set -uo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"; readonly HERE
REPO="$(cd "$HERE/../.." && pwd)"; readonly REPO
readonly CACHE="${VCAN_VM_CACHE:-$REPO/build/vm-cache}"
native_only=0; quick=0; boot=0
for a in "$@"; do
  case "$a" in
    --native-only) native_only=1 ;;
    --quick) quick=1 ;;
    --boot) boot=1 ;;
    *) echo "probe.sh: unknown argument '$a'" >&2; exit 2 ;;
  esac
done

# native_vcan: true if vcan0 exists, or a throw-away vcan interface can be created (and deleted).
native_vcan() {
  [[ -e /sys/class/net/vcan0 ]] && return 0
  command -v ip >/dev/null || return 1
  local probe="vcanprobe$$"
  probe="${probe:0:15}"
  if ip link add dev "$probe" type vcan 2>/dev/null; then
    ip link del dev "$probe" 2>/dev/null
    return 0
  fi
  return 1
}

if native_vcan; then echo "native vcan"; exit 0; fi
if [[ "$native_only" == 1 ]]; then echo "none"; echo "probe.sh: no native vcan" >&2; exit 1; fi

if ! command -v qemu-system-x86_64 >/dev/null; then
  "$REPO/tools/install_deps.sh" vm >&2 || true
fi
if ! command -v qemu-system-x86_64 >/dev/null; then
  echo "none"; echo "probe.sh: no native vcan and no qemu-system-x86_64 (tools/install_deps.sh vm)" >&2
  exit 1
fi
if [[ ! -f "$CACHE/base/READY" ]]; then
  if [[ "$quick" == 1 ]]; then
    echo "none"; echo "probe.sh: VM cache $CACHE not prepared (run without --quick once)" >&2; exit 1
  fi
  if ! "$HERE/run_in_vm.sh" --prepare >/dev/null; then
    echo "none"; echo "probe.sh: cannot prepare the VM cache (see the error above)" >&2; exit 1
  fi
fi
if [[ "$boot" == 1 ]]; then
  tmp="$(mktemp -d "${TMPDIR:-/tmp}/vcan_probe.XXXXXX")"
  "$HERE/run_in_vm.sh" --quiet --timeout 180 --out "$tmp/out" -- \
    'ip link show vcan0 | grep -q ",UP"' >/dev/null
  rc=$?
  rm -rf "$tmp"
  if [[ "$rc" != 0 ]]; then
    echo "none"; echo "probe.sh: the VM booted but vcan0 was not up inside (status $rc)" >&2; exit 1
  fi
fi
echo "vm vcan"
exit 0
