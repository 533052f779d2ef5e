#!/usr/bin/env bash
# Checks that the top-level folders include one another only in the direction their libraries
# link (CMakeLists.txt): core <- {envs, policies <- algorithms} <- experiments.
#   core/        nothing of ours outside core/ (every quoted include is one of ours)
#   envs/        nothing from policies/, algorithms/ or experiments/
#   policies/    nothing from envs/, algorithms/ or experiments/
#   algorithms/  nothing from envs/ or experiments/
# An include that climbs out of its folder ("../x.h") is refused in these folders too, since it
# would hide where it lands. Prints one line per offending include (file:line:include) and exits 1
# if there is any. Usage: scripts/check_layering.sh [SOURCE_DIR] (default: this script's tree).
set -euo pipefail

root="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
cd "$root"
for folder in core envs policies algorithms; do
  if [[ ! -d "$folder" ]]; then
    echo "check_layering: no folder $root/$folder" >&2
    exit 2
  fi
done

include='[[:space:]]*#[[:space:]]*include[[:space:]]*'

# file:line:text of every include line under folder $1 that matches the extended regex $2.
includes() {
  find "$1" -type f \( -name '*.h' -o -name '*.hpp' -o -name '*.cpp' -o -name '*.cc' \) -print0 |
    sort -z | xargs -0 -r grep -HnE -e "^${include}$2" || true
}

hits=$(
  {
    # core: any quoted include that is not core's own, and any of our folders in angle brackets.
    includes core '"' | { grep -vE "^[^:]+:[0-9]+:${include}\"core/" || true; }
    includes core '<(envs|policies|algorithms|experiments|tests)/'
    includes envs '["<](policies|algorithms|experiments)/'
    includes policies '["<](envs|algorithms|experiments)/'
    includes algorithms '["<](envs|experiments)/'
    for folder in envs policies algorithms; do
      includes "$folder" '["<]\.\./'
    done
  } | sort -t: -k1,1 -k2,2n -u
)

if [[ -n "$hits" ]]; then
  printf '%s\n' "$hits"
  exit 1
fi
