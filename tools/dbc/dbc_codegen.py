#!/usr/bin/python3
"""Generate the ecodrive CAN codec (C++17, heap-free) from hal/ecodrive.dbc.

Usage: dbc_codegen.py <file.dbc> <out_dir>
Writes <out_dir>/ecodrive_hal/messages.hpp and <out_dir>/messages.cpp. The generated code is
table-driven: one SignalSpec per DBC signal (start bit, length, byte order, sign, factor, offset,
range) and, per message, a typed struct with encode()/decode() that range-check every signal.
Messages named <Base>_<k> with identical layouts form one object-list type <Base> with slots k.
Every message must carry E2E_CRC at 0|8 and E2E_Counter at 8|4 (the layout hal/src/e2e.cpp uses).
Codec signals live in bytes 0..7. A message with SecOCMacLength > 0 is a CAN FD frame whose bytes
8.. carry the SecOC trailer (hal/include/ecodrive_hal/secoc.hpp): SecOC_Freshness at 64|32, then
SecOC_Mac_0, SecOC_Mac_1, ... of 32 bits each; these are described in the DBC for tools and checked
here, but are not codec signals (no SignalSpec, no struct field).
"""
import os
import re
import sys

sys.dont_write_bytecode = True  # never write __pycache__ into the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dbc  # noqa: E402

UNIT_SUFFIX = {"m/s": "_mps", "m/s^2": "_mps2", "m": "_m", "s": "_s", "us": "_us",
               "step": "", "": ""}
E2E_SIGNALS = ("E2E_CRC", "E2E_Counter")
SECOC_PREFIX = "SecOC_"


def codec_signals(msg):
    """The signals the codec packs (everything but the SecOC trailer)."""
    return [s for s in msg.signals if not s.name.startswith(SECOC_PREFIX)]


def snake(name):
    s = re.sub(r"([A-Z]+)([A-Z][a-z])", r"\1_\2", name)
    s = re.sub(r"([a-z0-9])([A-Z])", r"\1_\2", s)
    return s.lower()


def const_name(label):
    return "k" + re.sub(r"[^A-Za-z0-9]", "", label[:1].upper() + label[1:])


def is_integer(sig):
    return (sig.factor == 1.0 and sig.offset == 0.0 and sig.minimum.is_integer()
            and sig.maximum.is_integer())


def field_name(sig):
    if sig.unit not in UNIT_SUFFIX:
        raise dbc.DbcError(f"{sig.name}: unit '{sig.unit}' has no C++ suffix; add it to UNIT_SUFFIX")
    return snake(sig.name) + UNIT_SUFFIX[sig.unit]


def is_enum(sig):
    if not is_integer(sig) or not sig.values:
        return False
    return all(v in sig.values for v in range(int(sig.minimum), int(sig.maximum) + 1))


def int_type(sig):
    lo, hi = int(sig.minimum), int(sig.maximum)
    if sig.length == 1 and lo == 0 and hi == 1:
        return "bool"
    for bits in (8, 16, 32, 64):
        if lo >= 0 and hi < (1 << bits):
            return f"std::uint{bits}_t"
        if lo < 0 and -(1 << (bits - 1)) <= lo and hi < (1 << (bits - 1)):
            return f"std::int{bits}_t"
    raise dbc.DbcError(f"{sig.name}: no integer type")


def cpp_type(sig):
    if is_enum(sig):
        return sig.name
    if is_integer(sig):
        return int_type(sig)
    return "double"


def fmt(x):
    r = repr(float(x))
    return r if ("e" in r or "." in r) else r + ".0"


def layout_key(msg):
    return tuple((s.name, s.start_bit, s.length, s.little_endian, s.is_signed, s.factor, s.offset,
                  s.minimum, s.maximum, s.unit) for s in msg.signals)


def group_messages(db):
    """[(type_name, [messages]), ...] in DBC order; groups are <Base>_<k>, k = 0..n-1."""
    types, seen = [], {}
    for msg in db.messages:
        m = re.match(r"^(\w+?)_(\d+)$", msg.name)
        base = m.group(1) if m else msg.name
        if base in seen:
            t = seen[base]
            if layout_key(t[1][0]) != layout_key(msg):
                raise dbc.DbcError(f"{msg.name}: layout differs from {t[1][0].name}")
            t[1].append(msg)
        else:
            t = (base, [msg], bool(m))
            seen[base] = t
            types.append(t)
    for base, msgs, grouped in types:
        if grouped:
            for k, msg in enumerate(msgs):
                if msg.name != f"{base}_{k}":
                    raise dbc.DbcError(f"{msg.name}: slots of {base} must be numbered 0..n-1 in order")
    return types


def check_e2e(msg):
    crc, ctr = msg.signals[0], msg.signals[1] if len(msg.signals) > 1 else None
    if (crc.name, crc.start_bit, crc.length, crc.little_endian) != ("E2E_CRC", 0, 8, True) or \
            ctr is None or (ctr.name, ctr.start_bit, ctr.length, ctr.little_endian) != \
            ("E2E_Counter", 8, 4, True):
        raise dbc.DbcError(f"{msg.name}: first signals must be E2E_CRC 0|8@1+ and E2E_Counter 8|4@1+")
    for sig in codec_signals(msg):
        if max(dbc.bit_positions(sig)) >= 64:
            raise dbc.DbcError(f"{msg.name}.{sig.name}: codec signals must lie in bytes 0..7")


def check_secoc(db, msg):
    """(frame flags, freshness bits, MAC bits) of a message; checks the SecOC trailer layout."""
    fv = db.message_attribute(msg, "SecOCFreshnessLength")
    mac = db.message_attribute(msg, "SecOCMacLength")
    trailer = [s for s in msg.signals if s.name.startswith(SECOC_PREFIX)]
    if msg.signals[len(msg.signals) - len(trailer):] != trailer:
        raise dbc.DbcError(f"{msg.name}: SecOC_ signals must come last")
    if mac == 0:
        if trailer or fv != 0 or db.is_fd(msg) or msg.dlc != 8:
            raise dbc.DbcError(f"{msg.name}: unauthenticated messages are classic 8-byte frames "
                               f"without SecOC_ signals")
        return 0, 0, 0
    if fv != 32 or mac % 32 != 0 or not 32 <= mac <= 128:
        raise dbc.DbcError(f"{msg.name}: SecOC needs a 32-bit freshness and a MAC of 32..128 bits "
                           f"in 32-bit steps (got {fv}, {mac})")
    if not db.is_fd(msg) or msg.dlc != 8 + (fv + mac) // 8:
        raise dbc.DbcError(f"{msg.name}: authenticated messages are CAN FD frames of "
                           f"{8 + (fv + mac) // 8} bytes")
    want = [("SecOC_Freshness", 64, fv)] + [(f"SecOC_Mac_{k}", 64 + fv + 32 * k, 32)
                                            for k in range(mac // 32)]
    got = [(s.name, s.start_bit, s.length) for s in trailer]
    if got != want or any(not s.little_endian or s.is_signed for s in trailer):
        raise dbc.DbcError(f"{msg.name}: SecOC trailer must be {want} (Intel, unsigned)")
    flags = 0x08 | (0x10 if db.message_attribute(msg, "CANFD_BRS") == 1 else 0)
    return flags, fv, mac


def generate(db, dbc_name):
    types = group_messages(db)
    for msg in db.messages:
        check_e2e(msg)
        if msg.frame_id > 0x7FF:
            raise dbc.DbcError(f"{msg.name}: extended identifiers are not used")
    H, C = [], []
    h = H.append
    c = C.append
    h("#pragma once")
    h(f"// GENERATED by tools/dbc/dbc_codegen.py from {dbc_name}. Do not edit; edit the DBC.")
    h("// Typed messages of the ecodrive CAN bus with range-checked encode/decode (heap-free).")
    h("")
    h("#include <cstddef>")
    h("#include <cstdint>")
    h("")
    h('#include "ecodrive_hal/can_frame.hpp"')
    h('#include "ecodrive_hal/signal.hpp"')
    h("")
    h("namespace ecodrive::hal {")
    h("")
    h("/// Position of each message in kMessages (DBC order).")
    h("enum class MessageIndex : std::uint8_t {")
    for i, msg in enumerate(db.messages):
        h(f"  k{msg.name} = {i},  ///< 0x{msg.frame_id:03X} {msg.name}")
    h("};")
    h(f"/// Number of messages in the DBC.")
    h(f"constexpr std::size_t kNumMessages = {len(db.messages)};")
    h("/// Layout, E2E data id and cycle time of every message, indexed by MessageIndex.")
    h("extern const MessageSpec kMessages[kNumMessages];")
    h("/// Nodes of the DBC (BU_), as bits of MessageSpec::sender and of a transmitter's allowed set.")
    h("enum class NodeId : std::uint8_t {")
    for i, n in enumerate(db.nodes):
        h(f"  k{n.capitalize()} = {i},  ///< DBC node {n}")
    h("};")
    h("/// Number of DBC nodes.")
    h(f"constexpr std::size_t kNumNodes = {len(db.nodes)};")
    h("/// Bit of a node in a node set.")
    h("constexpr std::uint8_t node_bit(NodeId n) { return static_cast<std::uint8_t>(1U << static_cast<unsigned>(n)); }")
    h("/// Name of a DBC node.")
    h("const char* node_name(NodeId n);")
    h("/// Index into kMessages of a standard identifier, or -1 if the DBC has no such message.")
    h("int message_index(std::uint32_t id);")
    h("/// Spec of a message by index.")
    h("inline const MessageSpec& message_spec(MessageIndex i) {")
    h("  return kMessages[static_cast<std::size_t>(i)];")
    h("}")
    bus = db.attributes.get("BusSpeed", db.attribute_defaults.get("BusSpeed", 500000))
    h("/// Nominal bit rate of the bus (DBC attribute BusSpeed) [bit/s].")
    h(f"constexpr std::uint32_t kBusBitrate = {bus}U;")
    data = db.attributes.get("BusSpeedData", db.attribute_defaults.get("BusSpeedData", bus))
    h("/// Data-phase bit rate of CAN FD frames with bit rate switch (DBC attribute BusSpeedData) [bit/s].")
    h(f"constexpr std::uint32_t kBusBitrateData = {data}U;")
    h("")
    for msg in db.messages:
        h(f"/// Identifier of {msg.name}.")
        h(f"constexpr std::uint32_t k{msg.name.replace('_', '')}Id = 0x{msg.frame_id:03X}U;")
    h("")
    # Enums and named values.
    done = set()
    for base, msgs, grouped in types:
        for sig in msgs[0].signals:
            if sig.name in E2E_SIGNALS or not sig.values or sig.name in done:
                continue
            done.add(sig.name)
            if is_enum(sig):
                h(f"/// {(sig.comment or sig.name).rstrip('.')} (DBC value table of {sig.name}).")
                h(f"enum class {sig.name} : std::uint8_t {{")
                for v in sorted(sig.values):
                    h(f"  {const_name(sig.values[v])} = {v},")
                h("};")
            else:
                for v in sorted(sig.values):
                    h(f"/// {sig.name} value '{sig.values[v]}'.")
                    h(f"constexpr {cpp_type(sig)} k{sig.name}{const_name(sig.values[v])[1:]} = {v};")
    h("")
    for base, msgs, grouped in types:
        msg = msgs[0]
        idx0 = db.messages.index(msg)
        if grouped:
            h(f"/// Number of {base} slots (messages {msgs[0].name}..{msgs[-1].name}).")
            h(f"constexpr std::size_t kNum{base}Slots = {len(msgs)};")
            ids = ", ".join(f"0x{m.frame_id:03X}U" for m in msgs)
            h(f"/// Identifiers of the {base} slots.")
            h(f"constexpr std::uint32_t k{base}Ids[kNum{base}Slots] = {{{ids}}};")
            h(f"/// MessageIndex of slot 0 of {base} (slots are consecutive).")
            h(f"constexpr std::size_t k{base}FirstIndex = {idx0};")
        h(f"/// Signal indices of {base} in MessageSpec::signals (for CodecResult::signal).")
        h(f"enum class {base}Signal : std::int8_t {{")
        for i, sig in enumerate(codec_signals(msg)):
            h(f"  k{sig.name.replace('_', '')} = {i},")
        h("};")
        comment = re.sub(r",? slot \d+", "", msg.comment).split(" (one frame")[0].rstrip(".")
        h(f"/// {comment or base} ({'one slot' if grouped else msg.name}; E2E fields excluded).")
        h(f"struct {base} {{")
        for sig in codec_signals(msg):
            if sig.name in E2E_SIGNALS:
                continue
            t = cpp_type(sig)
            init = "{}" if is_enum(sig) else ("false" if t == "bool" else ("0.0" if t == "double" else "0"))
            unit = f" [{sig.unit}]" if sig.unit else ""
            h(f"  {t} {field_name(sig)} = {init};  ///< {sig.comment or sig.name}{unit} "
              f"range {sig.min_text}..{sig.max_text}, step {sig.factor_text}")
        h("};")
        if grouped:
            h(f"/// Encode one {base} slot into a frame (E2E bytes left zero for e2e_protect).")
            h(f"CodecResult encode(const {base}& m, std::size_t slot, CanFrame& f);")
            h(f"/// Decode a {base} frame of any slot; m and slot written only on success.")
            h(f"CodecResult decode(const CanFrame& f, {base}& m, std::size_t& slot);")
        else:
            h(f"/// Encode {base} into a frame (E2E bytes left zero for e2e_protect).")
            h(f"CodecResult encode(const {base}& m, CanFrame& f);")
            h(f"/// Decode a {base} frame; m written only on success.")
            h(f"CodecResult decode(const CanFrame& f, {base}& m);")
        h("")
    h("}  // namespace ecodrive::hal")

    c(f"// GENERATED by tools/dbc/dbc_codegen.py from {dbc_name}. Do not edit; edit the DBC.")
    c('#include "ecodrive_hal/messages.hpp"')
    c("")
    c("namespace ecodrive::hal {")
    c("")
    c("namespace {")
    c("")
    c("// Result for a failing signal.")
    c("constexpr CodecResult fail(CodecStatus s, int signal) {")
    c("  return CodecResult{s, static_cast<std::int8_t>(signal)};")
    c("}")
    c("")
    # One signal table per type: the slots of an object-list group share their first slot's.
    table_of = {}
    for base, msgs, grouped in types:
        for m in msgs:
            table_of[m.name] = f"k{msgs[0].name}Signals"
    for msg in db.messages:
        if table_of[msg.name] != f"k{msg.name}Signals":
            continue
        c(f"constexpr SignalSpec k{msg.name}Signals[] = {{")
        for s in codec_signals(msg):
            rlo, rhi = s.raw_limits()
            c(f'    {{"{s.name}", {s.start_bit}, {s.length}, {str(s.little_endian).lower()}, '
              f'{str(s.is_signed).lower()}, {fmt(s.factor)}, {fmt(s.offset)}, {fmt(s.minimum)}, '
              f'{fmt(s.maximum)}, {rlo}LL, {rhi}LL}},')
        c("};")
    c("")
    c("}  // namespace")
    c("")
    c("const MessageSpec kMessages[kNumMessages] = {")
    for msg in db.messages:
        did = db.message_attribute(msg, "E2EDataId")
        cyc = db.message_attribute(msg, "GenMsgCycleTime")
        win = db.message_attribute(msg, "E2ESmWindow")
        mok = db.message_attribute(msg, "E2ESmMinOk")
        mer = db.message_attribute(msg, "E2ESmMaxError")
        if not (1 <= win <= 16 and 1 <= mok <= win and 0 <= mer < win):
            raise dbc.DbcError(f"{msg.name}: E2E state machine needs 1 <= MinOk <= Window <= 16, "
                               f"0 <= MaxError < Window (got {win}, {mok}, {mer})")
        if msg.sender not in db.nodes:
            raise dbc.DbcError(f"{msg.name}: sender {msg.sender} is not a node of BU_")
        rx_nodes = [r for r in msg.receivers() if r != "Vector__XXX"]
        for r in rx_nodes:
            if r not in db.nodes:
                raise dbc.DbcError(f"{msg.name}: receiver {r} is not a node of BU_")
        if not rx_nodes:
            raise dbc.DbcError(f"{msg.name}: no receiver node (every message needs one for the RX filters)")
        rx_bits = sum(1 << db.nodes.index(r) for r in rx_nodes)
        flags, fv, mac = check_secoc(db, msg)
        c(f'    {{"{msg.name}", 0x{msg.frame_id:03X}U, {msg.dlc}, {did}U, {cyc}U, '
          f'{table_of[msg.name]}, {len(codec_signals(msg))}, '
          f'{db.nodes.index(msg.sender)}U, 0x{rx_bits:02X}U, {{{win}U, {mok}U, {mer}U}}, 0x{flags:02X}U, {fv}U, {mac}U}},'
          f'  // sender {msg.sender}, receivers {",".join(rx_nodes)}')
    c("};")
    c("")
    c("const char* node_name(NodeId n) {")
    c("  switch (n) {")
    for n in db.nodes:
        c(f'    case NodeId::k{n.capitalize()}: return "{n}";')
    c("  }")
    c('  return "?";')
    c("}")
    c("")
    c("int message_index(std::uint32_t id) {")
    c("  switch (id) {")
    for i, msg in enumerate(db.messages):
        c(f"    case 0x{msg.frame_id:03X}U: return {i};")
    c("    default: return -1;")
    c("  }")
    c("}")
    c("")
    for base, msgs, grouped in types:
        msg = msgs[0]
        idx0 = db.messages.index(msg)
        # encode
        if grouped:
            c(f"CodecResult encode(const {base}& m, std::size_t slot, CanFrame& f) {{")
            c(f"  if (slot >= kNum{base}Slots) {{")
            c("    return fail(CodecStatus::kBadSlot, -1);")
            c("  }")
            c(f"  const MessageSpec& spec = kMessages[k{base}FirstIndex + slot];")
        else:
            c(f"CodecResult encode(const {base}& m, CanFrame& f) {{")
            c(f"  const MessageSpec& spec = kMessages[{idx0}];")
        c("  CanFrame out{};")
        c("  message_init_frame(spec, out);")
        decl = "CodecStatus "
        for i, sig in enumerate(codec_signals(msg)):
            if sig.name in E2E_SIGNALS:
                continue
            fn = field_name(sig)
            if is_integer(sig):
                c(f"  {decl}st = signal_encode_raw(out.data, spec.signals[{i}], "
                  f"static_cast<std::int64_t>(m.{fn}));")
            else:
                c(f"  {decl}st = signal_encode(out.data, spec.signals[{i}], m.{fn});")
            decl = ""
            c(f"  if (st != CodecStatus::kOk) {{")
            c(f"    return fail(st, {i});")
            c("  }")
        c("  f = out;")
        c("  return CodecResult{};")
        c("}")
        c("")
        # decode
        if grouped:
            c(f"CodecResult decode(const CanFrame& f, {base}& m, std::size_t& slot) {{")
            c(f"  const int index = message_index(f.id);")
            c(f"  if (index < static_cast<int>(k{base}FirstIndex) ||")
            c(f"      index >= static_cast<int>(k{base}FirstIndex + kNum{base}Slots)) {{")
            c("    return fail(CodecStatus::kWrongId, -1);")
            c("  }")
            c("  const MessageSpec& spec = kMessages[static_cast<std::size_t>(index)];")
        else:
            c(f"CodecResult decode(const CanFrame& f, {base}& m) {{")
            c(f"  const MessageSpec& spec = kMessages[{idx0}];")
        c("  const CodecStatus frame_status = message_check_frame(spec, f);")
        c("  if (frame_status != CodecStatus::kOk) {")
        c("    return fail(frame_status, -1);")
        c("  }")
        c(f"  {base} out{{}};")
        c("  std::int64_t raw = 0;")
        decl = "CodecStatus "
        for i, sig in enumerate(codec_signals(msg)):
            if sig.name in E2E_SIGNALS:
                continue
            fn = field_name(sig)
            t = cpp_type(sig)
            c(f"  {decl}st = signal_decode_raw(f.data, spec.signals[{i}], raw);")
            decl = ""
            c(f"  if (st != CodecStatus::kOk) {{")
            c(f"    return fail(st, {i});")
            c("  }")
            if t == "double":
                c(f"  out.{fn} = signal_scale(spec.signals[{i}], raw);")
            elif t == "bool":
                c(f"  out.{fn} = raw != 0;")
            else:
                c(f"  out.{fn} = static_cast<{t}>(raw);")
        c("  m = out;")
        if grouped:
            c(f"  slot = static_cast<std::size_t>(index) - k{base}FirstIndex;")
        c("  return CodecResult{};")
        c("}")
        c("")
    c("}  // namespace ecodrive::hal")
    return "\n".join(H) + "\n", "\n".join(C) + "\n"


def write_if_changed(path, text):
    if os.path.exists(path):
        with open(path, encoding="utf-8") as f:
            if f.read() == text:
                return
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        db = dbc.load(argv[1])
        hpp, cpp = generate(db, os.path.basename(argv[1]))
    except dbc.DbcError as e:
        print(f"dbc_codegen: error: {e}", file=sys.stderr)
        return 1
    os.makedirs(os.path.join(argv[2], "ecodrive_hal"), exist_ok=True)
    write_if_changed(os.path.join(argv[2], "ecodrive_hal", "messages.hpp"), hpp)
    write_if_changed(os.path.join(argv[2], "messages.cpp"), cpp)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
