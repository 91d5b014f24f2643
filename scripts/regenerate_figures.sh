#!/usr/bin/env bash
# Regenerates every figure the examples' READMEs show, from the runs of the
# scenarios they quote: each case is run into out/figures/CASE/ (one at a
# time, under nice), drawn with `demix plot` (and, for the drum's
# cross-sections, examples/study002_drum/cross_sections.py), and the figures
# the README shows are copied into its folder. The runs' own numbers (the
# probes' CSV and JSON files, summary.json) stay in out/figures/ for the
# READMEs' text. Runs are deterministic: the same commit gives the same
# figures, to the pixel, for any thread count; a different commit may give
# another realisation of the same chaotic flow.
#
# usage: bash scripts/regenerate_figures.sh [--keep] [--threads N] [STUDY ...]
#   STUDY     study000 study001 study002 study003 study004 vibrated_cylinder (default: all)
#   --keep    reuse a case's finished run (summary.json "ok") instead of running it again
#   --threads threads per run (default 1: on a busy machine two threads wait for each other)
# Cost on the 2-core development machine, unloaded: about 1 h 20 min for all.
set -euo pipefail
cd "$(dirname "$0")/.."
keep=0
threads=1
studies=()
while [ $# -gt 0 ]; do
  case "$1" in
    --keep) keep=1 ;;
    --threads) threads="$2"; shift ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) studies+=("$1") ;;
  esac
  shift
done
[ ${#studies[@]} -eq 0 ] && studies=(study004 study002 study001 study000 study003 vibrated_cylinder)

demix=build/demix
[ -x "$demix" ] || make program
py=/usr/bin/python3
out=out/figures
mkdir -p "$out"
echo "figures of commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src scripts || echo ' (with uncommitted changes)')"

# run CASE SCENARIO: runs SCENARIO into out/figures/CASE and draws its probes.
run() {
  local case=$1 scenario=$2 dir=$out/$1
  if [ $keep -eq 1 ] && [ -f "$dir/summary.json" ] && grep -q '"status": "ok"' "$dir/summary.json"; then
    echo "$case: kept the finished run in $dir"
  else
    echo "$case: running $scenario ($(date +%H:%M))"
    local t0=$SECONDS
    nice -n 10 "$demix" run "$scenario" --out "$dir" --overwrite --threads "$threads" --quiet 2> "$out/$case.log"
    echo "$case: done in $(( (SECONDS - t0) / 60 )) min $(( (SECONDS - t0) % 60 )) s"
  fi
  "$demix" plot "$dir" > /dev/null
}

# fig CASE FILE DEST: copies out/figures/CASE/FILE to DEST.
fig() {
  cp "$out/$1/$2" "$3"
  echo "  $3"
}

for study in "${studies[@]}"; do
  case "$study" in
    study004)
      d=examples/study004_vibrated_bed
      run s004_gamma3 "$d/quick.toml"
      fig s004_gamma3 probes/segregation.png "$d/quick_gamma3_segregation.png"
      sed 's/gamma = 3.0/gamma = 1.0/' "$d/quick.toml" > "$out/s004_gamma1.toml"
      run s004_gamma1 "$out/s004_gamma1.toml"
      fig s004_gamma1 probes/segregation.png "$d/quick_gamma1_segregation.png"
      ;;
    study002)
      d=examples/study002_drum
      for c in quick quick_size2 upscaled_size4 upscaled_ternary; do
        run "s002_$c" "$d/$c.toml"
        $py "$d/cross_sections.py" "$out/s002_$c" "$out/s002_$c/cross_section.png" > /dev/null
        fig "s002_$c" cross_section.png "$d/${c}_cross_section.png"
      done
      fig s002_quick probes/annuli.png "$d/quick_annuli.png"
      fig s002_quick probes/core.png "$d/quick_radial_area.png"
      fig s002_quick_size2 probes/annuli.png "$d/quick_size2_annuli.png"
      fig s002_upscaled_ternary probes/annuli.png "$d/upscaled_ternary_annuli.png"
      ;;
    study001)
      d=examples/study001_silo
      for c in quick quick_flat quick_no_belt quick_flat_no_belt; do run "s001_$c" "$d/$c.toml"; done
      fig s001_quick probes/charge.png "$d/quick_charge.png"
      fig s001_quick probes/outlet.png "$d/quick_outlet.png"
      fig s001_quick_flat probes/outlet.png "$d/quick_flat_outlet.png"
      ;;
    study000)
      d=examples/study000_wedge_hopper
      run s000_quick "$d/quick.toml"
      fig s000_quick probes/outlet.png "$d/quick_outlet.png"
      fig s000_quick probes/grid_cells.png "$d/quick_grid_cells.png"
      fig s000_quick probes/grid.png "$d/quick_grid_bands.png"
      fig s000_quick probes/grid_interior_cells.png "$d/quick_grid_interior_cells.png"
      ;;
    study003)
      d=examples/study003_hopper_chute_heap
      for c in quick quick_L1 quick_L2 quick_L75_25 quick_L25_75; do run "s003_$c" "$d/$c.toml"; done
      fig s003_quick probes/si_hopper.png "$d/quick_si_hopper.png"
      fig s003_quick probes/si_chute.png "$d/quick_si_chute.png"
      fig s003_quick probes/heap_radial.png "$d/quick_heap_radial.png"
      fig s003_quick probes/heap_vertical.png "$d/quick_heap_vertical.png"
      fig s003_quick_L1 probes/hopper_outflow.png "$d/quick_L1_hopper_outflow.png"
      ;;
    vibrated_cylinder)
      d=examples/vibrated_cylinder
      run vibrated_cylinder "$d/vibrated_cylinder.toml"
      fig vibrated_cylinder probes/segregation.png "$d/vibrated_cylinder_segregation.png"
      ;;
    *) echo "regenerate_figures.sh: unknown study '$study'" >&2; exit 2 ;;
  esac
done
