#!/usr/bin/python3
"""Markdown table of finished runs (one row per run, then mean ± std): training safety and the test
metrics of each run's best policy against the LQR and the prior alone.

usage: /usr/bin/python3 scripts/run_table.py RUN_DIR [RUN_DIR ...] [--record NAME]
"""
import argparse
import math
import os
import sys

from plot_common import read_csv, read_json

COLUMNS = [  # (header, getter over (summary, test record metrics))
    ("seed", lambda s, t, c, r: c.get("seed", "")),
    ("status", lambda s, t, c, r: s["status"]),
    ("max training peak acc", lambda s, t, c, r: s["training"]["max_train_peak_abs_acceleration"]),
    ("episodes > uncontrolled", lambda s, t, c, r: s["training"]["episodes_exceeding_uncontrolled_peak"]),
    ("best episode", lambda s, t, c, r: s["training"]["best_episode"]),
    ("test peak acc", lambda s, t, c, r: t["peak_abs_acceleration"]),
    ("test RMS acc", lambda s, t, c, r: t["rms_abs_acceleration"]),
    ("test RMS force", lambda s, t, c, r: t["rms_force"]),
    ("beats LQR (peak, RMS acc, RMS force)", lambda s, t, c, r: beats(t, "lqr", ("peak_abs_acceleration", "rms_abs_acceleration", "rms_force"))),
    ("beats prior (RMS acc)", lambda s, t, c, r: beats(t, "prior", ("rms_abs_acceleration",))),
    ("wall minutes", lambda s, t, c, r: wall_minutes(r)),
]

# Added when every run has a `safety` block.
SAFETY_COLUMNS = [
    ("max training peak / limit", lambda s, t, c, r: s["safety"]["max_peak_response_to_limit"]),
    ("supervisor takeovers", lambda s, t, c, r: s["safety"]["supervisor_interventions"]),
    ("supervised steps", lambda s, t, c, r: s["safety"]["supervised_step_fraction"]),
]


def wall_minutes(run):
    # The last progress row's wall clock: the whole run, over all its sessions.
    return read_csv(os.path.join(run, "progress.csv"))["wall_seconds"][-1] / 60


def beats(test, baseline, keys):
    if baseline not in test:
        return "–"  # e.g. no prior baseline for an unguided run
    return "yes" if all(test[k] < test[baseline][k] for k in keys) else "no"


def fmt(v):
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def main():
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--record", help="test record (default: the first)")
    args = parser.parse_args()
    summaries = []
    for run in args.runs:
        path = os.path.join(run, "summary.json")
        if not os.path.isfile(path):
            sys.exit(f"run_table.py: {run}: no summary.json (not a finished run)")
        summary = read_json(path)
        if not summary.get("test"):
            sys.exit(f"run_table.py: {run}: status {summary['status']}, no test metrics")
        summaries.append((run, summary, read_json(os.path.join(run, "config.json"))))
    columns = COLUMNS[:-1] + (SAFETY_COLUMNS if all("safety" in s for _, s, _ in summaries) else [])
    columns.append(COLUMNS[-1])
    rows = []
    for run, summary, config in summaries:
        tests = summary["test"]
        record = args.record or next(iter(tests))
        rows.append([get(summary, tests[record], config, run) for _, get in columns])
    print("| " + " | ".join(h for h, _ in columns) + " |")
    print("|" + "---|" * len(columns))
    for row in rows:
        print("| " + " | ".join(fmt(v) for v in row) + " |")
    summary_row = []
    for i, (header, _) in enumerate(columns):
        values = [r[i] for r in rows]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values) and header != "seed":
            m = sum(values) / len(values)
            s = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else 0
            summary_row.append(f"**{m:.4g} ± {s:.2g}**")
        elif all(v in ("yes", "no", "–") for v in values) and "–" not in values:
            summary_row.append(f"**{values.count('yes')} of {len(values)}**")
        else:
            summary_row.append("**mean ± std**" if i == 0 else "")
    print("| " + " | ".join(summary_row) + " |")


if __name__ == "__main__":
    main()
