#!/usr/bin/env python3
"""Records the candump logs the ECU image replays (docs/target.md, "CAN log replay").

Runs the SIL (`sil`, in-process bus, SecOC with the given key) once per case with --candump and
writes <out>/<name>.log plus <out>/manifest.csv (name, group, log, config word, clock, faults,
scenario). The config word is the EDTRACE header's (kind | q << 8 | preset << 16), derived from
the scenario file the way sil/can/scenario_file.cpp does (controller, plant_delay_s,
mpc_delay_steps = auto -> round(plant_delay_s / 0.1), preset); the replay's ControllerOutput
frames equal the SIL's own on clean runs only if it is right (can_log_compare.py --sil shows it).

Cases (all deterministic except the real-time one, whose log is replayed as recorded):
  paper    the 7 scenario files of sil/scenarios/ (tables tab:energy_results_*), 150 steps
  random   --random N scenarios of tools/campaign/gen_random_scenarios.py (seed --seed), 150 steps
  faults   the cut-in-in-front leader case with each fault of FAULTS (sil --faults)
  realtime one no-cut-in run on the real-time clock (--realtime-steps, 0: none)

usage: record_can_logs.py --sil SIL --key KEY --out DIR [--random N] [--seed S] [--realtime-steps K]
Last line: "record_can_logs: N logs in DIR".
"""
import argparse
import csv
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.normpath(os.path.join(HERE, "..", ".."))
PAPER = ["no_cutin_delay0", "no_cutin_delay06", "no_cutin_delay06_ignored", "cutin_front_leader",
         "cutin_front_follower", "cutin_behind_leader", "cutin_behind_follower"]
# name: fault spec (docs/ecu_sil.md "Fault injection"), on cutin_front_leader.
FAULTS = {
    "drop5": "target=3,drop_rate=0.05",
    "outage": "target=3,drop_from=60,drop_steps=8",
    "delay": "target=3,delay_rate=0.1,delay_steps=1",
    "corrupt": "target=3,corrupt_rate=0.05",
    "freeze": "target=1,freeze_from=30,freeze_steps=10",
    "range": "target=3,range_from=40,range_steps=5",
    "nan": "target=1,nan_from=50,nan_steps=5",
    "babble": "babble_from=20,babble_steps=10,babble_frames=40",
    "ecu_kill": "ecu_kill_at=70,ecu_dead_steps=10",
}
KINDS = {"ovm": 0, "eco": 1, "cutin": 2}
PRESETS = {"paper_fit": 0, "paper_literal": 1}


def scenario_config(path):
    """Config word of a scenario file (kind | q << 8 | preset << 16)."""
    keys = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if "=" in line:
                k, v = (x.strip() for x in line.split("=", 1))
                keys[k] = v
    kind = KINDS[keys.get("controller", "eco")]
    preset = PRESETS[keys.get("preset", "paper_fit")]
    delay = float(keys.get("plant_delay_s", "0.6"))
    q = keys.get("mpc_delay_steps", "auto")
    q = int(round(delay / 0.1)) if q == "auto" else int(q)
    return kind | (q << 8) | (preset << 16)


def record(sil, key, scn, log, extra):
    cmd = [sil, "--scenario", scn, "--key", key, "--candump", log] + extra
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, check=False)
    # 3 = the run had overlaps (the paper's cut-in-from-behind cases do): the log is complete.
    if r.returncode not in (0, 3):
        sys.exit(f"record_can_logs: {' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--sil", required=True)
    ap.add_argument("--key", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--random", type=int, default=10)
    ap.add_argument("--seed", type=int, default=20261215)
    ap.add_argument("--realtime-steps", type=int, default=50)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    scn_dir = os.path.join(SRC, "sil", "scenarios")
    for name in PAPER:
        scn = os.path.join(scn_dir, name + ".scn")
        log = os.path.join(a.out, f"paper_{name}.log")
        record(a.sil, a.key, scn, log, ["--steps", "150"])
        rows.append([f"paper_{name}", "paper", log, scenario_config(scn), "lockstep", "", scn])
    if a.random > 0:
        rdir = os.path.join(a.out, "random_scenarios")
        subprocess.run([sys.executable, os.path.join(SRC, "tools", "campaign", "gen_random_scenarios.py"), "--out", rdir,
                        "--count", str(a.random), "--seed", str(a.seed)], check=True, stdout=subprocess.DEVNULL)
        for fn in sorted(os.listdir(rdir)):
            scn = os.path.join(rdir, fn)
            name = "random_" + os.path.splitext(fn)[0]
            log = os.path.join(a.out, name + ".log")
            record(a.sil, a.key, scn, log, [])
            rows.append([name, "random", log, scenario_config(scn), "lockstep", "", scn])
    base = os.path.join(scn_dir, "cutin_front_leader.scn")
    for name, spec in FAULTS.items():
        log = os.path.join(a.out, f"fault_{name}.log")
        record(a.sil, a.key, base, log, ["--steps", "150", "--faults", spec])
        rows.append([f"fault_{name}", "faults", log, scenario_config(base), "lockstep", spec, base])
    if a.realtime_steps > 0:
        scn = os.path.join(scn_dir, "no_cutin_delay06.scn")
        log = os.path.join(a.out, "realtime_no_cutin_delay06.log")
        record(a.sil, a.key, scn, log, ["--clock", "realtime", "--steps", str(a.realtime_steps)])
        rows.append(["realtime_no_cutin_delay06", "realtime", log, scenario_config(scn), "realtime", "", scn])
    with open(os.path.join(a.out, "manifest.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["name", "group", "log", "config", "clock", "faults", "scenario"])
        w.writerows(rows)
    print(f"record_can_logs: {len(rows)} logs in {a.out}")


if __name__ == "__main__":
    main()
