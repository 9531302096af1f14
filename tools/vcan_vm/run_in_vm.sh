#!/usr/bin/env bash
# run_in_vm.sh: run a shell command next to a real SocketCAN vcan0 interface, either inside a small
# qemu VM (Debian's kernel + busybox initramfs; for hosts whose kernel has no CAN) or natively.
# See docs/vcan_vm.md.
#
# Usage:
#   run_in_vm.sh [options] --out DIR -- COMMAND...
#   run_in_vm.sh --prepare            # only download/extract/cache the VM pieces, then exit
# Options:
#   --bin PATH        statically linked x86-64 executable, put on PATH inside (repeatable)
#   --file PATH       data file or directory, copied into the working directory (repeatable)
#   --out DIR         host folder that receives every file COMMAND leaves in $OUT_DIR (= ./out,
#                     /out in the VM), plus console.log and run_info.txt; must be empty or absent
#   --clean           empty DIR first instead of refusing a non-empty DIR
#   --timeout SEC     hard wall-clock limit of the VM or native command (default 1200); then killed
#   --native          run COMMAND directly on this host (needs vcan0 or the rights to create it)
#   --auto            --native if this host has vcan, else the VM
#   --smp N           vCPUs of the VM (default 1; the build machine is shared)
#   --mem MB          VM memory (default 512); the initramfs, binaries and $OUT_DIR live in it
#   --out-max MB      size of the (sparse) result disk: limit of the gzipped $OUT_DIR (default 1024)
#   --accel A         tcg (default) or kvm
#   --icount SHIFT    tcg: guest time from the instruction count, 2^SHIFT ns per instruction
#                     (-icount shift=SHIFT,sleep=off): the guest's clocks stop while the host
#                     deschedules qemu, so host load cannot make guest deadlines late (default off)
#   --iface NAME      CAN interface(s) to create (default vcan0; repeatable)
#   --quiet           do not echo the console live (it is still saved in DIR/console.log)
#   --bzimage         boot the compressed bzImage instead of the cached PVH vmlinux (slower)
#   --keep            keep the temporary run folder (initramfs, raw logs) and print its path
# COMMAND is one shell command line (several words are joined with spaces), run by busybox sh in
# the VM with cwd a writable folder holding the --file copies, the --bin binaries on PATH and
# OUT_DIR set. Exit status: COMMAND's own status; 124 = wall-clock limit hit; 125 = the runner
# failed (bad arguments, no kernel/busybox, VM did not come up, results unreadable).
# Environment: VCAN_VM_CACHE (default <repo>/build/vm-cache), VCAN_VM_MODULES (extra modules).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"; readonly HERE
REPO="$(cd "$HERE/../.." && pwd)"; readonly REPO
readonly CACHE="${VCAN_VM_CACHE:-$REPO/build/vm-cache}"
readonly RC_TIMEOUT=124
readonly RC_RUNNER=125
# Kernel modules the guest loads (dependencies are resolved from the modules' own .modinfo).
# virtio_pci + virtio_blk: the result disk that carries $OUT_DIR back to the host.
readonly MODULES="can can-raw can-bcm can-dev vcan virtio_pci virtio_blk ${VCAN_VM_MODULES:-}"
readonly MARK="VCANVM"

die() { echo "run_in_vm: error: $*" >&2; exit "$RC_RUNNER"; }
note() { [[ "${QUIET:-0}" == 1 ]] || echo "run_in_vm: $*" >&2; }
usage() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//' >&2; exit "$RC_RUNNER"; }

# ------------------------------------------------------------------------------------------------
# Cache: $CACHE/debs (the two .deb files), $CACHE/base/{vmlinuz,base.cpio.gz,READY}
# ------------------------------------------------------------------------------------------------

# is_static ELF: true when the file is an x86-64 ELF executable without a program interpreter.
is_static() {
  local f="$1" hdr
  hdr="$(readelf -h "$f" 2>/dev/null)" || return 1
  grep -q 'X86-64' <<<"$hdr" || return 1
  ! readelf -l "$f" 2>/dev/null | grep -q 'Requesting program interpreter'
}

# modinfo_field KO FIELD: one field of a module's .modinfo section (no kmod needed).
modinfo_field() {
  LC_ALL=C tr '\0' '\n' <"$1" | LC_ALL=C grep -a -m1 "^$2=" | cut -d= -f2- || true
}

# newest_deb GLOB: newest cached .deb matching GLOB (the linux-image-amd64 meta package excluded).
newest_deb() {
  local f
  for f in "$CACHE"/debs/$1; do
    if [[ -f "$f" && "$f" != */linux-image-amd64_* ]]; then printf '%s\n' "$f"; fi
  done | sort -V | tail -n1
}

# fetch_debs: make sure $CACHE/debs holds a linux-image-*-amd64 and a busybox-static deb.
fetch_debs() {
  mkdir -p "$CACHE/debs"
  local kdeb bdeb
  kdeb="$(newest_deb 'linux-image-*-amd64_*.deb')"
  bdeb="$(newest_deb 'busybox-static_*.deb')"
  if [[ -n "$kdeb" && -n "$bdeb" ]]; then return 0; fi
  command -v apt-get >/dev/null || die "no cached debs in $CACHE/debs and no apt-get to download them"
  local want=()
  if [[ -z "$kdeb" ]]; then
    local kpkg
    kpkg="$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')"
    [[ -n "$kpkg" ]] || die "apt does not know linux-image-amd64 (run apt-get update?); or put a
  linux-image-<version>-amd64_*.deb into $CACHE/debs by hand"
    want+=("$kpkg")
  fi
  [[ -n "$bdeb" ]] || want+=(busybox-static)
  note "downloading ${want[*]} into $CACHE/debs (one time; later runs are offline)"
  if ! (cd "$CACHE/debs" && apt-get download "${want[@]}" >"$CACHE/debs/apt.log" 2>&1); then
    sed 's/^/  apt: /' "$CACHE/debs/apt.log" >&2
    die "cannot download ${want[*]} with apt-get download (offline? no Debian mirror?).
  Copy the .deb files into $CACHE/debs by hand (apt-get download ${want[*]} on a connected box)"
  fi
}

# prepare_cache: extract kernel, CAN modules (with dependencies) and busybox into $CACHE/base.
prepare_cache() {
  mkdir -p "$CACHE"
  exec 9>"$CACHE/.lock"
  flock 9   # concurrent runs (ctest -j) must not build the cache twice
  if [[ -f "$CACHE/base/READY" && -f "$CACHE/base/vmlinuz" && -f "$CACHE/base/base.cpio.gz" ]] &&
     [[ "$(sed -n 's/^modules=//p' "$CACHE/base/READY")" == "$(echo $MODULES)" ]]; then
    exec 9>&-; return 0
  fi
  fetch_debs
  local kdeb bdeb tmp
  kdeb="$(newest_deb 'linux-image-*-amd64_*.deb')"
  bdeb="$(newest_deb 'busybox-static_*.deb')"
  note "extracting $(basename "$kdeb") and $(basename "$bdeb")"
  tmp="$(mktemp -d "$CACHE/prep.XXXXXX")"
  # Only the pieces we need: the kernel image and the CAN module trees (a full extract is ~400 MB).
  dpkg-deb --fsys-tarfile "$kdeb" | tar -x -C "$tmp" --wildcards './boot/vmlinuz-*' \
    './lib/modules/*/kernel/net/can/*' './lib/modules/*/kernel/drivers/net/can/*' \
    './lib/modules/*/kernel/drivers/virtio/*' './lib/modules/*/kernel/drivers/block/virtio_blk.ko' ||
    die "cannot extract $kdeb (corrupt download? delete it and rerun)"
  dpkg-deb -x "$bdeb" "$tmp/bb" || die "cannot extract $bdeb"
  local vmlinuz kver
  vmlinuz="$(ls "$tmp"/boot/vmlinuz-* | head -n1)"
  kver="${vmlinuz##*/vmlinuz-}"
  is_static "$tmp/bb/bin/busybox" || die "busybox in $bdeb is not a static x86-64 binary"

  # Resolve module dependencies (depth-first, dependencies first); bounded by the module count.
  declare -A path=() done_=()
  local ko name order=()
  while IFS= read -r ko; do
    name="$(basename "$ko")"; name="${name%.ko*}"
    path["$name"]="$ko"; path["${name//-/_}"]="$ko"
  done < <(find "$tmp/lib/modules" -name '*.ko*' -type f)
  visit() {
    local m="$1" dep
    [[ -n "${done_[${m//-/_}]:-}" ]] && return 0   # the kernel treats - and _ alike
    [[ -n "${path[$m]:-}" ]] || die "kernel module '$m' not found in the CAN/virtio trees of $kdeb"
    done_["${m//-/_}"]=1
    for dep in $(modinfo_field "${path[$m]}" depends | tr ',' ' '); do visit "$dep"; done
    order+=("$m")
  }
  local m
  for m in $MODULES; do visit "$m"; done

  local root="$tmp/root"
  mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,proc,sys,dev,tmp,etc/vcan_vm,lib/modules}
  cp "$tmp/bb/bin/busybox" "$root/bin/busybox"
  : >"$root/etc/vcan_vm/modules.order"
  for m in "${order[@]}"; do
    ko="${path[$m]}"
    case "$ko" in
      *.ko) cp "$ko" "$root/lib/modules/$m.ko" ;;
      *.ko.xz) xz -dc "$ko" >"$root/lib/modules/$m.ko" ;;
      *.ko.zst) zstd -dc "$ko" >"$root/lib/modules/$m.ko" ;;
      *.ko.gz) gzip -dc "$ko" >"$root/lib/modules/$m.ko" ;;
      *) die "unknown module compression: $ko" ;;
    esac
    echo "$m" >>"$root/etc/vcan_vm/modules.order"
  done
  (cd "$root" && find . | LC_ALL=C sort | cpio -o -H newc --quiet -R 0:0) | gzip -9 >"$tmp/base.cpio.gz"
  # The bzImage is xz-compressed; decompressing it under TCG costs ~3 s of every boot. When the
  # kernel supports PVH entry (CONFIG_PVH; ELF note XEN_ELFNOTE_PHYS32_ENTRY = 0x12), qemu boots
  # the uncompressed ELF directly, so cache that as well (fallback: --bzimage).
  local off
  off="$(LC_ALL=C grep -obUaP '\xfd7zXZ\x00' "$vmlinuz" | head -n1 | cut -d: -f1 || true)"
  if [[ -n "$off" ]] && xz -dc --single-stream < <(tail -c +"$((off + 1))" "$vmlinuz") >"$tmp/vmlinux" 2>/dev/null &&
     readelf -n "$tmp/vmlinux" 2>/dev/null | grep -q 'type: (0x00000012)'; then
    note "extracted a PVH-bootable vmlinux ($(($(stat -c %s "$tmp/vmlinux") / 1048576)) MB) for faster boots"
  else
    rm -f "$tmp/vmlinux"; note "no PVH vmlinux could be extracted; booting the bzImage"
  fi
  rm -rf "$CACHE/base"; mkdir -p "$CACHE/base"
  mv "$tmp/base.cpio.gz" "$CACHE/base/base.cpio.gz"
  cp "$vmlinuz" "$CACHE/base/vmlinuz"
  [[ ! -f "$tmp/vmlinux" ]] || mv "$tmp/vmlinux" "$CACHE/base/vmlinux"
  {
    echo "kernel=$kver"; echo "kernel_deb=$(basename "$kdeb")"; echo "busybox_deb=$(basename "$bdeb")"
    echo "modules=$(echo $MODULES)"; echo "load_order=${order[*]}"
  } >"$CACHE/base/READY"
  rm -rf "$tmp"
  note "cache ready: $CACHE/base (kernel $kver; modules ${order[*]})"
  exec 9>&-
}

# ------------------------------------------------------------------------------------------------
# Guest init (runs as PID 1 inside the VM)
# ------------------------------------------------------------------------------------------------
write_init() {
  cat >"$1" <<'EOF'
#!/bin/busybox sh
/bin/busybox --install -s
export PATH=/ecodrive/bin:/bin:/sbin:/usr/bin:/usr/sbin HOME=/work
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev
mkdir -p /dev/shm /dev/pts; mount -t tmpfs -o size=80% tmp /tmp; mount -t tmpfs shm /dev/shm
ip link set lo up
bail() {  # infrastructure failure inside the guest: report it on the result port and stop
  echo "VCANVM-FAIL $*" >/dev/ttyS1; echo "vcan_vm: guest error: $*"; poweroff -f; sleep 5
}
for m in $(cat /etc/vcan_vm/modules.order); do
  insmod /lib/modules/$m.ko || bail "insmod $m failed"
done
for i in $(cat /etc/vcan_vm/ifaces); do
  { ip link add dev "$i" type vcan && ip link set up "$i"; } || bail "cannot create $i"
done
mkdir -p /work/out; ln -s /work/out /out
export OUT_DIR=/work/out
cd /work
echo "vcan_vm: ready after $(cut -d' ' -f1 /proc/uptime) s guest uptime; running command"
sh /ecodrive/cmd.sh </dev/null
rc=$?
echo "vcan_vm: command exited with status $rc after $(cut -d' ' -f1 /proc/uptime) s guest uptime"
cd /work/out && tar -cf - . | gzip -1 >/tmp/out.tar; cd /
size=$(wc -c </tmp/out.tar); sum=$(sha256sum /tmp/out.tar | cut -d' ' -f1)
n=0; while [ ! -b /dev/vda ] && [ $n -lt 50 ]; do sleep 0.1; n=$((n + 1)); done
if [ ! -b /dev/vda ]; then
  echo "VCANVM-END rc=$rc size=$size sha256=$sum error=no_result_disk" >/dev/ttyS1
elif [ "$size" -gt $(( $(cat /sys/block/vda/size) * 512 )) ]; then
  echo "VCANVM-END rc=$rc size=$size sha256=$sum error=result_disk_too_small" >/dev/ttyS1
elif dd if=/tmp/out.tar of=/dev/vda bs=1M conv=fsync 2>/dev/null; then
  echo "VCANVM-END rc=$rc size=$size sha256=$sum" >/dev/ttyS1
else
  echo "VCANVM-END rc=$rc size=$size sha256=$sum error=result_disk_write_failed" >/dev/ttyS1
fi
sync
poweroff -f
sleep 5
EOF
  chmod +x "$1"
}

# ------------------------------------------------------------------------------------------------
# Argument parsing
# ------------------------------------------------------------------------------------------------
BINS=(); FILES=(); IFACES=(); OUT=""; CLEAN=0; TIMEOUT=1200; MODE=vm; SMP=1; MEM=512; OUTMAX=1024; ACCEL=tcg; ICOUNT=""
QUIET=0; KEEP=0; PREPARE_ONLY=0; BZIMAGE=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) [[ $# -ge 2 ]] || usage; BINS+=("$2"); shift 2 ;;
    --file) [[ $# -ge 2 ]] || usage; FILES+=("$2"); shift 2 ;;
    --out) [[ $# -ge 2 ]] || usage; OUT="$2"; shift 2 ;;
    --timeout) [[ $# -ge 2 ]] || usage; TIMEOUT="$2"; shift 2 ;;
    --smp) [[ $# -ge 2 ]] || usage; SMP="$2"; shift 2 ;;
    --mem) [[ $# -ge 2 ]] || usage; MEM="$2"; shift 2 ;;
    --out-max) [[ $# -ge 2 ]] || usage; OUTMAX="$2"; shift 2 ;;
    --accel) [[ $# -ge 2 ]] || usage; ACCEL="$2"; shift 2 ;;
    --icount) [[ $# -ge 2 ]] || usage; ICOUNT="$2"; shift 2 ;;
    --iface) [[ $# -ge 2 ]] || usage; IFACES+=("$2"); shift 2 ;;
    --clean) CLEAN=1; shift ;;
    --native) MODE=native; shift ;;
    --auto) MODE=auto; shift ;;
    --quiet) QUIET=1; shift ;;
    --keep) KEEP=1; shift ;;
    --bzimage) BZIMAGE=1; shift ;;
    --prepare) PREPARE_ONLY=1; shift ;;
    -h|--help) usage ;;
    --) shift; break ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done

if [[ "$PREPARE_ONLY" == 1 ]]; then
  "$REPO/tools/install_deps.sh" vm >&2 || die "tools/install_deps.sh vm failed"
  prepare_cache; cat "$CACHE/base/READY"; exit 0
fi

[[ $# -gt 0 ]] || die "no COMMAND given after '--' (see --help)"
CMDLINE="$*"
[[ -n "$OUT" ]] || die "--out DIR is required"
[[ "$TIMEOUT" =~ ^[0-9]+$ && "$TIMEOUT" -gt 0 ]] || die "--timeout must be a positive number of seconds, got '$TIMEOUT'"
[[ "$SMP" =~ ^[0-9]+$ && "$SMP" -ge 1 ]] || die "--smp must be a positive integer, got '$SMP'"
[[ "$MEM" =~ ^[0-9]+$ && "$MEM" -ge 128 ]] || die "--mem must be >= 128 (MB), got '$MEM'"
[[ "$OUTMAX" =~ ^[0-9]+$ && "$OUTMAX" -ge 1 ]] || die "--out-max must be a positive number of MB, got '$OUTMAX'"
[[ "$ACCEL" == tcg || "$ACCEL" == kvm ]] || die "--accel must be tcg or kvm, got '$ACCEL'"
[[ -z "$ICOUNT" || ( "$ICOUNT" =~ ^[0-9]+$ && "$ICOUNT" -le 10 && "$ACCEL" == tcg ) ]] ||
  die "--icount must be a shift in 0..10 with --accel tcg, got '$ICOUNT'"
ICOUNT_ARGS=(); [[ -z "$ICOUNT" ]] || ICOUNT_ARGS=(-icount "shift=$ICOUNT,sleep=off")
[[ ${#IFACES[@]} -gt 0 ]] || IFACES=(vcan0)
for i in "${IFACES[@]}"; do
  [[ "$i" =~ ^[A-Za-z0-9_.-]{1,15}$ ]] || die "bad interface name '$i'"
done
for b in "${BINS[@]}"; do
  [[ -f "$b" && -x "$b" ]] || die "--bin $b: not an executable file"
done
for f in "${FILES[@]}"; do
  [[ -e "$f" ]] || die "--file $f: no such file or directory"
done
declare -A seen=()
for p in "${BINS[@]}" "${FILES[@]}"; do
  n="$(basename "$p")"
  [[ -z "${seen[$n]:-}" ]] || die "two --bin/--file arguments share the name '$n'"
  [[ "$n" != out ]] || die "'out' is reserved for the output folder"
  seen["$n"]=1
done

mkdir -p "$OUT" || die "cannot create --out $OUT"
OUT="$(cd "$OUT" && pwd)"
if [[ -n "$(ls -A "$OUT")" ]]; then
  [[ "$CLEAN" == 1 ]] || die "--out $OUT is not empty (stale results would mix in); use --clean"
  find "$OUT" -mindepth 1 -delete
fi

if [[ "$MODE" == auto ]]; then
  if "$HERE/probe.sh" --native-only >/dev/null 2>&1; then MODE=native; else MODE=vm; fi
  note "--auto chose $MODE"
fi

START_NS="$(date +%s%N)"
# write_run_info TRANSPORT RC: a small key=value summary next to the results.
write_run_info() {
  local end_ns; end_ns="$(date +%s%N)"
  {
    echo "transport=$1"; echo "exit_status=$2"
    echo "wall_seconds=$(awk -v a="$START_NS" -v b="$end_ns" 'BEGIN{printf "%.2f", (b-a)/1e9}')"
    echo "command=$CMDLINE"
    [[ "$1" != vm ]] || sed 's/^/vm_/' "$CACHE/base/READY"
  } >"$OUT/run_info.txt"
}

# ------------------------------------------------------------------------------------------------
# Native mode
# ------------------------------------------------------------------------------------------------
if [[ "$MODE" == native ]]; then
  RUN="$(mktemp -d "${TMPDIR:-/tmp}/vcan_native.XXXXXX")"
  created=()
  cleanup_native() {
    local i; for i in "${created[@]}"; do ip link del dev "$i" 2>/dev/null || true; done
    [[ "$KEEP" == 1 ]] && echo "run_in_vm: kept $RUN" >&2 || rm -rf "$RUN"
  }
  trap cleanup_native EXIT
trap 'exit 143' TERM INT HUP
  for i in "${IFACES[@]}"; do
    if [[ ! -e "/sys/class/net/$i" ]]; then
      modprobe vcan 2>/dev/null || true
      ip link add dev "$i" type vcan 2>/dev/null ||
        die "native: no $i and cannot create it (kernel without vcan, or not root); use the VM"
      created+=("$i")
    fi
    if ! ip link show dev "$i" | grep -q ',UP'; then
      ip link set up dev "$i" 2>/dev/null || die "native: cannot bring $i up (not root?)"
    fi
  done
  mkdir -p "$RUN/work/out" "$RUN/bin"
  for b in "${BINS[@]}"; do cp "$b" "$RUN/bin/"; done
  for f in "${FILES[@]}"; do cp -rL "$f" "$RUN/work/"; done
  printf '%s\n' "$CMDLINE" >"$RUN/cmd.sh"
  SH=(sh); command -v busybox >/dev/null && SH=(busybox sh)   # same shell as in the VM
  note "native: running on host interfaces ${IFACES[*]}"
  set +e
  (cd "$RUN/work" && PATH="$RUN/bin:$PATH" OUT_DIR="$RUN/work/out" \
     timeout --kill-after=5 "$TIMEOUT" "${SH[@]}" "$RUN/cmd.sh" </dev/null) 2>&1 | tee "$RUN/console.log" |
    { if [[ "$QUIET" == 1 ]]; then cat >/dev/null; else cat; fi; }
  rc=${PIPESTATUS[0]}
  set -e
  cp -a "$RUN/work/out/." "$OUT/"
  if [[ -e "$OUT/console.log" ]]; then
    echo "run_in_vm: warning: the command wrote its own console.log; runner log is console.runner.log" >&2
    cp "$RUN/console.log" "$OUT/console.runner.log"
  else
    cp "$RUN/console.log" "$OUT/console.log"
  fi
  if [[ "$rc" == 124 || "$rc" == 137 ]]; then
    write_run_info native "$RC_TIMEOUT"
    echo "run_in_vm: error: TIMEOUT: command still running after --timeout $TIMEOUT s; killed" >&2
    exit "$RC_TIMEOUT"
  fi
  write_run_info native "$rc"
  exit "$rc"
fi

# ------------------------------------------------------------------------------------------------
# VM mode
# ------------------------------------------------------------------------------------------------
"$REPO/tools/install_deps.sh" vm >&2 || die "tools/install_deps.sh vm failed"
command -v qemu-system-x86_64 >/dev/null || die "qemu-system-x86_64 not found"
for b in "${BINS[@]}"; do
  is_static "$b" || die "--bin $b: not a statically linked x86-64 executable (the VM has no libc;
  link with -static)"
done
prepare_cache

RUN="$(mktemp -d "${TMPDIR:-/tmp}/vcan_vm.XXXXXX")"
QPID=""; TAILPID=""
cleanup_vm() {
  [[ -z "$QPID" ]] || kill "$QPID" 2>/dev/null || true
  [[ -z "$TAILPID" ]] || kill "$TAILPID" 2>/dev/null || true
  [[ "$KEEP" == 1 ]] && echo "run_in_vm: kept $RUN" >&2 || rm -rf "$RUN"
}
trap cleanup_vm EXIT
trap 'exit 143' TERM INT HUP

# Per-run overlay archive: init, command, binaries, files. The kernel unpacks concatenated
# archives in order, so it is appended to the cached base archive (no re-compression of busybox).
ov="$RUN/overlay"
mkdir -p "$ov/ecodrive/bin" "$ov/work" "$ov/etc/vcan_vm"
write_init "$ov/init"
printf '%s\n' "$CMDLINE" >"$ov/ecodrive/cmd.sh"
printf '%s\n' "${IFACES[@]}" >"$ov/etc/vcan_vm/ifaces"
for b in "${BINS[@]}"; do cp "$b" "$ov/ecodrive/bin/"; chmod 0755 "$ov/ecodrive/bin/$(basename "$b")"; done
for f in "${FILES[@]}"; do cp -rL "$f" "$ov/work/"; done
(cd "$ov" && find . | LC_ALL=C sort | cpio -o -H newc --quiet -R 0:0) | gzip -1 >"$RUN/overlay.cpio.gz"
cat "$CACHE/base/base.cpio.gz" "$RUN/overlay.cpio.gz" >"$RUN/initrd.gz"

: >"$RUN/console.raw"; : >"$RUN/result.raw"
truncate -s "${OUTMAX}M" "$RUN/result.img"   # sparse: costs only what the guest writes
KERNEL="$CACHE/base/vmlinux"
[[ "$BZIMAGE" == 0 && -f "$KERNEL" ]] || KERNEL="$CACHE/base/vmlinuz"
note "booting VM ($(basename "$KERNEL"), accel $ACCEL${ICOUNT:+ icount shift $ICOUNT}, ${SMP} vCPU, ${MEM} MB, timeout ${TIMEOUT} s, ifaces ${IFACES[*]})"
timeout --kill-after=5 "$TIMEOUT" qemu-system-x86_64 \
  -accel "$ACCEL" -smp "$SMP" -m "$MEM" "${ICOUNT_ARGS[@]}" \
  -display none -no-reboot -nodefaults -monitor none \
  -serial "file:$RUN/console.raw" -serial "file:$RUN/result.raw" \
  -drive "file=$RUN/result.img,format=raw,if=virtio,cache=unsafe" \
  -kernel "$KERNEL" -initrd "$RUN/initrd.gz" \
  -append "console=ttyS0 quiet panic=-1 oops=panic clocksource=hpet" \
  </dev/null >"$RUN/qemu.log" 2>&1 &
QPID=$!
if [[ "$QUIET" != 1 ]]; then
  tail -n +1 -f --pid="$QPID" "$RUN/console.raw" | tr -d '\r' &
  TAILPID=$!
fi
set +e
wait "$QPID"; qrc=$?
set -e
QPID=""
if [[ -n "$TAILPID" ]]; then wait "$TAILPID" 2>/dev/null || true; TAILPID=""; fi
tr -d '\r' <"$RUN/console.raw" >"$RUN/console.log"
tr -d '\r' <"$RUN/result.raw" >"$RUN/result.txt"

save_console() {
  if [[ -e "$OUT/console.log" ]]; then
    echo "run_in_vm: warning: the command wrote its own console.log; VM console is console.vm.log" >&2
    cp "$RUN/console.log" "$OUT/console.vm.log"
  else
    cp "$RUN/console.log" "$OUT/console.log"
  fi
}

if [[ "$qrc" == 124 || "$qrc" == 137 ]]; then
  save_console; write_run_info vm "$RC_TIMEOUT"
  echo "run_in_vm: error: TIMEOUT: VM still running after --timeout $TIMEOUT s; qemu killed" \
       "(console: $OUT/console.log)" >&2
  exit "$RC_TIMEOUT"
fi
if grep -q "^$MARK-FAIL" "$RUN/result.txt"; then
  save_console; write_run_info vm "$RC_RUNNER"
  die "guest setup failed: $(sed -n "s/^$MARK-FAIL //p" "$RUN/result.txt" | head -n1)"
fi
endline="$(grep "^$MARK-END " "$RUN/result.txt" | tail -n1 || true)"
if [[ "$qrc" != 0 || -z "$endline" ]]; then
  save_console; write_run_info vm "$RC_RUNNER"
  sed 's/^/  qemu: /' "$RUN/qemu.log" >&2
  die "the VM stopped without reporting results (qemu status $qrc; kernel panic or init crash?);
  see $OUT/console.log"
fi
rc="$(sed -n 's/.* rc=\([0-9]*\).*/\1/p' <<<"$endline")"
size="$(sed -n 's/.* size=\([0-9]*\).*/\1/p' <<<"$endline")"
sum="$(sed -n 's/.* sha256=\([0-9a-f]*\).*/\1/p' <<<"$endline")"
err="$(sed -n 's/.* error=\([a-z_]*\).*/\1/p' <<<"$endline")"
if [[ -n "$err" ]]; then
  save_console; write_run_info vm "$RC_RUNNER"
  case "$err" in
    result_disk_too_small) die "the command (status $rc) left $((size / 1048576)) MB (gzipped) in \$OUT_DIR,
  more than the result disk holds: raise --out-max (now $OUTMAX MB)" ;;
    *) die "the command finished (status $rc) but its results could not be shipped: $err" ;;
  esac
fi
head -c "$size" "$RUN/result.img" >"$RUN/out.tar"
[[ "$(wc -c <"$RUN/out.tar")" == "$size" && "$(sha256sum "$RUN/out.tar" | cut -d' ' -f1)" == "$sum" ]] ||
  { save_console; die "result archive from the VM is damaged (size/sha256 mismatch; expected $size bytes)"; }
# --touch: file times are the host's (the guest's clock may differ: date -s, --icount).
tar -xzf "$RUN/out.tar" -C "$OUT" --no-same-owner --touch || { save_console; die "cannot unpack the results into $OUT"; }
save_console
write_run_info vm "$rc"
exit "$rc"
