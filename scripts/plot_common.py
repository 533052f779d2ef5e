"""Shared helpers of the plot scripts (run them with /usr/bin/python3: Debian's matplotlib)."""
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (re-exported)


def read_csv(path, skip_comments=True):
    """Columns of a CSV as float lists (non-numeric cells become None)."""
    with open(path, newline="") as f:
        lines = [line for line in f if not (skip_comments and line.startswith("#"))]
    rows = list(csv.DictReader(lines))
    columns = {}
    for key in (rows[0].keys() if rows else []):
        values = []
        for r in rows:
            try:
                values.append(float(r[key]))
            except (TypeError, ValueError):
                values.append(None)
        columns[key] = values
    return columns


def read_json(path):
    with open(path) as f:
        return json.load(f)


def run_config(run_dir):
    """A run's config.json, or None when it has none or it does not parse."""
    try:
        return read_json(os.path.join(run_dir, "config.json"))
    except (OSError, ValueError):
        return None


def run_label(run_dir):
    """A short label for a run: its prior and agent."""
    config = run_config(run_dir)
    if config is None:
        return os.path.basename(os.path.normpath(run_dir))
    prior = config.get("prior", {})
    agent = config.get("agent", {}).get("type", "")
    if prior.get("type", "zero") == "zero":
        return f"{agent.upper()} (unguided)"
    return f"{agent.upper()} + {prior['type']} prior (α = {prior.get('alpha', 1)})"
