#!/usr/bin/python3
"""Markdown table of a building sweep: per group (the sweep's `name`), mean ± std over its seeds of
the training safety (the worst training peak floor acceleration against the record's uncontrolled
peak, the episodes above it) and of the test record's cost and benchmark criteria (normalised by
the uncontrolled building); then the LQR (alpha = 1) and the prior alone on the same record.

usage: /usr/bin/python3 scripts/criteria_table.py SWEEP_DIR [--record NAME]
"""
import argparse
import csv
import math
import os
import sys
from collections import OrderedDict

from plot_common import read_csv, read_json

CRITERIA = [("peak drift ratio", "peak_drift_ratio"),
            ("RMS drift ratio", "rms_drift_ratio"),
            ("peak floor acc", "peak_floor_abs_acceleration"),
            ("RMS floor acc", "rms_floor_abs_acceleration"),
            ("peak base shear", "peak_base_shear")]


def mean_std(values):
    values = [v for v in values if v is not None]
    if not values:
        return "—"
    mean = sum(values) / len(values)
    if len(values) == 1:
        return f"{mean:.3g}"
    std = math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1))
    return f"{mean:.3g} ± {std:.2g}"


def criteria_cells(metrics_list):
    return [mean_std([m["criteria"][key]["normalized"] for m in metrics_list])
            for _, key in CRITERIA]


def main():
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("sweep")
    parser.add_argument("--record", help="test record (default: the runs' first)")
    args = parser.parse_args()
    index = os.path.join(args.sweep, "index.csv")
    if not os.path.isfile(index):
        sys.exit(f"criteria_table.py: {args.sweep}: no index.csv (not a sweep directory)")
    groups = OrderedDict()
    with open(index, newline="") as f:
        points = list(csv.DictReader(f))
    for point in points:
        run = os.path.join(args.sweep, "runs", point["id"])
        if os.path.isfile(os.path.join(run, "summary.json")):
            groups.setdefault(point.get("name", ""), []).append(
                (read_json(os.path.join(run, "summary.json")),
                 read_csv(os.path.join(run, "progress.csv"))))
    if not groups:
        sys.exit(f"criteria_table.py: {args.sweep}: no finished run")
    first = next(iter(groups.values()))[0][0]
    record = args.record or next(iter(first["test"]))
    header = ["variant", "seeds", "max training peak acc (uncontrolled)", "episodes > uncontrolled",
              "test cost"] + [name for name, _ in CRITERIA]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for name, runs in groups.items():
        tests = [s["test"][record] for s, _ in runs]
        uncontrolled = max(v for _, progress in runs
                           for v in progress["uncontrolled_peak_abs_acceleration"])
        episodes = sum(len(progress["episode"]) for _, progress in runs)
        over = sum(s["training"]["episodes_exceeding_uncontrolled_peak"] for s, _ in runs)
        peak = mean_std([s["training"]["max_train_peak_abs_acceleration"] for s, _ in runs])
        cells = [name, str(len(runs)), f"{peak} ({uncontrolled:.3g})", f"{over} of {episodes}",
                 mean_std([t["total_cost"] for t in tests])] + criteria_cells(tests)
        print("| " + " | ".join(cells) + " |")
    for baseline, label in (("lqr", "LQR alone, α = 1"), ("prior", "prior alone, α = 0.5")):
        metrics = [s["test"][record][baseline] for runs in groups.values() for s, _ in runs
                   if baseline in s["test"][record]]
        if metrics:
            cells = [label, "—", "—", "—", mean_std([metrics[0]["total_cost"]])]
            print("| " + " | ".join(cells + criteria_cells(metrics[:1])) + " |")


if __name__ == "__main__":
    main()
