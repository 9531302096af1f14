#!/usr/bin/env python3
"""Instruction report of the ECU application image on the CAN logs (docs/target.md, "CAN log replay").

  can_replay_report.py --runs DIR --manifest manifest.csv --out DIR

Reads, per log NAME of the manifest, DIR/NAME.status (ok, or why not), DIR/NAME.profile.csv (one
line per control step: step, receive, ecu_step, transmit, then the controller's ProfilePart counts
kStep, kEstimator, kGame, kMpcBuild, kQpSolve0, kQpSolve1, kEnvelope, kOther), DIR/NAME.image.log
(budget lines) and DIR/NAME.compare.json (can_log_compare.py). Writes OUT/can_report.md and
OUT/can_parts.csv: per group (paper, random, faults, realtime) and part, the steps where the part
ran, median, p99 and max instructions. "period" = receive (every frame since the step before:
receiver, E2E, SecOC verification) + ecu_step (supervision + controller) + transmit (encode, E2E,
SecOC signing): the ECU's whole 10 Hz work.

Fails (exit 1) when a run did not finish ok, a log is not bit-identical, or a period exceeds the
ceiling the image printed (budget_ceiling_instructions); warns above the aim.
Last line: "can_replay_report: OK ..." or "can_replay_report: FAIL ...".
"""
import argparse
import csv
import json
import os
import sys

COLUMNS = ["receive", "ecu_step", "transmit", "controller_step", "estimator", "game", "mpc_build", "qp0", "qp1",
           "envelope", "other"]
SHOWN = ["period", "receive", "ecu_step", "transmit", "controller_step", "game", "qp0", "qp1", "envelope"]


def pct(v, p):
    v = sorted(v)
    return v[min(len(v) - 1, (len(v) * p) // 100)] if v else 0


def kv(path):
    out = {}
    if os.path.exists(path):
        with open(path, encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.startswith("ecodrive-target: ") and "=" in line:
                    k, _, v = line[len("ecodrive-target: "):].strip().partition("=")
                    out[k] = v
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--runs", required=True)
    ap.add_argument("--manifest", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    with open(a.manifest, encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    fails, groups, worst = [], {}, {}
    frames = same = fid_n = fid_same = 0
    ceiling = aim = None
    for r in rows:
        name, group = r["name"], r["group"]
        st_path = os.path.join(a.runs, name + ".status")
        status = open(st_path, encoding="utf-8").read().strip() if os.path.exists(st_path) else "not_run"
        if status != "ok":
            fails.append(f"{name}: {status}")
        info = kv(os.path.join(a.runs, name + ".image.log"))
        if "budget_ceiling_instructions" in info:
            ceiling = int(info["budget_ceiling_instructions"])
            aim = int(info["budget_aim_instructions"])
        cj = os.path.join(a.runs, name + ".compare.json")
        if os.path.exists(cj):
            c = json.load(open(cj, encoding="utf-8"))
            frames += c["frames"]
            same += c["identical"]
            fid_n += c.get("sil_180_frames", 0)
            fid_same += c.get("sil_180_identical", 0)
        prof = os.path.join(a.runs, name + ".profile.csv")
        if not os.path.exists(prof):
            continue
        g = groups.setdefault(group, {k: [] for k in ["period"] + COLUMNS})
        with open(prof, encoding="utf-8") as f:
            for line in f:
                vals = [int(x) for x in line.strip().split(",")]
                if len(vals) != 1 + len(COLUMNS):
                    fails.append(f"{name}: profile line with {len(vals)} fields")
                    break
                rec = dict(zip(COLUMNS, vals[1:]))
                rec["period"] = rec["receive"] + rec["ecu_step"] + rec["transmit"]
                for k, v in rec.items():
                    if v > 0 or k in ("period", "receive", "ecu_step", "transmit"):
                        g[k].append(v)
                if rec["period"] > worst.get(group, (0, "", 0))[0]:
                    worst[group] = (rec["period"], name, vals[0])
    if ceiling is None:
        fails.append("no image log with the budget lines")
        ceiling, aim = 0, 0
    lines = ["# ECU application image on recorded CAN logs", "",
             f"Frames bit-identical target vs host: {same} of {frames}.",
             f"ControllerOutput frames equal to the SIL's own ECU (information): {fid_same} of {fid_n}.", "",
             "| group | part | steps | median | p99 | max |", "|---|---|---|---|---|---|"]
    with open(os.path.join(a.out, "can_parts.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["group", "part", "steps", "median", "p99", "max"])
        for group in sorted(groups):
            for part in SHOWN:
                v = groups[group][part]
                if not v:
                    continue
                row = [group, part, len(v), pct(v, 50), pct(v, 99), max(v)]
                w.writerow(row)
                lines.append("| " + " | ".join(f"{x:,}" if isinstance(x, int) else x for x in row) + " |")
    lines.append("")
    for group, (n, name, step) in sorted(worst.items()):
        lines.append(f"Worst period {group}: {n:,} instructions ({name}, step {step}).")
        if n > ceiling:
            fails.append(f"{name} step {step}: {n} instructions > ceiling {ceiling}")
        elif n > aim:
            print(f"can_replay_report: warning: {group} worst period {n} > aim {aim} ({name}, step {step})")
    if same != frames or frames == 0:
        fails.append(f"{frames - same} of {frames} frames differ between target and host")
    with open(os.path.join(a.out, "can_report.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    for x in fails:
        print(f"can_replay_report: FAIL: {x}")
    if fails:
        print(f"can_replay_report: FAIL ({len(fails)} problems, {same} of {frames} frames identical)")
        return 1
    print(f"can_replay_report: OK ({len(rows)} logs, {same} of {frames} frames identical, "
          f"worst period {max(w[0] for w in worst.values()):,} instructions)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
