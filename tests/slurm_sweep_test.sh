#!/usr/bin/env bash
# Opt-in (ctest label `slurm`): `guidedrl sweep --executor slurm --submit` on a throwaway
# single-node Slurm (scripts/slurm_local.sh). A 2 seeds x 2 alphas sweep of tiny training runs is
# submitted as one job array, limited to 2 tasks at a time; the test waits for the array to leave
# the queue and checks that every run wrote summary.json with status ok.
#   tests/slurm_sweep_test.sh GUIDEDRL_BINARY
# Exit 0 pass, 1 fail, 77 skipped (no slurmctld on PATH, or not root).
set -uo pipefail
export PATH="$PATH:/usr/sbin:/sbin"

guidedrl=${1:?usage: $0 GUIDEDRL_BINARY}
source_dir=$(cd "$(dirname "$0")/.." && pwd)
slurm_local=$source_dir/scripts/slurm_local.sh
runs_expected=4
queue_timeout=${GUIDEDRL_SLURM_TIMEOUT:-240}

if ! command -v slurmctld >/dev/null; then
  echo "SKIP: slurmctld not installed (GUIDEDRL_SLURM=1 scripts/setup.sh --deps installs Slurm)"
  exit 77
fi
if [[ $(id -u) -ne 0 ]]; then
  echo "SKIP: a local Slurm needs root (SlurmdUser=root)"
  exit 77
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/guidedrl-slurm.XXXXXX")
state=$work/slurm-state
out=$work/sweep
passed=0

cleanup() {
  "$slurm_local" stop "$state" || true
  if ((passed)); then
    rm -rf "$work"
  else
    echo "--- left for inspection: $work"
  fi
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*"
  for f in "$out"/slurm/logs/*; do
    [[ -f "$f" ]] && { echo "--- $f"; tail -n 20 "$f"; }
  done
  for f in "$state"/log/slurmctld.log "$state"/log/slurmd.log; do
    [[ -f "$f" ]] && { echo "--- $f"; tail -n 20 "$f"; }
  done
  echo "FAIL: $*"
  exit 1
}

"$slurm_local" start "$state" || fail "could not start the local Slurm"
export SLURM_CONF=$state/slurm.conf

cat >"$work/sweep.json" <<'EOF'
{
  "name": "slurm-sweep-test",
  "seed": 0,
  "env": {"type": "duffing", "steps": 100,
          "ground_motion": {"type": "record", "path": "builtin:paper_like_train", "interpolation": "hold"}},
  "prior": {"type": "lqr", "alpha": 0.5,
            "assumed_model": {"mass": 1.6, "damping": -0.5, "stiffness": 181.0}},
  "agent": {"type": "lac", "batch_size": 16,
            "actor": {"widths": [16, 16]}, "critic": {"widths": [16, 16]}},
  "train": {"episodes": 3, "learning_starts": 50, "checkpoint_every": 2},
  "eval": {"every": 2},
  "test": {"records": [{"name": "test", "type": "record", "path": "builtin:paper_like_test",
                        "interpolation": "hold"}]},
  "sweep": {"axes": {"seed": [0, 1], "prior.alpha": [0.25, 0.5]}}
}
EOF

submit_log=$work/submit.log
"$guidedrl" sweep "$work/sweep.json" --out "$out" --executor slurm --submit -j 2 >"$submit_log" 2>&1
rc=$?
cat "$submit_log"
((rc == 0)) || fail "guidedrl sweep --submit exited $rc"
[[ -f "$out/slurm/array.sbatch" ]] || fail "no $out/slurm/array.sbatch"
commands=$(grep -c . "$out/commands.txt" 2>/dev/null || echo 0)
((commands == runs_expected)) || fail "commands.txt has $commands runs, expected $runs_expected"
job=$(sed -n 's/.*Submitted batch job \([0-9][0-9]*\).*/\1/p' "$submit_log" | head -n 1)
[[ -n "$job" ]] || fail "no 'Submitted batch job N' in the output of guidedrl sweep"
echo "job array $job submitted; $(grep -E '^#SBATCH' "$out/slurm/array.sbatch" | tr '\n' ' ')"

start=$SECONDS
while :; do
  queued=$(squeue -h -j "$job" -o '%i %T' 2>/dev/null)
  [[ -z "$queued" ]] && break
  ((SECONDS - start < queue_timeout)) || { squeue -j "$job"; fail "job $job still queued after ${queue_timeout} s"; }
  sleep 2
done
echo "job array $job left the queue after $((SECONDS - start)) s"

ok=0
for dir in "$out"/runs/*/; do
  id=$(basename "$dir")
  summary=$dir/summary.json
  if [[ -f "$summary" ]] && grep -Eq '"status"[[:space:]]*:[[:space:]]*"ok"' "$summary"; then
    status=ok
    ok=$((ok + 1))
  elif [[ -f "$summary" ]]; then
    status=$(sed -n 's/.*"status"[[:space:]]*:[[:space:]]*"\([^"]*\)".*/\1/p' "$summary" | head -n 1)
  else
    status="no summary.json"
  fi
  echo "run $id: $status"
done
logs=$(find "$out/slurm/logs" -type f 2>/dev/null | wc -l)
echo "$ok/$runs_expected runs ok, $logs task logs in $out/slurm/logs"
((ok == runs_expected)) || fail "$ok of $runs_expected runs finished with status ok"
((logs == runs_expected)) || fail "$logs task logs, expected one per array task ($runs_expected)"
passed=1
echo "PASS"
