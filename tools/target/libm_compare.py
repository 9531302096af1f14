#!/usr/bin/python3
"""Compare newlib's exp/log/log1p (records written by the ecu_libm_probe image) with the host's
libm (glibc, via Python's math module): how many results differ, and by how many ulps.
Usage: libm_compare.py <probe.bin>
"""
import math
import struct
import sys


def ulps(a, b):
    ia = struct.unpack("<q", struct.pack("<d", a))[0]
    ib = struct.unpack("<q", struct.pack("<d", b))[0]
    return abs(ia - ib)


def main():
    data = open(sys.argv[1], "rb").read()
    recs = [struct.unpack_from("<4d", data, i) for i in range(0, len(data) - 31, 32)]
    u_of = lambda i: (i + 0.5) / len(recs)
    diff = {"exp": [], "log": [], "log1p": []}
    for i, (x, e, lg, l1) in enumerate(recs):
        u = u_of(i)
        for name, host, tgt in (("exp", math.exp(x), e), ("log", math.log(u), lg), ("log1p", math.log1p(-u), l1)):
            if struct.pack("<d", host) != struct.pack("<d", tgt):
                diff[name].append(ulps(host, tgt))
    for name, d in diff.items():
        print(f"libm_compare: {name}: {len(d)} of {len(recs)} results differ"
              + (f", at most {max(d)} ulp" if d else ""))
    return 1 if any(diff.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
