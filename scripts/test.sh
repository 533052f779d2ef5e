#!/usr/bin/env bash
# Installs what the build needs, builds Release, and runs the whole test suite through ctest.
# Tests that use the paper's reference data find it in ../shared and skip with a message without it.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
ctest --test-dir build --output-on-failure --no-tests=error -j "$(nproc)" -LE slurm "$@"
