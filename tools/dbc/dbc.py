"""Minimal DBC reader for the ecodrive message set (hal/ecodrive.dbc).

Understands the subset the project uses: BO_, SG_ (no multiplexing), CM_, BA_DEF_/BA_DEF_DEF_/BA_
(message and network attributes; INT and ENUM definitions, an ENUM value is its index) and VAL_.
CAN FD messages (attribute VFrameFormat StandardCAN_FD) may have the FD payload lengths. Anything it does not understand inside a BO_ block is an
error, so a DBC edit that the code generator would silently ignore cannot happen.
"""
import re
import sys
from dataclasses import dataclass, field

SG_RE = re.compile(
    r'^SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(\s*([^,]+)\s*,\s*([^)]+)\)\s*'
    r'\[\s*([^|]+)\|([^\]]+)\]\s*"([^"]*)"\s*(.*)$')
BO_RE = re.compile(r'^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)\s*$')
BA_MSG_RE = re.compile(r'^BA_\s+"(\w+)"\s+BO_\s+(\d+)\s+(-?\d+)\s*;')
BA_NET_RE = re.compile(r'^BA_\s+"(\w+)"\s+(-?\d+)\s*;')
BA_DEF_DEF_RE = re.compile(r'^BA_DEF_DEF_\s+"(\w+)"\s+(-?\d+)\s*;')
BA_DEF_DEF_STR_RE = re.compile(r'^BA_DEF_DEF_\s+"(\w+)"\s+"([^"]*)"\s*;')
BA_DEF_ENUM_RE = re.compile(r'^BA_DEF_\s+(?:BO_\s+)?"(\w+)"\s+ENUM\s+(.*);\s*$')
FD_LENGTHS = (0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64)
VFRAME_FD = (14, 15)  # VFrameFormat StandardCAN_FD, ExtendedCAN_FD
VAL_RE = re.compile(r'^VAL_\s+(\d+)\s+(\w+)\s+(.*);\s*$')
CM_BO_RE = re.compile(r'^CM_\s+BO_\s+(\d+)\s+"([^"]*)"\s*;')
CM_SG_RE = re.compile(r'^CM_\s+SG_\s+(\d+)\s+(\w+)\s+"([^"]*)"\s*;')


class DbcError(Exception):
    pass


@dataclass
class Signal:
    name: str
    start_bit: int
    length: int
    little_endian: bool
    is_signed: bool
    factor: float
    offset: float
    minimum: float
    maximum: float
    unit: str
    factor_text: str
    offset_text: str
    min_text: str
    max_text: str
    comment: str = ""
    values: dict = field(default_factory=dict)
    receivers: list = field(default_factory=list)

    def raw_limits(self):
        """Raw integer range of the declared physical range (rounded inward is an error)."""
        lo = (self.minimum - self.offset) / self.factor
        hi = (self.maximum - self.offset) / self.factor
        rlo, rhi = round(lo), round(hi)
        if abs(rlo - lo) > 1e-6 * max(1.0, abs(lo)) or abs(rhi - hi) > 1e-6 * max(1.0, abs(hi)):
            raise DbcError(f"{self.name}: range [{self.minimum}, {self.maximum}] is not a multiple "
                           f"of the factor {self.factor} from the offset {self.offset}")
        return rlo, rhi

    def representable(self):
        """Raw range the bit field can hold."""
        if self.is_signed:
            return -(1 << (self.length - 1)), (1 << (self.length - 1)) - 1
        return 0, (1 << self.length) - 1


@dataclass
class Message:
    frame_id: int
    name: str
    dlc: int
    sender: str
    signals: list = field(default_factory=list)
    comment: str = ""
    attributes: dict = field(default_factory=dict)

    def receivers(self):
        """Nodes named as receiver of any of the message's signals, in first-seen order."""
        out = []
        for s in self.signals:
            out += [r for r in s.receivers if r not in out]
        return out

    def signal(self, name):
        for s in self.signals:
            if s.name == name:
                return s
        raise DbcError(f"{self.name}: no signal {name}")


@dataclass
class Database:
    messages: list
    attributes: dict
    attribute_defaults: dict
    nodes: list = field(default_factory=list)

    def is_fd(self, msg):
        """True if the message is a CAN FD frame (VFrameFormat StandardCAN_FD / ExtendedCAN_FD)."""
        return msg.attributes.get("VFrameFormat",
                                  self.attribute_defaults.get("VFrameFormat", 0)) in VFRAME_FD

    def message_attribute(self, msg, name):
        if name in msg.attributes:
            return msg.attributes[name]
        if name in self.attribute_defaults:
            return self.attribute_defaults[name]
        raise DbcError(f"{msg.name}: attribute {name} has no value and no default")


def load(path):
    """Parse a DBC file into a Database; raises DbcError with the line number on bad input."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    messages, by_id = [], {}
    attrs, defaults = {}, {}
    nodes = []
    enums = {}
    current = None
    for no, raw in enumerate(lines, 1):
        line = raw.strip()
        try:
            if not line:
                current = None
                continue
            if line.startswith("BU_:"):
                nodes = line[4:].split()
                if len(set(nodes)) != len(nodes) or len(nodes) > 8:
                    raise DbcError("BU_: duplicate node or more than 8 nodes")
                continue
            if line.startswith("BO_ "):
                m = BO_RE.match(line)
                if not m:
                    raise DbcError("bad BO_ line")
                fid = int(m.group(1))
                if fid in by_id:
                    raise DbcError(f"duplicate frame id {fid}")
                current = Message(fid, m.group(2), int(m.group(3)), m.group(4))
                messages.append(current)
                by_id[fid] = current
            elif line.startswith("SG_ "):
                if current is None:
                    raise DbcError("SG_ outside a BO_ block")
                m = SG_RE.match(line)
                if not m:
                    raise DbcError("bad or unsupported SG_ line (multiplexing is not supported)")
                g = m.groups()
                sig = Signal(g[0], int(g[1]), int(g[2]), g[3] == "1", g[4] == "-",
                             float(g[5]), float(g[6]), float(g[7]), float(g[8]), g[9],
                             g[5].strip(), g[6].strip(), g[7].strip(), g[8].strip())
                sig.receivers = [r for r in re.split(r"[\s,]+", g[10].strip()) if r]
                if any(s.name == sig.name for s in current.signals):
                    raise DbcError(f"duplicate signal {sig.name}")
                current.signals.append(sig)
            elif line.startswith("BA_DEF_DEF_"):
                m = BA_DEF_DEF_RE.match(line)
                if m:
                    defaults[m.group(1)] = int(m.group(2))
                m = BA_DEF_DEF_STR_RE.match(line)
                if m and m.group(1) in enums:
                    if m.group(2) not in enums[m.group(1)]:
                        raise DbcError(f"default '{m.group(2)}' is not a value of {m.group(1)}")
                    defaults[m.group(1)] = enums[m.group(1)].index(m.group(2))
            elif line.startswith("BA_DEF_ "):
                m = BA_DEF_ENUM_RE.match(line)
                if m:
                    enums[m.group(1)] = re.findall(r'"([^"]*)"', m.group(2))
            elif line.startswith("BA_ "):
                m = BA_MSG_RE.match(line)
                if m:
                    fid = int(m.group(2))
                    if fid not in by_id:
                        raise DbcError(f"attribute for unknown frame id {fid}")
                    by_id[fid].attributes[m.group(1)] = int(m.group(3))
                else:
                    m = BA_NET_RE.match(line)
                    if not m:
                        raise DbcError("unsupported BA_ line")
                    attrs[m.group(1)] = int(m.group(2))
            elif line.startswith("VAL_ "):
                m = VAL_RE.match(line)
                if not m:
                    raise DbcError("bad VAL_ line")
                fid = int(m.group(1))
                sig = by_id[fid].signal(m.group(2))
                for v, label in re.findall(r'(-?\d+)\s+"([^"]*)"', m.group(3)):
                    sig.values[int(v)] = label
            elif line.startswith("CM_ BO_"):
                m = CM_BO_RE.match(line)
                if m:
                    by_id[int(m.group(1))].comment = m.group(2)
            elif line.startswith("CM_ SG_"):
                m = CM_SG_RE.match(line)
                if m:
                    by_id[int(m.group(1))].signal(m.group(2)).comment = m.group(3)
            elif current is not None:
                raise DbcError("unexpected line inside a BO_ block")
        except (DbcError, KeyError, ValueError) as e:
            raise DbcError(f"{path}:{no}: {e}") from e
    db = Database(messages, attrs, defaults, nodes)
    validate(db)
    return db


def bit_positions(sig):
    """Payload bit indices (byte*8 + bit, bit 0 = LSB of byte 0) a signal occupies."""
    if sig.little_endian:
        return [sig.start_bit + i for i in range(sig.length)]
    # Motorola: start bit is the MSB in the DBC's sawtooth numbering.
    pos, out = sig.start_bit, []
    for _ in range(sig.length):
        out.append(pos)
        pos = pos - 1 if pos % 8 != 0 else pos + 15
    return out


def validate(db):
    """Layout checks: signals inside the payload, no overlaps, ranges representable."""
    for msg in db.messages:
        if db.is_fd(msg):
            if msg.dlc not in FD_LENGTHS:
                raise DbcError(f"{msg.name}: length {msg.dlc} is not a CAN FD payload length")
        elif not 0 <= msg.dlc <= 8:
            raise DbcError(f"{msg.name}: DLC {msg.dlc} is not classic CAN")
        used = {}
        for sig in msg.signals:
            if not 1 <= sig.length <= 64:
                raise DbcError(f"{msg.name}.{sig.name}: bad length")
            if sig.factor <= 0:
                raise DbcError(f"{msg.name}.{sig.name}: factor must be positive")
            for b in bit_positions(sig):
                if b < 0 or b >= 8 * msg.dlc:
                    raise DbcError(f"{msg.name}.{sig.name}: bit {b} outside the payload")
                if b in used:
                    raise DbcError(f"{msg.name}.{sig.name}: overlaps {used[b]} at bit {b}")
                used[b] = sig.name
            rlo, rhi = sig.raw_limits()
            plo, phi = sig.representable()
            if rlo < plo or rhi > phi or rlo > rhi:
                raise DbcError(f"{msg.name}.{sig.name}: raw range [{rlo}, {rhi}] does not fit "
                               f"{sig.length} bits")


if __name__ == "__main__":
    d = load(sys.argv[1])
    for m in d.messages:
        print(hex(m.frame_id), m.name, [s.name for s in m.signals])
