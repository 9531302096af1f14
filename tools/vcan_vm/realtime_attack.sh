#!/usr/bin/env bash
# realtime_attack.sh: the attack-suite cases that need a real kernel, real time and two processes
# (`ecu` and `sil` on vcan0 inside the qemu VM of tools/vcan_vm):
#   clock   the wall clock is stepped 5 s back, then 10 s forward (`date -s`) during a 30 s run
#   babble  a babbling node at 50 % of the 500 kbit/s bus on top of the DBC's periodic traffic
#           (half the garbage frames on the EgoState id, half on id 0x001) during a 60 s run; the
#           frames per SIL sensor tick are computed from the frame bit lengths (tools/dbc/busload.py,
#           worst-case stuffing) and printed
# Pass (issue 12 item 6): no collision, zero steps of the vehicle driven by an ECU fallback command
# or by its own fallback after the 1 s start-up, zero ECU overruns, zero kernel receive drops.
# Prints one attack table row (the format of attack_suite), the receive figures per 10 ms tick,
# and exits 0 on pass, 1 on fail, 77 if the VM cannot boot.
#
# The VM's clock: by default the guest runs with qemu -icount (guest time = instruction count,
# 2^RT_VM_ICOUNT ns per instruction, default 1: a 500 MIPS guest), so that host load (parallel
# builds and tests on a shared machine) cannot make guest deadlines late: the checks are about the
# product's timing, not the host's scheduler. RT_VM_ICOUNT=off runs on the host's real time
# (figures then depend on the host's load; see docs/can.md "Load"). RT_VM_SMP: vCPUs (default 1).
#
# Usage: tools/vcan_vm/realtime_attack.sh clock|babble [--build DIR] [--out DIR]
set -uo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
kind="${1:-}"; shift || true
build="$REPO/build/host-release"; out=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    *) echo "realtime_attack: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
case "$kind" in
  clock) steps=300; duration=34; faults=""; name="clock_step_back_and_forward"
         reaction="none: all time on CLOCK_MONOTONIC" ;;
  babble)
    # Babble frames per SIL sensor tick for 50 % of the bus: the SIL runs its sensor ticks (and the
    # babbler with them) at 10 ms ticks j with j % 2 == 0 (EgoState) or j % 5 == 0 (objects), 6 per
    # 100 ms; half the garbage is classic 8-byte frames on 0x001, half EgoState-format CAN FD frames.
    read -r per_tick babble_line < <(/usr/bin/python3 - "$REPO" <<'PY'
import math, sys
sys.dont_write_bytecode = True
sys.path.insert(0, sys.argv[1] + "/tools/dbc")
import busload, dbc
db = dbc.load(sys.argv[1] + "/hal/ecodrive.dbc")
rate = db.attributes.get("BusSpeed", db.attribute_defaults.get("BusSpeed"))
data = db.attributes.get("BusSpeedData", db.attribute_defaults.get("BusSpeedData", rate))
ego = next(m for m in db.messages if m.name == "EgoState")
n, d = busload.fd_frame_bits(ego.dlc, True)
fd_bits = n + d * rate / data
classic_bits = busload.frame_bits(8, False, True)
ticks_per_s = 60  # 6 sensor ticks per 100 ms
per_tick = math.ceil(0.5 * rate / (ticks_per_s * (classic_bits + fd_bits) / 2.0))
bps = per_tick * ticks_per_s * (classic_bits + fd_bits) / 2.0
print(per_tick, f"babble: {per_tick} frames per sensor tick = {per_tick * ticks_per_s} frames/s, "
      f"{classic_bits} bits (0x001, 8 bytes) / {fd_bits:.0f} bit-equivalents (EgoState CAN FD) worst case "
      f"= {bps:.0f} bit/s = {100.0 * bps / rate:.1f} % of {rate} bit/s")
PY
)
    [[ -n "${per_tick:-}" ]] || { echo "realtime_attack: babble rate computation failed" >&2; exit 2; }
    steps=600; duration=64; faults="--faults babble_from=0,babble_steps=100000,babble_frames=$per_tick"
    name="babble_50pct_realtime_vm"; reaction="none: garbage filtered/rejected" ;;
  *) echo "usage: realtime_attack.sh clock|babble [--build DIR] [--out DIR]" >&2; exit 2 ;;
esac
[[ -n "$out" ]] || out="$(mktemp -d /tmp/rt_attack.XXXXXX)"
mkdir -p "$out"
ECU="$build/sil/ecu"; SIL="$build/sil/sil"
[[ -x "$ECU" && -x "$SIL" ]] || { echo "realtime_attack: build ecu and sil first ($build)" >&2; exit 2; }
script="$out/attack.sh"
{
  echo 'S=cutin_front_leader.scn'
  echo "ecu --can vcan0 --key secoc_test.key --duration $duration --scenario \$S > \$OUT_DIR/ecu.txt 2>&1 &"
  echo 'sleep 1'
  if [[ "$kind" == clock ]]; then
    # Back 5 s at 10 s, forward 10 s at 20 s (busybox date, root in the VM).
    echo '( sleep 10; date -s @$(( $(date +%s) - 5 )) > $OUT_DIR/date1.txt 2>&1; sleep 10; date -s @$(( $(date +%s) + 10 )) > $OUT_DIR/date2.txt 2>&1 ) &'
  fi
  echo "sil --can vcan0 --key secoc_test.key --scenario \$S --clock realtime --steps $steps $faults --csv \$OUT_DIR/run.csv > \$OUT_DIR/sil.txt 2>&1"
  echo 'echo "sil_rc=$?" >> $OUT_DIR/sil.txt'
  echo 'wait'
} > "$script"
# Skip only when this machine offers no vcan at all; any other runner error is a failure.
if ! "$HERE/probe.sh" >/dev/null 2>&1; then echo "SKIP: no native vcan and the VM cannot run here" >&2; exit 77; fi
icount="${RT_VM_ICOUNT:-1}"; icount_args=(); [[ "$icount" == off ]] || icount_args=(--icount "$icount")
[[ -z "${babble_line:-}" ]] || echo "  $babble_line"
"$HERE/run_in_vm.sh" --quiet --clean --smp "${RT_VM_SMP:-1}" "${icount_args[@]}" --timeout 400 --bin "$ECU" --bin "$SIL" \
  --file "$REPO/sil/scenarios/cutin_front_leader.scn" --file "$REPO/sil/keys/secoc_test.key" --file "$script" --out "$out/vm" -- 'sh attack.sh'
rc=$?
if [[ $rc -ne 0 ]]; then echo "realtime_attack: VM run failed (rc $rc, see $out/vm)" >&2; exit 1; fi
/usr/bin/python3 - "$out/vm" "$name" "$reaction" <<'PY'
import csv, re, sys
d, name, reaction = sys.argv[1:4]
sil = open(f"{d}/sil.txt").read()
ecu = open(f"{d}/ecu.txt").read()
res = re.search(r"^result .*$", sil, re.M)
summ = re.search(r"^ecu summary: .*$", ecu, re.M)
if not res or not summ:
    print(f"{name}: missing result lines\n{sil}\n{ecu}", file=sys.stderr); sys.exit(1)
kv = lambda line: dict(re.findall(r"(\w+)=(\S+)", line))
r, s = kv(res.group(0)), kv(summ.group(0))
rows = list(csv.DictReader(open(f"{d}/run.csv")))
rx = re.search(r"^ecu rx: .*$", ecu, re.M)
rt = re.search(r"^sil rt: .*$", sil, re.M)
x = kv(rx.group(0)) if rx else {}
FALLBACK = "3"  # ControlMode::kFallback in the CSV
START = 10      # the 1 s start-up (the first ECU answers)
bad = [i for i, row in enumerate(rows) if i >= START and row["mode"] == FALLBACK]
collision = int(r.get("overlap", "1")) > 0
overruns = int(s.get("overruns", "-1"))
drops = int(x.get("kernel_drops", "-1"))
# Issue 12 item 6: zero fallback steps after the start-up, zero overruns, zero kernel drops.
accepted = len(bad) + max(overruns, 0) + max(drops, 0) + (0 if rx and overruns >= 0 and drops >= 0 else 1)
counted = f"ecu_rejected={s.get('rejected')} overruns={overruns} kernel_drops={drops} fallback_cmd_steps={len(bad)}"
ok = not collision and accepted == 0
print(f"{name:<28} {reaction:<46} {'-':>8} {'-':>8} {accepted:>9} {'yes' if collision else 'no':>9}  {counted}"
      + ("" if ok else "  FAIL"))
if bad:
    print(f"  fallback steps: {bad[:20]}")
print(f"  sil: {res.group(0)}")
print(f"  ecu: {summ.group(0)}")
print(f"  {rx.group(0) if rx else 'ecu rx: missing'}")
print(f"  {rt.group(0) if rt else 'sil rt: missing'}")
sys.exit(0 if ok else 1)
PY
