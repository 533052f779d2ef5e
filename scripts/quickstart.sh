#!/usr/bin/env bash
# The main job on built-in defaults: installs what is needed, builds, trains the paper's
# LQR-guided LAC on the built-in paper-like records, tests it against the LQR, the prior alone and
# no control, and draws the figures.   Usage: scripts/quickstart.sh [OUT_DIR] [guidedrl run flags]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out=${1:-results/quickstart}
shift || true
resume=()
[[ -e "$out/config.json" ]] && resume=(--resume)
build/guidedrl run experiments/configs/quickstart.json --out "$out" "${resume[@]}" "$@"
/usr/bin/python3 scripts/plot_run.py "$out"
/usr/bin/python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
t = s["training"]
print(f"training: max peak abs acc {t['max_train_peak_abs_acceleration']:.3f} m/s^2, "
      f"{t['episodes_exceeding_uncontrolled_peak']} of {t['episodes']} episodes above the "
      f"uncontrolled peak; best episode {t['best_episode']}")
for name, m in s.get("test", {}).items():
    row = lambda d: f"peak acc {d['peak_abs_acceleration']:.3f}  RMS acc {d['rms_abs_acceleration']:.3f}  RMS force {d['rms_force']:.3f}"
    print(f"test {name}:\n  policy        {row(m)}")
    for b in ("lqr", "prior", "uncontrolled"):
        if b in m:
            print(f"  {b:<13} {row(m[b])}")
PY
