#!/usr/bin/env python3
"""Compares the frames the ECU image transmitted with the host replay's (docs/target.md, "CAN log replay").

  can_log_compare.py TARGET.log HOST.log [--sil SIL.log] [--json OUT]

Bit for bit: both candump logs (written by target/common/can_mailbox.cpp on each side) must have
the same lines (timestamp, id, flags, payload: E2E CRC and counter, SecOC freshness and MAC
included); the first difference is reported with its line and step. Exit 1 on any difference or
an empty log.

--sil: also reports how many of the replay's ControllerOutput (0x180) and EcuDiag (0x301) frames
equal, in order, the ones the SIL's own ECU sent in the recorded log (information, not a check:
the SIL's ECU ran the vectorised host build, and a log of an ECU restart does not show the
restart; the Heartbeat carries the measured StepTime and is left out).

Last line: "can_log_compare: N of M frames identical" (M = lines of the larger log).
"""
import argparse
import json
import sys

FIDELITY_IDS = ("180", "301")


def frames(path):
    """(timestamp, id, payload) per candump line; the interface name is left out."""
    out = []
    with open(path, encoding="ascii") as f:
        for line in f:
            parts = line.split()
            if len(parts) != 3:
                continue
            ident, _, data = parts[2].partition("#")
            out.append((parts[0], ident, data))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("target")
    ap.add_argument("host")
    ap.add_argument("--sil", help="the recorded SIL log (fidelity report)")
    ap.add_argument("--json", help="write the figures as JSON")
    a = ap.parse_args()
    t = frames(a.target)
    h = frames(a.host)
    n = max(len(t), len(h))
    same = sum(1 for x, y in zip(t, h) if x == y)
    first = next((i for i, (x, y) in enumerate(zip(t, h)) if x != y), None)
    if first is None and len(t) != len(h):
        first = min(len(t), len(h))
    result = {"frames": n, "identical": same, "first_difference_line": None if first is None else first + 1}
    if first is not None:
        tl = t[first] if first < len(t) else "(none)"
        hl = h[first] if first < len(h) else "(none)"
        print(f"can_log_compare: line {first + 1} differs: target {tl} host {hl}")
    if a.sil:
        sil = frames(a.sil)
        for ident in FIDELITY_IDS:
            mine = [f for f in h if f[1] == ident]
            theirs = [f for f in sil if f[1] == ident]
            eq = sum(1 for x, y in zip(mine, theirs) if x == y)
            result[f"sil_{ident}_identical"] = eq
            result[f"sil_{ident}_frames"] = max(len(mine), len(theirs))
            print(f"can_log_compare: fidelity 0x{ident}: {eq} of {max(len(mine), len(theirs))} frames as the SIL's ECU sent them")
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(result, f)
    print(f"can_log_compare: {same} of {n} frames identical")
    return 0 if (n > 0 and same == n and len(t) == len(h)) else 1


if __name__ == "__main__":
    sys.exit(main())
