#!/usr/bin/env bash
# Dense-bed benchmark: demix against LIGGGHTS and LAMMPS on this machine, in
# one sitting. Installs the peers (Debian packages liggghts, lammps) if missing.
#   bench/compare.sh            full case: 40,000 settle + 10,000 dense steps (~15 min)
#   bench/compare.sh --quick    4,000 + 1,000 steps, for a first look
set -euo pipefail
cd "$(dirname "$0")/.."
missing=()
command -v liggghts > /dev/null || missing+=(liggghts)
command -v lmp > /dev/null || missing+=(lammps)
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq && $SUDO apt-get install -y -qq "${missing[@]}"
fi
command -v /usr/bin/time > /dev/null || { SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"; $SUDO apt-get install -y -qq time; }
make build > /dev/null
shared="${SHARED_BENCH:-$(cd .. && pwd)/shared/bench}"
/usr/bin/python3 bench/compare.py build/demix "$shared" out/compare "$@"
