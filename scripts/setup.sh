#!/usr/bin/env bash
# Installs every Debian package guidedrl needs, then configures and builds Release into build/.
# Idempotent: packages already present and an up-to-date build are skipped quickly.
#   scripts/setup.sh            packages + build
#   scripts/setup.sh --deps     packages only
#   GUIDEDRL_PEER=1 ...         also python3-torch, for scripts/bench_peer.py
#   GUIDEDRL_SLURM=1 ...        also Slurm and munge, for the opt-in `ctest -L slurm` test
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config git
  libtorch-dev libeigen3-dev libcli11-dev nlohmann-json3-dev catch2 libspdlog-dev libfmt-dev
  libopenblas0-openmp libopenblas-openmp-dev
  python3 python3-matplotlib python3-numpy
)
[[ "${GUIDEDRL_PEER:-0}" == 1 ]] && packages+=(python3-torch)
[[ "${GUIDEDRL_SLURM:-0}" == 1 ]] && packages+=(slurmctld slurmd slurm-client munge)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  echo "setup: installing ${missing[*]}"
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

# LibTorch links libblas.so.3; Debian's alternatives must point it at OpenBLAS (OpenMP build),
# otherwise every matrix product runs on the netlib reference BLAS (~20x slower).
for alt in libblas.so.3-x86_64-linux-gnu liblapack.so.3-x86_64-linux-gnu; do
  target=$(update-alternatives --list "$alt" 2>/dev/null | grep openblas-openmp | head -n 1 || true)
  [[ -n "$target" ]] && update-alternatives --set "$alt" "$target" >/dev/null 2>&1 || true
done

[[ "${1:-}" == "--deps" ]] && exit 0

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --parallel "$(nproc)"
