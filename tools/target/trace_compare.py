#!/usr/bin/python3
"""Compare two output traces (ECU image vs host replay of the same input trace).

Default: every value must be bit-identical (the target and the host run the same source with
-ffp-contract=off and IEEE binary64; docs/target.md "Equivalence"). With --tol T, continuous
fields may differ by at most T * (1 + |host value|) and discrete fields (modes, flags, ids,
statuses, iteration counts; --discrete) must still match exactly. Field names come from
target/common/ecu_step.hpp (enum OutputField).
Usage: trace_compare.py <target.trace> <host.trace> [--tol T] [--json out.json]
"""
import argparse
import json
import math
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from edtrace import enum_names, read_body  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_HPP = os.path.join(HERE, "..", "..", "target", "common", "ecu_step.hpp")
CONTINUOUS = {"kAccelCommand", "kPowertrainCommand", "kPLeader", "kQp0Objective", "kQp1Objective"}


def field_names(hpp):
    return enum_names(hpp, "OutputField")


def read_trace(path):
    fields, body = read_body(path, 2)
    n = len(body) // 8
    return fields, struct.unpack_from(f"<{n}d", body), struct.unpack_from(f"<{n}Q", body)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("target")
    ap.add_argument("host")
    ap.add_argument("--tol", type=float, default=None)
    ap.add_argument("--fields-hpp", default=DEFAULT_HPP)
    ap.add_argument("--json")
    args = ap.parse_args()
    names = field_names(args.fields_hpp)
    ft, vt, bt = read_trace(args.target)
    fh_, vh, bh = read_trace(args.host)
    errors = []
    if ft != fh_ or ft != len(names):
        errors.append(f"field counts differ: target {ft}, host {fh_}, ecu_step.hpp {len(names)}")
    if len(vt) != len(vh):
        errors.append(f"step counts differ: target {len(vt) // max(ft, 1)}, host {len(vh) // max(fh_, 1)}")
    n = min(len(vt), len(vh))
    identical = sum(1 for i in range(n) if bt[i] == bh[i])
    worst = {}
    for i in range(n):
        if bt[i] == bh[i]:
            continue
        name = names.get(i % ft, str(i % ft))
        a, b = vt[i], vh[i]
        diff = abs(a - b) if not (math.isnan(a) or math.isnan(b)) else math.inf
        rel = diff / (1.0 + abs(b))
        if rel > worst.get(name, (0.0, 0))[0]:
            worst[name] = (rel, i // ft)
        if args.tol is None:
            ok = False
        elif name in CONTINUOUS:
            ok = rel <= args.tol
        else:
            ok = False
        if not ok and len(errors) < 20:
            errors.append(f"step {i // ft} field {name}: target {a!r} host {b!r}")
    print(f"trace_compare: {n // max(ft, 1)} steps, {n} values, {identical} bit-identical "
          f"({100.0 * identical / max(n, 1):.2f} %)")
    for name, (rel, step) in sorted(worst.items()):
        print(f"trace_compare: {name}: max |diff| / (1 + |host|) = {rel:.3e} (step {step})")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"values": n, "identical": identical, "worst": worst, "errors": errors}, fh, indent=1)
    for e in errors:
        print("trace_compare: FAIL: " + e)
    if errors:
        return 1
    print("trace_compare: OK (" + ("bit for bit" if args.tol is None else f"tolerance {args.tol:g}") + ")")
    return 0


if __name__ == "__main__":
    sys.exit(main())
