#!/usr/bin/python3
"""Instruction counts per control step and part, from the ECU image's profile trace.

Reads the profile trace (target/include/ecodrive_target/trace_format.hpp, kind 3: per step
[index, instructions of each ecodrive::ProfilePart]) and the image's console log, which states
the budget compiled into the image (budget_ceiling_instructions / budget_aim_instructions from
target/include/ecodrive_target/image.hpp: the budget is written there once). Prints max, p99 and
median per part over the steps in which the part ran; fails when the worst step exceeds the
ceiling (and warns above the aim). Part names come from firmware/include/ecodrive/profile.hpp.
Usage: profile_report.py <profile.trace> <image.log> [--profile-hpp PATH] [--json out.json]
"""
import argparse
import json
import os
import re
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from edtrace import enum_names, read_body  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_HPP = os.path.join(HERE, "..", "..", "firmware", "include", "ecodrive", "profile.hpp")
CLOCK_HZ = 300e6  # for the "at 300 MHz, 1 instruction per cycle" column only


def part_names(hpp):
    return enum_names(hpp, "ProfilePart")


def read_profile(path):
    fields, body = read_body(path, 3)
    rec = 8 * fields
    return [struct.unpack_from(f"<{fields}Q", body, i) for i in range(0, len(body), rec)]


def percentile(sorted_vals, p):
    """Nearest-rank percentile."""
    if not sorted_vals:
        return 0
    k = max(0, min(len(sorted_vals) - 1, int(-(-p * len(sorted_vals) // 100)) - 1))
    return sorted_vals[k]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("profile")
    ap.add_argument("log")
    ap.add_argument("--profile-hpp", default=DEFAULT_HPP)
    ap.add_argument("--json")
    args = ap.parse_args()
    with open(args.log, encoding="utf-8", errors="replace") as fh:
        kv = dict(re.findall(r'ecodrive-target: (\w+)=(\d+)', fh.read()))
    if "budget_ceiling_instructions" not in kv:
        print("profile_report: FAIL: the image log states no budget (did the image run to the end?)")
        return 1
    ceiling = int(kv["budget_ceiling_instructions"])
    aim = int(kv["budget_aim_instructions"])
    names = part_names(args.profile_hpp)
    records = read_profile(args.profile)
    if not records:
        print("profile_report: FAIL: empty profile trace")
        return 1
    print(f"profile_report: {len(records)} steps; instructions per step (qemu -icount shift=10: "
          f"ticks * 5 / 128); ms at {CLOCK_HZ / 1e6:.0f} MHz assuming 1 instruction/cycle")
    print(f"{'part':14s} {'steps':>6s} {'median':>10s} {'p99':>10s} {'max':>10s} {'max ms':>8s} {'worst step':>10s}")
    summary = {}
    for idx in sorted(names):
        vals = [(r[1 + idx], r[0]) for r in records if r[1 + idx] > 0]
        if not vals:
            continue
        s = sorted(v for v, _ in vals)
        worst_val, worst_step = max(vals)
        summary[names[idx]] = {"steps": len(s), "median": percentile(s, 50), "p99": percentile(s, 99),
                               "max": worst_val, "worst_step": worst_step}
        print(f"{names[idx]:14s} {len(s):6d} {percentile(s, 50):10d} {percentile(s, 99):10d} "
              f"{worst_val:10d} {1e3 * worst_val / CLOCK_HZ:8.3f} {worst_step:10d}")
    step = summary.get("kStep", {"max": 0})
    worst = step["max"]
    print(f"profile_report: worst step {worst} instructions; aim {aim}, hard ceiling {ceiling}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"parts": summary, "ceiling": ceiling, "aim": aim}, fh, indent=1)
    if "kStep" not in summary:
        print("profile_report: FAIL: no kStep counts (the image brackets every step)")
        return 1
    if worst > ceiling:
        print(f"profile_report: FAIL: worst step {worst} > ceiling {ceiling}")
        return 1
    if worst > aim:
        print(f"profile_report: WARNING: worst step {worst} above the aim {aim}")
    print("profile_report: OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
