#!/usr/bin/python3
"""Worst-case stack depth of an entry point from GCC's -fstack-usage / -fcallgraph-info=su.

Merges the per-object call graphs (.ci, VCG) and frame sizes found under the given roots,
resolves TU-local symbols within their TU, and computes the deepest call chain from each entry.
Functions without compiler data (newlib, libgcc) get their frame from the linked ELF's
disassembly (push/stmdb/vpush/sub sp prologue, plus their own bl/b.w callees).

Fails (exit 1) when, reachable from an entry:
  * a call cycle exists (recursion: no static bound),
  * a frame is dynamic and not bounded (alloca, VLA),
  * an indirect call is not covered by --indirect CALLER_REGEX=TARGET_REGEX,
  * a callee has no data at all (not compiled with -fstack-usage, not in the ELF),
  * the bound plus the exception allowance exceeds --limit (the reserved stack).

Usage: stack_bound.py --root DIR [--root DIR...] --entry NAME [--entry NAME...]
         [--elf image.elf --objdump arm-none-eabi-objdump] [--cxxfilt arm-none-eabi-c++filt]
         [--indirect CALLER_RE=TARGET_RE] [--limit BYTES] [--exception-bytes N] [--json OUT]
NAME is a mangled symbol or the start of a demangled one (e.g. "ecodrive::controller_step(").
"""
import argparse
import json
import os
import re
import subprocess
import sys

NODE_RE = re.compile(r'node:\s*\{\s*title:\s*"([^"]*)"\s*label:\s*"([^"]*)"')
EDGE_RE = re.compile(r'edge:\s*\{\s*sourcename:\s*"([^"]*)"\s*targetname:\s*"([^"]*)"')
SIZE_RE = re.compile(r'(\d+) bytes \(([a-z,]+)\)')
INDIRECT = "__indirect_call"


def is_local(name):
    """Internal-linkage names: static (_ZL), anonymous namespace, compiler clones."""
    return name.startswith("_ZL") or "_GLOBAL__N" in name or "." in name


def load_graph(roots):
    """Return (defs, edges): defs[key] = (bytes, qualifier, tu), edges[key] = set(callee keys)."""
    per_tu = []
    for root in roots:
        for dirpath, _dirs, files in os.walk(root):
            for f in sorted(files):
                if f.endswith(".ci"):
                    path = os.path.join(dirpath, f)
                    with open(path, encoding="utf-8", errors="replace") as fh:
                        text = fh.read()
                    nodes = {}
                    for title, label in NODE_RE.findall(text):
                        m = SIZE_RE.search(label)
                        if m:
                            nodes[title] = (int(m.group(1)), m.group(2))
                    per_tu.append((path, nodes, EDGE_RE.findall(text)))
    defs = {}
    edges = {}

    def key(tu, nodes, name):
        return f"{tu}::{name}" if (name in nodes and is_local(name)) else name

    for tu, nodes, _ in per_tu:
        for name, (size, qual) in nodes.items():
            k = key(tu, nodes, name)
            old = defs.get(k)
            if old is None or size > old[0] or ("dynamic" in qual and "dynamic" not in old[1]):
                defs[k] = (size, qual, tu)
            edges.setdefault(k, set())
    for tu, nodes, tu_edges in per_tu:
        for src, dst in tu_edges:
            edges.setdefault(key(tu, nodes, src), set()).add(key(tu, nodes, dst) if dst != INDIRECT else INDIRECT)
    return defs, edges


PUSH_RE = re.compile(r'\b(push|stmdb\s+sp!,)\s*\{([^}]*)\}')
VPUSH_RE = re.compile(r'\bvpush\s*\{([^}]*)\}')
SUBSP_RE = re.compile(r'\bsub(?:\.w)?\s+sp,\s*(?:sp,\s*)?#(\d+)')
CALL_RE = re.compile(r'\b(?:bl|blx|b\.w|b)\s+[0-9a-f]+\s+<([^>+]+)>')
FUNC_RE = re.compile(r'^[0-9a-f]+ <([^>]+)>:$')


def count_regs(spec, width):
    n = 0
    for part in spec.split(","):
        part = part.strip()
        m = re.match(r'([a-z]+)(\d+)-[a-z]+(\d+)', part)
        n += (int(m.group(3)) - int(m.group(2)) + 1) if m else (1 if part else 0)
    return n * width


def elf_frames(elf, objdump):
    """Frame bytes and callees of every function in the ELF, from its disassembly."""
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", elf], check=True,
                         capture_output=True, text=True).stdout
    frames, calls, cur = {}, {}, None
    for line in out.splitlines():
        m = FUNC_RE.match(line.strip())
        if m:
            cur = m.group(1)
            frames[cur] = 0
            calls[cur] = set()
            continue
        if cur is None:
            continue
        m = PUSH_RE.search(line)
        if m:
            frames[cur] += count_regs(m.group(2), 4)
        m = VPUSH_RE.search(line)
        if m:
            frames[cur] += count_regs(m.group(1), 8)
        m = SUBSP_RE.search(line)
        if m:
            frames[cur] += int(m.group(1))
        m = CALL_RE.search(line)
        if m and m.group(1) != cur:
            calls[cur].add(m.group(1))
    return frames, calls


def demangle_all(names, cxxfilt):
    names = list(names)
    try:
        res = subprocess.run([cxxfilt], input="\n".join(n.split("::")[-1] if "/" in n else n for n in names),
                             capture_output=True, text=True, check=True).stdout.splitlines()
        return dict(zip(names, res))
    except (OSError, subprocess.CalledProcessError):
        return {n: n for n in names}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", action="append", required=True)
    ap.add_argument("--entry", action="append", required=True)
    ap.add_argument("--elf")
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--cxxfilt", default="arm-none-eabi-c++filt")
    ap.add_argument("--indirect", action="append", default=[])
    ap.add_argument("--limit", type=int, default=0)
    ap.add_argument("--handler", action="append", default=[],
                    help="exception handler running on the same stack; the deepest handler plus "
                         "--exception-frame is added to the worst entry")
    ap.add_argument("--exception-frame", type=int, default=104,
                    help="bytes the core stacks on exception entry (26 words with FP context)")
    ap.add_argument("--json")
    args = ap.parse_args()

    defs, edges = load_graph(args.root)
    if not defs:
        print("stack_bound: FAIL: no .ci call graphs under " + ", ".join(args.root))
        return 1
    elf_f, elf_c = elf_frames(args.elf, args.objdump) if args.elf else ({}, {})
    names = set(defs) | {c for cs in edges.values() for c in cs} | set(elf_f)
    dem = demangle_all(sorted(names), args.cxxfilt)
    indirect_rules = []
    for rule in args.indirect:
        caller, _, target = rule.partition("=")
        indirect_rules.append((re.compile(caller), re.compile(target)))

    errors = []
    memo = {}
    on_path = set()

    def frame_and_callees(k):
        if k in defs:
            size, qual, _tu = defs[k]
            if "dynamic" in qual and "bounded" not in qual:
                errors.append(f"unbounded dynamic frame in {dem.get(k, k)} ({defs[k][2]})")
            callees = set(edges.get(k, ()))
            if INDIRECT in callees:
                callees.discard(INDIRECT)
                targets, covered = set(), False
                for cre, tre in indirect_rules:
                    if cre.search(dem.get(k, k)):
                        covered = True
                        # Targets with compiler data, or (libc: memset behind mbedtls' volatile
                        # pointer) with a frame from the ELF only.
                        targets |= {n for n in defs if tre.search(dem.get(n, n))}
                        targets |= {n for n in elf_f if n not in defs and tre.search(n)}
                if not covered:
                    errors.append(f"indirect call in {dem.get(k, k)} without an --indirect rule")
                callees |= targets
            return size, callees
        bare = k.split("::")[-1] if ".ci::" in k else k
        if bare in elf_f:
            return elf_f[bare], elf_c.get(bare, set())
        errors.append(f"no stack data for {dem.get(k, k)} (not compiled with -fstack-usage, not in the ELF)")
        return 0, set()

    def depth(k):
        # Longest path from k (bytes, path); a node on the current path again is recursion.
        if k in memo:
            return memo[k]
        if k in on_path:
            errors.append(f"recursion: {dem.get(k, k)} is reachable from itself")
            return 0, [k]
        on_path.add(k)
        size, callees = frame_and_callees(k)
        best, best_path = 0, []
        for c in sorted(callees):
            d, p = depth(c)
            if d > best:
                best, best_path = d, p
        on_path.discard(k)
        memo[k] = (size + best, [k] + best_path)
        return memo[k]

    sys.setrecursionlimit(10000)
    report = {"entries": [], "handlers": []}

    def bounds_of(entry_names, kind):
        worst_here = 0
        for e in entry_names:
            matches = [k for k in names if k == e or dem.get(k, k).startswith(e)]
            matches = [m for m in matches if m in defs or m in elf_f] or matches
            if not matches:
                errors.append(f"{kind} {e} not found in the call graphs")
                continue
            for k in sorted(set(matches)):
                d, path = depth(k)
                worst_here = max(worst_here, d)
                frames = [(dem.get(p, p), frame_and_callees(p)[0] if (p in defs or p in elf_f) else 0)
                          for p in path]
                report["entries" if kind == "entry" else "handlers"].append({"name": dem.get(k, k), "bound_bytes": d, "path": frames})
                print(f"stack_bound: {kind} {dem.get(k, k)}: {d} bytes")
                for name, fb in frames:
                    print(f"    {fb:7d}  {name}")
        return worst_here

    worst_entry = bounds_of(args.entry, "entry")
    worst_handler = bounds_of(args.handler, "handler")
    worst = worst_entry + ((worst_handler + args.exception_frame) if args.handler else 0)
    if args.handler:
        print(f"stack_bound: worst = {worst_entry} (entries) + {worst_handler} (handler) + "
              f"{args.exception_frame} (exception frame) = {worst} bytes")
    report["worst_bytes"] = worst
    report["limit_bytes"] = args.limit
    report["errors"] = sorted(set(errors))
    if args.limit and worst > args.limit:
        report["errors"].append(f"bound {worst} bytes exceeds the reserved stack of {args.limit} bytes")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(report, fh, indent=1)
    for err in report["errors"]:
        print("stack_bound: FAIL: " + err)
    if report["errors"]:
        return 1
    print(f"stack_bound: OK: worst {worst} bytes" + (f" <= reserved {args.limit}" if args.limit else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
