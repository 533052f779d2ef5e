#!/usr/bin/python3
"""Plots a sweep reported by `guidedrl report DIR` into DIR/plots/:
metrics_vs_<axis>.png  each table metric against every numeric axis, mean ± std over seeds;
training_peak.png      training peak acceleration per episode, one band per group (run sweeps);
mismatch.png           for assumed-model sweeps: safety and performance against the assumed model's
                       natural-frequency and damping-ratio error, destabilising models marked;
draws_<path>.png       for random axes: each table metric against every drawn value, one colour
                       per group (e.g. a building's model scale factors).

usage: /usr/bin/python3 scripts/plot_sweep.py SWEEP_DIR
"""
import argparse
import csv
import fnmatch
import math
import os
import sys
from collections import OrderedDict

from plot_common import plt, read_csv, read_json

RUN_METRICS = ["training.max_train_peak_abs_acceleration",
               "training.episodes_exceeding_uncontrolled_peak",
               "test.*.peak_abs_acceleration", "test.*.rms_abs_acceleration",
               "test.*.rms_force", "test.*.ratio_to_lqr.rms_abs_acceleration"]
SIMULATE_METRICS = ["peak_abs_acceleration", "rms_abs_acceleration", "peak_displacement",
                    "reduces_peak_abs_acceleration", "reduces_rms_abs_acceleration"]


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def mean_std(values):
    values = [v for v in values if v is not None and math.isfinite(v)]
    if not values:
        return None, None
    m = sum(values) / len(values)
    s = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else 0
    return m, s


def matches(pattern, name):
    # '*' stands for one path segment, as in `guidedrl report`.
    return fnmatch.fnmatchcase(name, pattern) and name.count(".") == pattern.count(".")


def label_of(group_paths, key):
    return ", ".join(f"{p.split('.')[-1]} = {v}" for p, v in zip(group_paths, key)) or "all"


def plot_against_axes(rows, spec, metrics, out_dir):
    random_paths = {p for a in spec["axes"] if a["random"] for p in a["paths"]}
    written = []
    for axis in spec["axes"]:
        if axis["random"] or len(axis["paths"]) != 1 or axis["paths"][0] == "seed":
            continue
        path = axis["paths"][0]
        xs = [number(r[path]) for r in rows]
        if any(x is None for x in xs) or len(set(xs)) < 2:
            continue
        others = [p for p in spec["group_by"] if p != path and p not in random_paths]
        fig, axes = plt.subplots(1, len(metrics), figsize=(3.6 * len(metrics), 3.4), squeeze=False)
        for ax, metric in zip(axes[0], metrics):
            lines = OrderedDict()
            for r in rows:
                lines.setdefault(tuple(r[p] for p in others), {}).setdefault(
                    number(r[path]), []).append(number(r.get(metric)))
            for key, by_x in lines.items():
                x = sorted(by_x)
                stats = [mean_std(by_x[v]) for v in x]
                keep = [i for i, (m, _) in enumerate(stats) if m is not None]
                x = [x[i] for i in keep]
                m = [stats[i][0] for i in keep]
                s = [stats[i][1] for i in keep]
                ax.plot(x, m, "o-", ms=4, label=label_of(others, key))
                ax.fill_between(x, [a - b for a, b in zip(m, s)], [a + b for a, b in zip(m, s)],
                                alpha=0.2)
            ax.set_xlabel(path)
            ax.set_title(metric.replace("training.", "").replace("test.", ""), fontsize=8)
            ax.grid(alpha=0.3)
        if len(lines) > 1:
            axes[0][0].legend(fontsize=7)
        fig.suptitle("mean ± std over seeds", fontsize=9)
        written.append(save(fig, out_dir, f"metrics_vs_{path}.png"))
    return written


def plot_random_draws(rows, spec, metrics, out_dir):
    written = []
    for axis in spec["axes"]:
        if not axis["random"]:
            continue
        others = [p for p in spec["group_by"] if p not in axis["paths"]]
        groups = OrderedDict()
        for r in rows:
            groups.setdefault(tuple(r[p] for p in others), []).append(r)
        for path in axis["paths"]:
            fig, axes = plt.subplots(1, len(metrics), figsize=(3.6 * len(metrics), 3.4),
                                     squeeze=False)
            for ax, metric in zip(axes[0], metrics):
                for key, members in groups.items():
                    points = [(number(r[path]), number(r.get(metric))) for r in members]
                    points = [(x, y) for x, y in points if x is not None and y is not None]
                    ax.scatter([x for x, _ in points], [y for _, y in points], s=6, alpha=0.6,
                               label=label_of(others, key))
                ax.set_xlabel(path, fontsize=8)
                ax.set_title(metric, fontsize=8)
                ax.grid(alpha=0.3)
            if len(groups) > 1:
                axes[0][0].legend(fontsize=7)
            written.append(save(fig, out_dir, f"draws_{path}.png"))
    return written


def plot_training_peaks(sweep_dir, rows, spec, out_dir):
    groups = OrderedDict()
    for r in rows:
        progress = os.path.join(sweep_dir, "runs", r["id"], "progress.csv")
        if os.path.isfile(progress):
            groups.setdefault(tuple(r[p] for p in spec["group_by"]), []).append(read_csv(progress))
    if not groups:
        return []
    fig, ax = plt.subplots(figsize=(8, 4.5))
    uncontrolled = None
    for key, runs in groups.items():
        length = min(len(p["episode"]) for p in runs)
        episodes = runs[0]["episode"][:length]
        stats = [mean_std([p["train_peak_abs_acceleration"][i] for p in runs]) for i in range(length)]
        m = [s[0] for s in stats]
        s = [s[1] for s in stats]
        line, = ax.plot(episodes, m, lw=1.2, label=f"{label_of(spec['group_by'], key)} (n={len(runs)})")
        ax.fill_between(episodes, [a - b for a, b in zip(m, s)], [a + b for a, b in zip(m, s)],
                        color=line.get_color(), alpha=0.2)
        uncontrolled = episodes, runs[0]["uncontrolled_peak_abs_acceleration"][:length]
    ax.plot(uncontrolled[0], uncontrolled[1], "k--", lw=1, label="uncontrolled peak")
    ax.set_xlabel("training episode")
    ax.set_ylabel("training peak absolute acceleration [m/s²]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("mean ± std over seeds", fontsize=9)
    return [save(fig, out_dir, "training_peak.png")]


def plot_mismatch(rows, spec, out_dir):
    swept = any(p.startswith("prior.assumed_model") for a in spec["axes"] for p in a["paths"])
    if not rows or not swept or "mismatch.frequency_error" not in rows[0]:
        return []
    if spec["command"] == "simulate":
        ys = [("peak abs acc / uncontrolled",
               lambda r: ratio(r, "peak_abs_acceleration", "uncontrolled.peak_abs_acceleration")),
              ("RMS abs acc / uncontrolled",
               lambda r: ratio(r, "rms_abs_acceleration", "uncontrolled.rms_abs_acceleration"))]
    else:
        test = next((k for k in rows[0] if matches("test.*.ratio_to_uncontrolled.rms_abs_acceleration", k)), None)
        ys = [("max training peak abs acc", lambda r: number(r.get("training.max_train_peak_abs_acceleration")))]
        if test:
            ys.append(("test RMS abs acc / uncontrolled", lambda r: number(r.get(test))))
    groups = OrderedDict()
    for r in rows:
        groups.setdefault(tuple(r[p] for p in spec["group_by"]), []).append(r)
    xs = [("natural-frequency error (ω_assumed/ω − 1)", "mismatch.frequency_error"),
          ("damping-ratio error (ζ_assumed − ζ)", "mismatch.damping_ratio_error")]
    fig, axes = plt.subplots(len(ys), len(xs), figsize=(5.5 * len(xs), 3.6 * len(ys)), squeeze=False)
    for row, (ylabel, y_of) in enumerate(ys):
        for col, (xlabel, x_key) in enumerate(xs):
            ax = axes[row][col]
            for key, members in groups.items():
                stable = [r for r in members if r.get("true_closed_loop.stable", "1") != "0" and r["status"] == "ok"]
                bad = [r for r in members if r not in stable]
                ax.plot([number(r[x_key]) for r in stable], [y_of(r) for r in stable], ".", ms=3,
                        alpha=0.5, label=label_of(spec["group_by"], key))
                if bad:
                    ax.plot([number(r[x_key]) for r in bad], [y_of(r) for r in bad], "rx", ms=6,
                            label="unstable / diverged" if key == list(groups)[0] else None)
            if "/" in ylabel:
                ax.axhline(1.0, color="k", ls="--", lw=0.8)  # no better than no control
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, markerscale=3)
    return [save(fig, out_dir, "mismatch.png")]


def save(fig, out_dir, name):
    fig.tight_layout()
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def ratio(r, key, base):
    a, b = number(r.get(key)), number(r.get(base))
    return a / b if a is not None and b else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("sweep")
    args = parser.parse_args()
    results = os.path.join(args.sweep, "results.csv")
    if not os.path.isfile(results):
        sys.exit(f"plot_sweep.py: {args.sweep}: no results.csv (run `guidedrl report {args.sweep}`)")
    spec = read_json(os.path.join(args.sweep, "sweep.json"))["spec"]
    with open(results, newline="") as f:
        rows = list(csv.DictReader(f))
    patterns = spec["metrics"] or (RUN_METRICS if spec["command"] == "run" else SIMULATE_METRICS)
    columns = list(rows[0].keys()) if rows else []
    metrics = [c for p in patterns for c in columns if matches(p, c)]
    out_dir = os.path.join(args.sweep, "plots")
    os.makedirs(out_dir, exist_ok=True)
    written = plot_against_axes(rows, spec, metrics, out_dir) if metrics else []
    written += plot_random_draws(rows, spec, metrics, out_dir) if metrics else []
    if spec["command"] == "run":
        written += plot_training_peaks(args.sweep, rows, spec, out_dir)
    written += plot_mismatch(rows, spec, out_dir)
    for name in written:
        print(name)


if __name__ == "__main__":
    main()
