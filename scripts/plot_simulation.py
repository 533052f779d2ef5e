#!/usr/bin/python3
"""Plots `guidedrl simulate` runs: displacement, velocity, absolute acceleration and force of each
run against the uncontrolled response on the same record.

usage: /usr/bin/python3 scripts/plot_simulation.py DIR [DIR ...] [--out FILE.png]
"""
import argparse
import os
import sys

from plot_common import plt, read_csv, run_config

PANELS = [("x", "displacement [m]"), ("v", "velocity [m/s]"),
          ("abs_acc", "absolute acceleration [m/s²]"), ("force", "control force [N]")]


def label_of(run_dir):
    """The prior a simulate run applied (its agent block, if any, was not used)."""
    config = run_config(run_dir)
    if config is None:
        return os.path.basename(os.path.normpath(run_dir))
    prior = config.get("prior", {})
    if prior.get("type", "zero") == "zero":
        return "uncontrolled"
    return f"{prior['type']} prior, α = {prior.get('alpha', 1)}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="simulate output directories")
    parser.add_argument("--out", help="PNG path (default: RUN/simulation.png of the first run)")
    args = parser.parse_args()
    for run in args.runs:
        if not os.path.isfile(os.path.join(run, "timeseries.csv")):
            sys.exit(f"plot_simulation.py: {run}: no timeseries.csv (not a simulate output)")

    baseline = read_csv(os.path.join(args.runs[0], "timeseries_uncontrolled.csv"))
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(10, 9), sharex=True)
    for ax, (key, title) in zip(axes, PANELS):
        if key != "force":
            ax.plot(baseline["time"], baseline[key], color="0.6", lw=0.8, label="uncontrolled")
        for run in args.runs:
            series = read_csv(os.path.join(run, "timeseries.csv"))
            if label_of(run) != "uncontrolled":
                ax.plot(series["time"], series[key], lw=0.9, label=label_of(run))
        ax.set_ylabel(title)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    out = args.out or os.path.join(args.runs[0], "simulation.png")
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
