#!/usr/bin/python3
"""Plot the closed-loop runs written by ecodrive_paper (CSV time series) as PNG figures.

usage: /usr/bin/python3 tools/plot_runs.py OUT_DIR

Figures (in OUT_DIR/<scenario>/):
  no_cutin/no_cutin_<case>.png   ego v, h, a for OVM and eco-driving, one per delay case;
                                 the 0.6 s case also shows the proposed controller on the
                                 cut-in-from-behind run (paper figure no_cutin_vs_cut_in_from_behind).
  cutin_front/normal_cut_in.png  ego v, h, a, cut-in l and v, P(leader) for the three
                                 controllers, leader and follower columns (figure normal_cut_in).
  cutin_front/top_view.png       top views each second for the first 4 s with the proposed
                                 controller, leader and follower (figure normal_cut_in_top_view).
  cutin_behind/top_view.png      the same for the cut-in from behind (cut_in_from_behind_top_view).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {k: [] for k in rows[0].keys()} if rows else {}
    for r in rows:
        for k, v in r.items():
            try:
                cols[k].append(float(v))
            except ValueError:
                cols[k].append(float("nan"))
    return cols


STYLE = {
    "OVM": dict(color="tab:blue", linestyle="-"),
    "Eco-driving": dict(color="tab:red", linestyle="--"),
    "Proposed": dict(color="tab:green", linestyle="-."),
}


def plot_no_cutin(out_dir):
    d = os.path.join(out_dir, "no_cutin")
    table = os.path.join(d, "table.csv")
    if not os.path.exists(table):
        return []
    with open(table, newline="") as f:
        entries = list(csv.DictReader(f))
    made = []
    for case in sorted({e["case"] for e in entries}, key=lambda c: [e["case"] for e in entries].index(c)):
        fig, ax = plt.subplots(3, 1, figsize=(6.4, 7.2), sharex=True)
        for e in (e for e in entries if e["case"] == case):
            run = read_csv(os.path.join(d, e["csv"]))
            st = STYLE.get(e["controller"], {})
            lab = f'{e["controller"]} ({float(e["ours"]):.2f} J/kg)'
            ax[0].plot(run["t"], run["ego_v"], label=lab, **st)
            ax[1].plot(run["t"], run["headway"], **st)
            ax[2].plot(run["t"], run["ego_a"], **st)
        behind = [e for e in read_index(os.path.join(out_dir, "cutin_behind"))
                  if e["controller"] == "Proposed" and e["role"] == "leader" and e["seed"] == "1"]
        if case == "delay 0.6 s" and behind:
            run = read_csv(os.path.join(out_dir, "cutin_behind", behind[0]["csv"]))
            lab = f'Proposed, cut-in from behind ({float(behind[0]["energy"]):.2f} J/kg)'
            ax[0].plot(run["t"], run["ego_v"], label=lab, **STYLE["Proposed"])
            ax[1].plot(run["t"], run["headway"], **STYLE["Proposed"])
            ax[2].plot(run["t"], run["ego_a"], **STYLE["Proposed"])
        ax[0].set_ylabel("v [m/s]")
        ax[1].set_ylabel("h [m]")
        ax[2].set_ylabel("a [m/s$^2$]")
        ax[2].set_xlabel("t [s]")
        ax[0].set_title(f"No cut-in vehicle: {case}")
        ax[0].legend()
        for a in ax:
            a.grid(True, alpha=0.3)
        fig.tight_layout()
        name = "no_cutin_" + "".join(ch if ch.isalnum() else "_" for ch in case.lower()).strip("_") + ".png"
        path = os.path.join(d, name)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        made.append(path)
    return made


def read_index(d):
    path = os.path.join(d, "table.csv")
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def plot_cutin_panels(out_dir, seed="1"):
    d = os.path.join(out_dir, "cutin_front")
    idx = [e for e in read_index(d) if e["seed"] == seed]
    if not idx:
        return []
    panels = [("ego_v", "ego v [m/s]"), ("headway", "ego h [m]"), ("ego_a", "ego a [m/s$^2$]"),
              ("cutin_l", "cut-in l [m]"), ("cutin_v", "cut-in v [m/s]"), ("p_leader", "P(leader)")]
    fig, ax = plt.subplots(len(panels), 2, figsize=(11, 13), sharex=True)
    for col, role in enumerate(["leader", "follower"]):
        for e in (e for e in idx if e["role"] == role):
            run = read_csv(os.path.join(d, e["csv"]))
            st = STYLE.get(e["controller"], {})
            for row, (key, label) in enumerate(panels):
                if key == "p_leader" and e["controller"] != "Proposed":
                    continue
                ax[row][col].plot(run["t"], run[key], label=f'{e["controller"]} ({float(e["energy"]):.1f} J/kg)'
                                  if row == 0 else None, **st)
                ax[row][col].set_ylabel(label)
                ax[row][col].grid(True, alpha=0.3)
        ax[0][col].set_title(f"cut-in vehicle is the {role} (seed {seed})")
        ax[0][col].legend(fontsize=8)
        ax[-1][col].set_xlabel("t [s]")
        ax[-1][col].set_ylim(-0.05, 1.05)
    fig.tight_layout()
    path = os.path.join(d, "normal_cut_in.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def draw_box(ax, s, l, color, length=5.0, width=2.5):
    # The model's s is taken as the box centre along the road (the overlap test is |ds| < L).
    ax.add_patch(matplotlib.patches.Rectangle((s - length / 2, l - width / 2), length, width,
                                              facecolor=color, edgecolor="black", linewidth=0.6))


def plot_top_views(out_dir, scenario, seed="1"):
    d = os.path.join(out_dir, scenario)
    idx = [e for e in read_index(d) if e["seed"] == seed and e["controller"] == "Proposed"]
    if not idx:
        return []
    times = [0.0, 1.0, 2.0, 3.0, 4.0]
    fig, ax = plt.subplots(len(times), len(idx), figsize=(7 * len(idx), 1.5 * len(times) + 1), squeeze=False)
    for col, e in enumerate(idx):
        run = read_csv(os.path.join(d, e["csv"]))
        for row, t in enumerate(times):
            k = min(range(len(run["t"])), key=lambda i: abs(run["t"][i] - t))
            a = ax[row][col]
            for lane_edge in (-2.0, 2.0, 6.0):
                a.axhline(lane_edge, color="grey", linewidth=0.8, linestyle="--" if lane_edge == 2.0 else "-")
            draw_box(a, run["ego_s"][k], 0.0, "tab:blue")
            draw_box(a, run["cutin_s"][k], run["cutin_l"][k], "tab:red")
            draw_box(a, run["v2_s"][k], 0.0, "lightgrey")
            draw_box(a, run["v3_s"][k], run["v3_l"][k], "lightgrey")
            x0 = run["ego_s"][k] - 15
            a.set_xlim(x0, x0 + 130)
            a.set_ylim(-2.5, 6.5)
            a.set_yticks([0, 4])
            a.set_ylabel(f"t = {t:.0f} s")
            if row == 0:
                a.set_title(f'{scenario}: cut-in vehicle is the {e["role"]} (proposed controller)')
        ax[-1][col].set_xlabel("s [m]")
    fig.tight_layout()
    path = os.path.join(d, "top_view.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out_dir = argv[1]
    made = plot_no_cutin(out_dir)
    made += plot_cutin_panels(out_dir)
    made += plot_top_views(out_dir, "cutin_front")
    made += plot_top_views(out_dir, "cutin_behind")
    if not made:
        print(f"plot_runs: no runs found under {out_dir}", file=sys.stderr)
        return 1
    for p in made:
        print(f"plot: {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
