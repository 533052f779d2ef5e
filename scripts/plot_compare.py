#!/usr/bin/python3
"""Overlays the training-safety curves (peak absolute acceleration per training episode) of
several runs, e.g. guided against unguided, with the uncontrolled peak of the training record.

usage: /usr/bin/python3 scripts/plot_compare.py RUN_DIR [RUN_DIR ...] --out FILE.png
       /usr/bin/python3 scripts/plot_compare.py --group LABEL=RUN_DIR,RUN_DIR,... [--group ...]
                                                --out FILE.png
A group (e.g. the seeds of one configuration) is drawn as its mean with a band from its lowest to
its highest seed: for training safety the worst seed is what matters.
"""
import argparse
import os
import sys

from plot_common import plt, read_csv, run_label


def progress_of(run):
    path = os.path.join(run, "progress.csv")
    if not os.path.isfile(path):
        sys.exit(f"plot_compare.py: {run}: no progress.csv (not a run directory)")
    return read_csv(path)


def parse_group(text):
    label, sep, runs = text.partition("=")
    if not sep or not runs:
        sys.exit(f"plot_compare.py: --group {text}: expected LABEL=RUN_DIR,RUN_DIR,...")
    return label, runs.split(",")


def plot_group(ax, label, runs):
    curves = [progress_of(run) for run in runs]
    episodes = min(len(c["episode"]) for c in curves)
    x = curves[0]["episode"][:episodes]
    peaks = [c["train_peak_abs_acceleration"][:episodes] for c in curves]
    columns = list(zip(*peaks))
    mean = [sum(col) / len(col) for col in columns]
    line, = ax.plot(x, mean, lw=1.2, label=f"{label} (n={len(runs)}, band: min–max)")
    ax.fill_between(x, [min(col) for col in columns], [max(col) for col in columns],
                    color=line.get_color(), alpha=0.2)
    return max(curves, key=lambda c: len(c["episode"]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("runs", nargs="*")
    parser.add_argument("--group", action="append", default=[], type=parse_group)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    if not args.runs and not args.group:
        sys.exit("plot_compare.py: give run directories or --group LABEL=RUN_DIR,...")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    drawn = []
    for run in args.runs:
        p = progress_of(run)
        ax.plot(p["episode"], p["train_peak_abs_acceleration"], "o-", ms=3, lw=1,
                label=run_label(run))
        drawn.append(p)
    for label, runs in args.group:
        drawn.append(plot_group(ax, label, runs))
    longest = max(drawn, key=lambda p: len(p["episode"]))
    ax.plot(longest["episode"], longest["uncontrolled_peak_abs_acceleration"], "k--", lw=1,
            label="uncontrolled peak")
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
