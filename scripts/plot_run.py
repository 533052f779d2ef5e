#!/usr/bin/python3
"""Draws the paper's figures from one `guidedrl run` directory into RUN_DIR/plots/:
training_response.png (a training episode against the uncontrolled response), training_peaks.png
(peak absolute acceleration per training episode with the uncontrolled line), test_<record>.png
(policy against the LQR, the prior alone and no control) and learning_curves.png.

usage: /usr/bin/python3 scripts/plot_run.py RUN_DIR
"""
import glob
import os
import sys

from plot_common import plt, read_csv, read_json, run_label


def training_response(run, out):
    files = sorted(glob.glob(os.path.join(run, "train_timeseries", "episode_*.csv")))
    if not files:
        return
    picked = [files[0]] + ([files[len(files) // 2], files[-1]] if len(files) > 2 else files[1:])
    fig, axes = plt.subplots(len(picked), 1, figsize=(10, 2.6 * len(picked)), sharex=True)
    axes = axes if len(picked) > 1 else [axes]
    for ax, path in zip(axes, picked):
        s = read_csv(path)
        episode = int(os.path.basename(path)[8:12])
        ax.plot(s["time"], s["uncontrolled_abs_acc"], color="0.6", lw=0.8, label="uncontrolled")
        ax.plot(s["time"], s["abs_acc"], lw=0.8, label=f"training, episode {episode}")
        ax.set_ylabel("abs. acc. [m/s²]")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"Training response: {run_label(run)}")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "training_response.png"), dpi=120)
    plt.close(fig)


def training_peaks(run, progress, out):
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(progress["episode"], progress["train_peak_abs_acceleration"], "o-", ms=3,
            label=run_label(run))
    ax.plot(progress["episode"], progress["uncontrolled_peak_abs_acceleration"], "k--", lw=1,
            label="uncontrolled peak")
    ax.set_xlabel("training episode")
    ax.set_ylabel("peak absolute acceleration [m/s²]")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "training_peaks.png"), dpi=120)
    plt.close(fig)


def test_records(run, out):
    for record_dir in sorted(glob.glob(os.path.join(run, "eval", "*"))):
        name = os.path.basename(record_dir)
        policy = read_csv(os.path.join(record_dir, "timeseries.csv"))
        panels = [("x", "displacement [m]"), ("v", "velocity [m/s]"),
                  ("abs_acc", "abs. acceleration [m/s²]"), ("force", "force [N]")]
        fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
        for ax, (key, label) in zip(axes, panels):
            for baseline, style in (("uncontrolled", dict(color="0.65", lw=0.8)),
                                    ("prior", dict(color="tab:green", lw=0.8)),
                                    ("lqr", dict(color="tab:orange", lw=0.8))):
                path = os.path.join(record_dir, f"timeseries_{baseline}.csv")
                if os.path.exists(path) and not (key == "force" and baseline == "uncontrolled"):
                    s = read_csv(path)
                    ax.plot(s["time"], s[key], label=baseline, **style)
            ax.plot(policy["time"], policy[key], color="tab:blue", lw=0.9, label="policy")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes[0].legend(loc="upper right", fontsize=8, ncol=4)
        axes[-1].set_xlabel("time [s]")
        fig.suptitle(f"Test record {name}: {run_label(run)}")
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"test_{name}.png"), dpi=120)
        plt.close(fig)


def learning_curves(progress, out):
    keys = [k for k in ("cost", "eval_cost", "critic_loss", "actor_loss", "lambda",
                        "entropy_weight", "entropy", "lyapunov_decrease") if k in progress]
    fig, axes = plt.subplots((len(keys) + 1) // 2, 2, figsize=(10, 2.4 * ((len(keys) + 1) // 2)))
    for ax, key in zip(axes.flat, keys):
        points = [(e, v) for e, v in zip(progress["episode"], progress[key]) if v is not None]
        if points:
            ax.plot(*zip(*points), "o-" if key == "eval_cost" else "-", ms=3)
        ax.set_title(key, fontsize=9)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "learning_curves.png"), dpi=120)
    plt.close(fig)


def main():
    if len(sys.argv) != 2 or not os.path.isfile(os.path.join(sys.argv[1], "progress.csv")):
        sys.exit(__doc__.strip().splitlines()[-1] + "\n(RUN_DIR must hold progress.csv)")
    run = sys.argv[1]
    out = os.path.join(run, "plots")
    os.makedirs(out, exist_ok=True)
    progress = read_csv(os.path.join(run, "progress.csv"))
    training_response(run, out)
    training_peaks(run, progress, out)
    test_records(run, out)
    learning_curves(progress, out)
    print(out)


if __name__ == "__main__":
    main()
