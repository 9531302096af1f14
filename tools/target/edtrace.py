"""Shared reader of ecodrive trace files (docs/target.md "Trace format") and of the enums that
name their fields, for profile_report.py and trace_compare.py."""
import re
import struct

MAGIC = b"EDTRACE\0"
KIND_NAMES = {1: "input", 2: "output", 3: "profile"}


def enum_names(hpp, enum):
    """{value: name} of `enum class <enum>` in a header, without its kCount terminator."""
    with open(hpp, encoding="utf-8") as fh:
        body = re.search(r'enum class ' + enum + r'[^{]*\{(.*?)\};', fh.read(), re.S).group(1)
    return {int(v): n for n, v in re.findall(r'\b(k\w+)\s*=\s*(\d+)', body) if n != "kCount"}


def read_body(path, kind):
    """(fields, body bytes) of a version 1 trace of `kind`; ValueError naming what is wrong."""
    with open(path, "rb") as fh:
        data = fh.read()
    if len(data) < 24 or data[:8] != MAGIC:
        raise ValueError(f"{path}: not an ecodrive trace")
    version, got, fields, _cfg = struct.unpack_from("<4I", data, 8)
    if version != 1 or got != kind:
        raise ValueError(f"{path}: version {version} kind {got}, expected a version 1 {KIND_NAMES[kind]} trace")
    body = data[24:]
    if fields == 0 or len(body) % (8 * fields):
        raise ValueError(f"{path}: ends inside a record")
    return fields, body
