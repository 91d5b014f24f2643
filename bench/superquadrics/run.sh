#!/usr/bin/env bash
# Superquadric benchmark: superquadrics.toml and spheres.toml one after the
# other on one thread, printing each stage's particle-steps per second.
#   bench/superquadrics/run.sh [--quick]   (--quick: a tenth of the steps)
set -euo pipefail
cd "$(dirname "$0")/../.."
make program > /dev/null
out=out/bench_superquadrics
mkdir -p "$out"
for bed in superquadrics spheres; do
  src=bench/superquadrics/$bed.toml
  if [ "${1:-}" = "--quick" ]; then
    sed -e 's/end = { steps = 30000 }/end = { steps = 3000 }/' -e 's/end = { steps = 10000 }/end = { steps = 1000 }/' "$src" > "$out/$bed.toml"
    src=$out/$bed.toml
  fi
  build/demix run "$src" --out "$out/$bed" --threads 1 --quiet --overwrite
  /usr/bin/python3 -c "
import json, sys
s = json.load(open('$out/$bed/summary.json'))
for st in s['stages'][1:]:
    print(f\"$bed {st['name']:7} {st['steps']:6d} steps {st['wall_seconds']:8.1f} s {st['particle_steps_per_second']:10.3g} particle-steps/s\")"
done
