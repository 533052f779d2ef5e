#!/usr/bin/python3
"""Overlays the training-safety curves (peak absolute acceleration per training episode) of
several runs, e.g. guided against unguided, with the uncontrolled peak of the training record.

usage: /usr/bin/python3 scripts/plot_compare.py RUN_DIR [RUN_DIR ...] --out FILE.png
"""
import argparse
import os
import sys

from plot_common import plt, read_csv, run_label


def main():
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    uncontrolled = None
    for run in args.runs:
        path = os.path.join(run, "progress.csv")
        if not os.path.isfile(path):
            sys.exit(f"plot_compare.py: {run}: no progress.csv (not a run directory)")
        p = read_csv(path)
        ax.plot(p["episode"], p["train_peak_abs_acceleration"], "o-", ms=3, lw=1,
                label=run_label(run))
        uncontrolled = p["uncontrolled_peak_abs_acceleration"], p["episode"]
    ax.plot(uncontrolled[1], uncontrolled[0], "k--", lw=1, label="uncontrolled peak")
    ax.set_yscale("log")
    ax.set_xlabel("training episode")
    ax.set_ylabel("peak absolute acceleration [m/s²]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(args.out)


if __name__ == "__main__":
    main()
