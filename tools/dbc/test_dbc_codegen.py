#!/usr/bin/python3
"""Checks that the DBC reader and the code generator reject bad message definitions with a named
error instead of generating wrong code. Usage: test_dbc_codegen.py <hal/ecodrive.dbc>"""
import os
import re
import sys
import tempfile

sys.dont_write_bytecode = True  # never write __pycache__ into the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dbc  # noqa: E402
import dbc_codegen  # noqa: E402

GOOD_EGO = ' SG_ EgoSpeed : 12|14@1+ (0.01,0) [0|150] "m/s" ECU'
CASES = {
    "overlap": (GOOD_EGO, ' SG_ EgoSpeed : 10|14@1+ (0.01,0) [0|150] "m/s" ECU', "overlaps"),
    "outside payload": (GOOD_EGO, ' SG_ EgoSpeed : 150|14@1+ (0.01,0) [0|150] "m/s" ECU',
                        "outside the payload"),
    "range too big for the field": (GOOD_EGO, ' SG_ EgoSpeed : 12|14@1+ (0.01,0) [0|200] "m/s" ECU',
                                    "does not fit"),
    "range not a multiple of the step": (GOOD_EGO,
                                         ' SG_ EgoSpeed : 12|14@1+ (0.01,0) [0|150.005] "m/s" ECU',
                                         "not a multiple"),
    "unknown unit": (GOOD_EGO, ' SG_ EgoSpeed : 12|14@1+ (0.01,0) [0|150] "km/h" ECU', "unit"),
    "multiplexed signal": (GOOD_EGO, ' SG_ EgoSpeed m0 : 12|14@1+ (0.01,0) [0|150] "m/s" ECU',
                           "multiplexing"),
    "missing E2E CRC": (' SG_ E2E_CRC : 0|8@1+ (1,0) [0|255] "" ECU',
                        ' SG_ E2E_Crc : 0|8@1+ (1,0) [0|255] "" ECU', "E2E_CRC"),
    "not an FD length": ("BO_ 256 EgoState: 20 VEHICLE", "BO_ 256 EgoState: 21 VEHICLE",
                         "not a CAN FD payload length"),
    "trailer does not fit the length": ("BO_ 256 EgoState: 20 VEHICLE",
                                        "BO_ 256 EgoState: 24 VEHICLE", "CAN FD frames of 20 bytes"),
    "long classic frame": ("BO_ 768 Heartbeat: 8 ECU", "BO_ 768 Heartbeat: 12 ECU", "not classic CAN"),
    "MAC shorter than declared": (' SG_ SecOC_Mac_1 : 128|32@1+ (1,0) [0|4294967295] "" ECU',
                                  ' SG_ SecOC_Mac_1 : 128|16@1+ (1,0) [0|65535] "" ECU',
                                  "SecOC trailer must be"),
    "classic message with a trailer": ('BA_ "SecOCMacLength" BO_ 256 64;',
                                       'BA_ "SecOCMacLength" BO_ 256 0;',
                                       "unauthenticated messages are classic 8-byte frames"),
    "receiver not a node": (GOOD_EGO, ' SG_ EgoSpeed : 12|14@1+ (0.01,0) [0|150] "m/s" ECU,BRAKE',
                            "receiver BRAKE is not a node of BU_"),
    "unknown enum default": ('BA_DEF_DEF_ "VFrameFormat" "StandardCAN";',
                             'BA_DEF_DEF_ "VFrameFormat" "CANXL";', "is not a value of VFrameFormat"),
}


def main(argv):
    text = open(argv[1], encoding="utf-8").read()
    # The real DBC generates.
    dbc_codegen.generate(dbc.load(argv[1]), "ecodrive.dbc")
    failed = 0
    for name, (old, new, expect) in CASES.items():
        first_ego = text.index("BO_ 256 EgoState")
        head, tail = text[:first_ego], text[first_ego:]
        assert old in tail, name
        bad = head + tail.replace(old, new, 1)
        with tempfile.NamedTemporaryFile("w", suffix=".dbc", delete=False) as f:
            f.write(bad)
            path = f.name
        try:
            dbc_codegen.generate(dbc.load(path), "bad.dbc")
            print(f"FAIL {name}: accepted")
            failed += 1
        except dbc.DbcError as e:
            if not expect or not re.search(re.escape(expect), str(e)):
                print(f"FAIL {name}: wrong error: {e}")
                failed += 1
            else:
                print(f"PASS {name}: {e}")
        finally:
            os.unlink(path)
    print(f"{len(CASES) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
