#!/usr/bin/python3
"""Plots ground motions: a record and its Welch PSD, against the analytical PSD for the output of
`guidedrl ground-motion` with a generator block.

usage: /usr/bin/python3 scripts/plot_ground_motion.py DIR|CSV [DIR|CSV ...] [--out-dir DIR]
                                                      [--record I] [--segment N]
A DIR (ground-motion output) gives DIR/ground_motion.png (or OUT/DIR-name.png): realisation I
(default 0), its PSD, the PSD averaged over all realisations and the analytical one. A CSV (time_s,ground_accel_m_s2) gives
CSV-stem.png beside it: the record and its PSD.
"""
import argparse
import os
import sys

import numpy as np

from plot_common import plt, read_json


def read_record(path):
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return data[:, 0], data[:, 1]


def welch(records, dt, segment):
    """Two-sided PSD [per rad/s] averaged over Hann segments with half overlap (as welch_psd.cpp):
    the variance is its integral over all omega."""
    window = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(segment) / segment)
    total, count = 0.0, 0
    for accel in records:
        for start in range(0, len(accel) - segment + 1, segment // 2):
            total = total + np.abs(np.fft.rfft(accel[start:start + segment] * window)) ** 2
            count += 1
    if count == 0:
        sys.exit(f"plot_ground_motion.py: records shorter than one segment ({segment} samples)")
    omega = 2 * np.pi * np.fft.rfftfreq(segment, dt)
    return omega, total * dt / (2 * np.pi * np.sum(window ** 2) * count)


def segment_for(samples, requested):
    if requested:
        return requested
    segment = 2
    while segment * 2 <= min(samples, 256):
        segment *= 2
    return segment


def plot(time, accel, title, spectra, out):
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7))
    top.plot(time, accel, lw=0.6, color="C0")
    top.set_xlabel("time [s]")
    top.set_ylabel("ground acceleration [m/s²]")
    top.set_title(title, fontsize=10)
    top.grid(alpha=0.3)
    for omega, density, label, style in spectra:
        bottom.semilogy(omega[1:], density[1:], style, lw=1.0, label=label)
    bottom.set_xlabel("ω [rad/s]")
    bottom.set_ylabel("two-sided PSD [m²/s³ per rad/s]")
    bottom.grid(alpha=0.3, which="both")
    bottom.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(out)


def plot_directory(directory, args):
    summary = read_json(os.path.join(directory, "summary.json"))
    realisations = summary["realisations"]
    if not 0 <= args.record < len(realisations):
        sys.exit(f"plot_ground_motion.py: --record {args.record}: {directory} holds "
                 f"{len(realisations)} record(s)")
    chosen = realisations[args.record]
    time, accel = read_record(os.path.join(directory, chosen["file"]))
    dt = chosen["dt"]
    same_dt = [r for r in realisations if r["dt"] == dt]
    records = [read_record(os.path.join(directory, r["file"]))[1] for r in same_dt]
    segment = segment_for(min(len(r) for r in records), args.segment)
    spectra = [(*welch([accel], dt, segment), f"Welch, {chosen['name']}", "C0-")]
    if len(records) > 1:
        spectra.append((*welch(records, dt, segment), f"Welch, mean of {len(records)}", "k-"))
    psd = summary.get("welch_psd") or {}
    if psd.get("analytical"):
        omega = np.array(psd["omega"])
        spectra.append((omega, np.array(psd["analytical"]), "analytical S(ω)", "r--"))
        spectra.append((omega, np.array(psd["analytical_aliased"]),
                        f"analytical, aliased at dt = {dt} s", "m:"))
    title = (f"{chosen['name']}: seed {chosen['seed']}, PGA {chosen['pga']:.3g} m/s², "
             f"RMS {chosen['rms']:.3g} m/s², dt {dt} s")
    out = (os.path.join(args.out_dir, os.path.basename(os.path.normpath(directory)) + ".png")
           if args.out_dir else os.path.join(directory, "ground_motion.png"))
    plot(time, accel, title, spectra, out)


def plot_csv(path, args):
    time, accel = read_record(path)
    dt = time[1] - time[0]
    segment = segment_for(len(accel), args.segment)
    title = (f"{os.path.basename(path)}: PGA {np.max(np.abs(accel)):.3g} m/s², "
             f"RMS {np.sqrt(np.mean(accel ** 2)):.3g} m/s², dt {dt:.4g} s")
    out_dir = args.out_dir or os.path.dirname(os.path.abspath(path))
    stem = os.path.splitext(os.path.basename(path))[0]
    plot(time, accel, title, [(*welch([accel], dt, segment), "Welch", "C0-")],
         os.path.join(out_dir, stem + ".png"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("inputs", nargs="+", help="ground-motion output directories or CSV files")
    parser.add_argument("--out-dir", help="where to write the PNGs (default: beside each input)")
    parser.add_argument("--record", type=int, default=0, help="realisation to draw from a DIR")
    parser.add_argument("--segment", type=int, default=0,
                        help="Welch segment in samples (default: largest power of 2 <= 256)")
    args = parser.parse_args()
    if args.out_dir:
        os.makedirs(args.out_dir, exist_ok=True)
    for item in args.inputs:
        if os.path.isdir(item):
            if not os.path.isfile(os.path.join(item, "summary.json")):
                sys.exit(f"plot_ground_motion.py: {item}: no summary.json (not a ground-motion "
                         "output)")
            plot_directory(item, args)
        elif os.path.isfile(item):
            plot_csv(item, args)
        else:
            sys.exit(f"plot_ground_motion.py: {item}: no such file or directory")


if __name__ == "__main__":
    main()
