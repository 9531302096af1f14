#!/usr/bin/python3
"""Plot the closed-loop runs written by ecodrive_paper (CSV time series) as PNG figures.

usage: /usr/bin/python3 tools/plot_runs.py OUT_DIR

Figures (in OUT_DIR/<scenario>/):
  no_cutin_<case>.png  ego v, h, a for OVM and eco-driving (paper figure
                       no_cutin_vs_cut_in_from_behind), one per delay case.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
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


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out_dir = argv[1]
    made = plot_no_cutin(out_dir)
    if not made:
        print(f"plot_runs: no runs found under {out_dir}", file=sys.stderr)
        return 1
    for p in made:
        print(f"plot: {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
