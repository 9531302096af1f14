#!/usr/bin/python3
"""Instruction report of the SIL-recorded traces on the ECU image and the worst-case bound.

Reads the per-trace results of run_sil_trace_checks.sh (<runs>/<name>.status, .profile.trace,
.image.log, .compare.json), the manifest of record_traces (group paper / random per trace) and the
log of the worst-case probe image (target/worst_case/worst_case_probe.cpp), and writes into --out:
  report.md  max / p99 / median instructions per step and per part over the paper runs, the
             randomized suite and both; bit equality; the worst-case bound
             game_slice + 2 x qp_at_cap + rest against the budget of image.hpp, and the QP
             iteration cap that would make it hold;
  steps.csv  one row per trace step: instructions per part and rest = step - game - QP solves - envelope;
  parts.csv  the per-part statistics of report.md.
Fails (exit 1) when a trace run failed, a trace is not bit-identical to the host replay, or a
step exceeds the hard ceiling (budget_ceiling_instructions, printed by the image from image.hpp).
Usage: sil_trace_report.py --runs DIR --manifest manifest.csv --probe-log LOG --out DIR
"""
import argparse
import csv
import json
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from profile_report import DEFAULT_HPP, part_names, percentile, read_profile  # noqa: E402

QP_PARTS = ("kQpSolve0", "kQpSolve1")


def kv_of(path, prefix):
    with open(path, encoding="utf-8", errors="replace") as fh:
        return {k: int(v) for k, v in re.findall(prefix + r'([\w.]+)=(\d+)', fh.read())}


def stats(vals):
    s = sorted(vals)
    return {"steps": len(s), "median": percentile(s, 50), "p99": percentile(s, 99), "max": s[-1] if s else 0}


# Scan grid of worst_case_probe.cpp (game_probe "scan_<i><j>"): ego in the cut-in's lane at the
# cut-in's s + SCAN_OFFSETS[i], speed SCAN_SPEEDS[j]; cut-in at s = 30 m, 16 m/s.
SCAN_OFFSETS = (-15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0)
SCAN_SPEEDS = (12.0, 20.0, 25.0)


def scene_text(tag):
    m = re.fullmatch(r"scan_(\d)(\d)", tag)
    if not m:
        return tag
    i, j = int(m.group(1)), int(m.group(2))
    return f"ego in the cut-in lane at {SCAN_OFFSETS[i]:+.0f} m, {SCAN_SPEEDS[j]:.0f} m/s"


def fmt(n):
    return f"{n:,}"


def qp_figures(kv, q):
    """Points (iterations, instructions) of the cap sweep at delay q and the derived figures."""
    p = f"qp.q{q}."
    tags = ["cap_1", "cap_25pct", "cap_50pct", "cap_75pct", "cap_minus_1", "at_cap", "uncapped"]
    pts = sorted({(kv[p + t + ".iterations"], kv[p + t + ".instructions"]) for t in tags if p + t + ".iterations" in kv})
    slope = max((b[1] - a[1]) / (b[0] - a[0]) for a, b in zip(pts, pts[1:]) if b[0] > a[0])
    at_cap = max(kv[p + "at_cap.instructions"], kv.get(p + "warm_free_to_hard.instructions", 0))
    return {"n": kv[p + "n"], "m": kv[p + "m"], "cap": kv[p + "cap"], "points": pts, "slope": slope,
            "first": kv[p + "cap_1.instructions"], "at_cap": at_cap,
            "at_cap_cold": kv[p + "at_cap.instructions"], "at_cap_iterations": kv[p + "at_cap.iterations"],
            "at_cap_status": kv[p + "at_cap.status"],
            "uncapped_iterations": kv[p + "uncapped.iterations"], "uncapped": kv[p + "uncapped.instructions"],
            "warm_full_to_free": kv.get(p + "warm_full_to_free.instructions", 0),
            "warm_free_to_hard": kv.get(p + "warm_free_to_hard.instructions", 0)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", required=True)
    ap.add_argument("--manifest", required=True)
    ap.add_argument("--probe-log", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--profile-hpp", default=DEFAULT_HPP)
    args = ap.parse_args()
    names = part_names(args.profile_hpp)
    with open(args.manifest, encoding="utf-8") as fh:
        manifest = list(csv.DictReader(fh))
    failures = []
    ceiling = aim = None
    per_part = {g: {n: [] for n in names.values()} for g in ("paper", "random")}
    rest = {"paper": [], "random": []}
    envelope_traces_max = 0
    worst = {g: (0, "", 0) for g in ("paper", "random")}
    bits = {"values": 0, "identical": 0}
    worst_nogame = (0, "", 0)
    steps_over = steps_over_game = 0

    def ceiling_of(kv):
        return kv.get("budget_ceiling_instructions", 0) or float("inf")
    paper_rows = []
    steps_csv = open(os.path.join(args.out, "steps.csv"), "w", encoding="utf-8", newline="")
    sw = csv.writer(steps_csv)
    sw.writerow(["trace", "group", "step"] + [names[i] for i in sorted(names)] + ["rest"])
    for row in manifest:
        name, group = row["name"], row["group"]
        base = os.path.join(args.runs, name)
        try:
            with open(base + ".status", encoding="utf-8") as fh:
                status = fh.read().strip()
        except OSError:
            status = "not_run"
        if not status.startswith("ok_"):
            failures.append(f"{name}: {status}")
        if not os.path.exists(base + ".profile.trace"):
            continue
        kv = kv_of(base + ".image.log", r'ecodrive-target: ')
        if "budget_ceiling_instructions" in kv:
            ceiling, aim = kv["budget_ceiling_instructions"], kv["budget_aim_instructions"]
        if os.path.exists(base + ".compare.json"):
            with open(base + ".compare.json", encoding="utf-8") as fh:
                cj = json.load(fh)
            bits["values"] += cj["values"]
            bits["identical"] += cj["identical"]
        records = read_profile(base + ".profile.trace")
        trace_worst = (0, 0)
        for r in records:
            counts = {names[i]: r[1 + i] for i in sorted(names)}
            rs = counts["kStep"] - counts["kGame"] - counts.get("kEnvelope", 0) - sum(counts[p] for p in QP_PARTS)
            rest[group].append(rs)
            envelope_traces_max = max(envelope_traces_max, counts.get("kEnvelope", 0))
            for n, v in counts.items():
                if v > 0:
                    per_part[group][n].append(v)
            if counts["kGame"] == 0 and counts["kStep"] > worst_nogame[0]:
                worst_nogame = (counts["kStep"], name, r[0])
            steps_over += counts["kStep"] > ceiling_of(kv)
            steps_over_game += counts["kStep"] > ceiling_of(kv) and counts["kGame"] > 0
            if counts["kStep"] > worst[group][0]:
                worst[group] = (counts["kStep"], name, r[0])
            if counts["kStep"] > trace_worst[0]:
                trace_worst = (counts["kStep"], r[0], counts)
            sw.writerow([name, group, r[0]] + [r[1 + i] for i in sorted(names)] + [rs])
        if group == "paper":
            c = trace_worst[2] if len(trace_worst) > 2 else {}
            paper_rows.append((name, row["kind"], row["q"], len(records), trace_worst[0], trace_worst[1],
                               c.get("kGame", 0), c.get("kQpSolve0", 0), c.get("kQpSolve1", 0), status))
    steps_csv.close()
    if ceiling is None:
        print("sil_trace_report: FAIL: no image log states the budget (no trace ran to the end)")
        return 1

    # Per-part statistics per group and over all runs.
    table = []
    for g in ("paper", "random", "all"):
        for i in sorted(names):
            n = names[i]
            vals = per_part["paper"][n] + per_part["random"][n] if g == "all" else per_part[g][n]
            if vals:
                table.append((g, n, stats(vals)))
        rv = rest["paper"] + rest["random"] if g == "all" else rest[g]
        if rv:
            table.append((g, "rest", stats(rv)))
    with open(os.path.join(args.out, "parts.csv"), "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["group", "part", "steps", "median", "p99", "max"])
        for g, n, s in table:
            w.writerow([g, n, s["steps"], s["median"], s["p99"], s["max"]])
    worst_all = max(worst.values())
    n_paper = sum(1 for r in manifest if r["group"] == "paper")
    n_random = len(manifest) - n_paper
    steps_random = sorted({r["steps"] for r in manifest if r["group"] == "random"})

    # Worst case by construction from the probe.
    probe = kv_of(args.probe_log, r'ecodrive-probe: ') if os.path.exists(args.probe_log) else {}
    wc = None
    if "game.worst.instructions" in probe and "qp.q0.at_cap.instructions" in probe:
        q0, q6 = qp_figures(probe, 0), qp_figures(probe, 6)
        game_worst = probe["game.worst.instructions"]
        game_slice = probe.get("game.worst_slice.instructions", game_worst)
        rest_max = max(rest["paper"] + rest["random"])
        envelope_worst = max(probe.get("envelope.instructions", 0), envelope_traces_max)
        bound = game_slice + 2 * q0["at_cap"] + rest_max + envelope_worst

        def cap_for(budget, game):
            room = (budget - game - rest_max - envelope_worst) / 2 - q0["first"]
            return int(room // q0["slope"]) if room > 0 else None
        wc = {"q0": q0, "q6": q6, "game_worst": game_worst, "game_slice": game_slice,
              "game_slices": probe.get("game.worst.slices", 1), "rest_max": rest_max, "bound": bound,
              "envelope_worst": envelope_worst,
              "cap_ceiling": cap_for(ceiling, game_slice), "cap_aim": cap_for(aim, game_slice),
              "cap_ceiling_nogame": cap_for(ceiling, 0), "cap_aim_nogame": cap_for(aim, 0),
              "game_scenes": sorted(((v, k[5:-13]) for k, v in probe.items()
                                     if k.startswith("game.") and k.endswith(".instructions")
                                     and k not in ("game.worst.instructions", "game.worst_slice.instructions")),
                                    reverse=True),
              "pairs": {k[5:-17]: v for k, v in probe.items() if k.endswith(".pair_evaluations")},
              "slices": {k[5:-7]: v for k, v in probe.items() if k.startswith("game.") and k.endswith(".slices")},
              "max_slice": {k[5:-23]: v for k, v in probe.items() if k.endswith(".max_slice_instructions")}}

    # The budget constants of firmware/include/ecodrive/step_budget.hpp must bound what the probe
    # and the traces measured, or the QP iteration pool does not hold the ceiling by construction.
    budget = {}
    budget_hpp = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "firmware", "include",
                              "ecodrive", "step_budget.hpp")
    with open(budget_hpp, encoding="utf-8") as fh:
        for name, value in re.findall(r'constexpr std::uint64_t (k\w+) = (\d+)U;', fh.read()):
            budget[name] = int(value)
    if wc:
        for what, measured, name in (("game slice worst case", wc["game_slice"], "kGameSliceInstructions"),
                                     ("QP first pass", wc["q0"]["first"], "kQpSolveFixedInstructions"),
                                     ("QP per iteration", int(wc["q0"]["slope"]), "kQpIterationInstructions"),
                                     ("rest of the step", wc["rest_max"], "kStepRestInstructions"),
                                     ("safety envelope", wc["envelope_worst"], "kEnvelopeInstructions")):
            if name not in budget:
                failures.append(f"step_budget.hpp has no {name}")
            elif measured > budget[name]:
                failures.append(f"{what} measured {measured} > {name} = {budget[name]} (step_budget.hpp)")

    if wc and probe.get("game.slices_over_model", 0) > 0:
        failures.append(f"{probe['game.slices_over_model']} game slices above game_slice_bound(units) "
                        "(kGameSliceFixedInstructions + units x kGameUnitInstructions, step_budget.hpp)")

    def pool(solves, with_game):
        fixed = budget["kStepRestInstructions"] + budget["kEnvelopeInstructions"] + \
            (budget["kGameSliceInstructions"] if with_game else 0) + solves * budget["kQpSolveFixedInstructions"]
        return max(0, (budget["kStepInstructionCeiling"] - fixed) // budget["kQpIterationInstructions"])

    md = []
    md.append("# ECU image on SIL-recorded traces\n")
    md.append(f"{len(manifest)} input traces recorded by `record_traces` from the in-process SIL closed loop: "
              f"{n_paper} paper runs and a randomized suite of {n_random} cut-in runs "
              f"(proposed controller, {', '.join(steps_random) or '-'} steps each). Each replayed on the "
              "Cortex-M7 image under qemu (`-icount shift=10`, instructions, deterministic) and on the host "
              "(`ecu_replay`).\n")
    md.append(f"Bit equality target vs host: {fmt(bits['identical'])} of {fmt(bits['values'])} output values.\n")
    md.append(f"Budget (target/include/ecodrive_target/image.hpp): hard ceiling {fmt(ceiling)}, aim {fmt(aim)} "
              "instructions per step.\n")
    for g in ("paper", "random"):
        v, n, s = worst[g]
        md.append(f"- worst step, {g}: **{fmt(v)}** ({n}, step {s}) - "
                  f"{'over the ceiling' if v > ceiling else ('over the aim' if v > aim else 'within the aim')}")
    md.append(f"- worst step without a game solve: {fmt(worst_nogame[0])} ({worst_nogame[1]}, step {worst_nogame[2]}); "
              f"steps over the ceiling: {steps_over}, of which with a game solve: {steps_over_game}")
    md.append("\n## Instructions per part (steps in which the part ran; rest = step - game - QP solves - envelope)\n")
    md.append("| runs | part | steps | median | p99 | max |\n|---|---|---|---|---|---|")
    for g, n, s in table:
        md.append(f"| {g} | {n} | {s['steps']} | {fmt(s['median'])} | {fmt(s['p99'])} | {fmt(s['max'])} |")
    md.append("\nParts: kGame = solve_game (2 Hz), kEstimator = role estimator, kMpcBuild = MPC data "
              "(prediction, ego history), kQpSolve0 / kQpSolve1 = first / second `mpc_solve` (QP data + solve), "
              "kEnvelope = the safety envelope's final check.\n")
    md.append("## Paper runs\n")
    md.append("| trace | kind | q | steps | worst step | at step | game | QP 0 | QP 1 | status |\n|---|---|---|---|---|---|---|---|---|---|")
    for r in paper_rows:
        md.append(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {fmt(r[4])} | {r[5]} | {fmt(r[6])} | {fmt(r[7])} | {fmt(r[8])} | {r[9]} |")
    if wc:
        q0, q6 = wc["q0"], wc["q6"]
        md.append("\n## Worst case by construction (target/worst_case/worst_case_probe.cpp)\n")
        md.append(f"QP (`mpc_solve`, cold, stopped vehicle just ahead; n = {q0['n']}, m = {q0['m']}, i.e. the "
                  f"capacity <51, 200>, q = 0): cap {q0['cap']} -> {q0['at_cap_iterations']} iterations, "
                  f"status {q0['at_cap_status']} (1 = iteration limit), **{fmt(q0['at_cap_cold'])}** instructions; "
                  f"uncapped {q0['uncapped_iterations']} iterations, {fmt(q0['uncapped'])}. "
                  f"Warm start from a full working set: to the free road {fmt(q0['warm_full_to_free'])}, "
                  f"back to the hard scene {fmt(q0['warm_free_to_hard'])}. "
                  f"One iteration costs up to {fmt(int(q0['slope']))} instructions (steepest segment of the cap "
                  f"sweep), the first {fmt(q0['first'])} (QP data, u, the first pass).")
        md.append(f"At q = 6 (n = {q6['n']}, m = {q6['m']}): at cap {fmt(q6['at_cap_cold'])}, "
                  f"{fmt(int(q6['slope']))} per iteration, uncapped {q6['uncapped_iterations']} iterations.\n")
        md.append("| cap sweep q = 0: iterations | instructions |\n|---|---|")
        for it, ins in q0["points"]:
            md.append(f"| {it} | {fmt(ins)} |")
        md.append("\nGame (time-sliced `game_run_slice`, quota kGameSliceUnits, paper parameters), most "
                  "expensive scenes:\n")
        md.append("| scene | instructions (all slices) | slices | largest slice | pair evaluations |\n|---|---|---|---|---|")
        for v, k in wc["game_scenes"][:6]:
            md.append(f"| {scene_text(k)} | {fmt(v)} | {wc['slices'].get(k, 1)} | {fmt(wc['max_slice'].get(k, v))} | "
                      f"{fmt(wc['pairs'].get(k, 0))} |")
        md.append(f"\nWhole solve at most {fmt(wc['game_worst'])} instructions in at most {wc['game_slices']} slices; "
                  f"largest slice {fmt(wc['game_slice'])}.")
        md.append(f"\n**Bound: game slice {fmt(wc['game_slice'])} + 2 x qp_at_cap {fmt(q0['at_cap'])} + rest "
                  f"{fmt(wc['rest_max'])} (max over all trace steps) + envelope {fmt(wc['envelope_worst'])} "
                  f"= {fmt(wc['bound'])}** against the ceiling "
                  f"{fmt(ceiling)} ({'holds' if wc['bound'] <= ceiling else 'does NOT hold'}) and the aim "
                  f"{fmt(aim)} ({'holds' if wc['bound'] <= aim else 'does NOT hold'}).\n")

        def cap_text(c):
            return "no cap can (the game alone exceeds it)" if c is None else f"cap <= {c}"
        md.append(f"QP cap that makes the bound hold, qp(cap) <= first + cap x per-iteration: ceiling: "
                  f"{cap_text(wc['cap_ceiling'])}; aim: {cap_text(wc['cap_aim'])}. If the game left the step "
                  f"(own time slot): ceiling {cap_text(wc['cap_ceiling_nogame'])}, aim {cap_text(wc['cap_aim_nogame'])}.\n")
        md.append("## Step budget by construction (firmware/include/ecodrive/step_budget.hpp)\n")
        md.append("Constants vs measured: " + ", ".join(
            f"{n} = {fmt(budget.get(n, 0))}" for n in ("kGameSliceInstructions", "kQpSolveFixedInstructions",
                                                       "kQpIterationInstructions", "kStepRestInstructions",
                                                       "kEnvelopeInstructions")) +
            f" (measured {fmt(wc['game_slice'])}, {fmt(q0['first'])}, {fmt(int(q0['slope']))}, {fmt(wc['rest_max'])}, "
            f"{fmt(wc['envelope_worst'])}).\n")
        md.append("| step | QP solves | iteration pool | bound |\n|---|---|---|---|")
        for label, solves, game in (("baseline", 1, False), ("proposed, no game", 2, False), ("proposed, game", 2, True)):
            it = min(pool(solves, game), q0["cap"]) if solves == 1 else pool(solves, game)
            bound = (budget["kStepRestInstructions"] + budget["kEnvelopeInstructions"] +
                     (budget["kGameSliceInstructions"] if game else 0) +
                     solves * budget["kQpSolveFixedInstructions"] + it * budget["kQpIterationInstructions"])
            md.append(f"| {label} | {solves} | {it} | {fmt(bound)} ({'holds' if bound <= ceiling else 'does NOT hold'}) |")
        md.append("")
    else:
        md.append("\n## Worst case by construction\n\nThe probe did not report (see worst_case_probe.log).\n")
    if failures:
        md.append("\n## Failures\n")
        md.extend(f"- {f}" for f in failures)
    report = os.path.join(args.out, "report.md")
    with open(report, "w", encoding="utf-8") as fh:
        fh.write("\n".join(md) + "\n")

    print(f"sil_trace_report: {len(manifest)} traces ({n_paper} paper, {n_random} random); bit-identical "
          f"{bits['identical']}/{bits['values']} values")
    for g, n, s in table:
        if g != "all":
            print(f"  {g:6s} {n:11s} steps {s['steps']:6d} median {s['median']:10d} p99 {s['p99']:10d} max {s['max']:10d}")
    for g in ("paper", "random"):
        print(f"sil_trace_report: worst step {g}: {worst[g][0]} ({worst[g][1]} step {worst[g][2]}); "
              f"aim {aim}, ceiling {ceiling}")
    print(f"sil_trace_report: worst step without a game solve: {worst_nogame[0]} ({worst_nogame[1]} step "
          f"{worst_nogame[2]}); steps over the ceiling: {steps_over} ({steps_over_game} with a game solve)")
    if wc:
        print(f"sil_trace_report: bound game_slice {wc['game_slice']} + 2 x qp_at_cap {wc['q0']['at_cap']} "
              f"+ rest {wc['rest_max']} = {wc['bound']} (ceiling {ceiling}, aim {aim}); "
              f"cap for the ceiling: {wc['cap_ceiling']}, without the game: {wc['cap_ceiling_nogame']}")
    print(f"sil_trace_report: report {report}, {os.path.join(args.out, 'steps.csv')}, {os.path.join(args.out, 'parts.csv')}")
    ok = True
    for f in failures:
        print(f"sil_trace_report: FAIL: {f}")
        ok = False
    if worst_all[0] > ceiling:
        print(f"sil_trace_report: FAIL: worst step {worst_all[0]} ({worst_all[1]} step {worst_all[2]}) > ceiling {ceiling}")
        ok = False
    elif worst_all[0] > aim:
        print(f"sil_trace_report: WARNING: worst step {worst_all[0]} above the aim {aim}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
