#!/usr/bin/python3
"""Bus load of a DBC's periodic messages at its bit rate, worst-case bit stuffing.

Usage: busload.py <file.dbc> [--bitrate BPS] [--max-load FRACTION]
Classic CAN data frame, 11-bit id, n data bytes: 44 + 8n bits of frame before stuffing
(SOF, id, RTR, IDE, r0, DLC, data, CRC = 34 + 8n stuffable bits; CRC delimiter, ACK, EOF = 10
fixed), plus the 3-bit interframe space; worst case one stuff bit per 4 stuffable bits after the
first: floor((34 + 8n - 1) / 4). n = 8: 111 + 24 = 135 bits. Extended ids: 54 stuffable + 8n.
Exits 1 if the total exceeds --max-load.
"""
import argparse
import os
import sys

sys.dont_write_bytecode = True  # never write __pycache__ into the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dbc  # noqa: E402


def frame_bits(dlc, extended=False, stuffing=True):
    """Bits on the wire of one classic CAN data frame including the interframe space."""
    stuffable = (54 if extended else 34) + 8 * dlc
    fixed = 10 + 3
    stuff = (stuffable - 1) // 4 if stuffing else 0
    return stuffable + fixed + stuff


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dbc")
    ap.add_argument("--bitrate", type=int, default=None)
    ap.add_argument("--max-load", type=float, default=None)
    a = ap.parse_args(argv)
    db = dbc.load(a.dbc)
    bitrate = a.bitrate or db.attributes.get("BusSpeed", db.attribute_defaults.get("BusSpeed"))
    total_nom = total_worst = 0.0
    print(f"{'message':<18}{'id':>6}{'cycle ms':>10}{'frames/s':>10}{'bits nom':>10}"
          f"{'bits worst':>12}{'load worst %':>14}")
    for m in db.messages:
        cyc = db.message_attribute(m, "GenMsgCycleTime")
        if cyc <= 0:
            continue
        rate = 1000.0 / cyc
        ext = m.frame_id > 0x7FF
        nom, worst = frame_bits(m.dlc, ext, False), frame_bits(m.dlc, ext, True)
        total_nom += rate * nom
        total_worst += rate * worst
        print(f"{m.name:<18}{m.frame_id:>#6x}{cyc:>10}{rate:>10.1f}{nom:>10}{worst:>12}"
              f"{100.0 * rate * worst / bitrate:>14.2f}")
    print(f"total at {bitrate} bit/s: {total_worst:.0f} bit/s worst case = "
          f"{100.0 * total_worst / bitrate:.2f} % (no stuffing: {100.0 * total_nom / bitrate:.2f} %)")
    if a.max_load is not None and total_worst / bitrate > a.max_load:
        print(f"busload: worst-case load above {100.0 * a.max_load:.0f} %", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
