#!/usr/bin/env bash
# Regenerates the side-by-side Cornell box pictures of the README and the issue-5 note:
#   docs/images/cornell-{pathtraced,gather,smooth,flat}.png
# all 256×256 at one exposure, through the CLI (`facerad render ... --preview`), so they show
# exactly what a user gets: the path-traced reference (1024 spp) and the three displays of the
# face cluster radiosity solution (16 stratified pixel samples each, 4 gather rays per link).
#
#   scripts/cornell_pictures.sh [path/to/facerad]     (default: build/facerad, or $FACERAD)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
facerad=${1:-${FACERAD:-$root/build/facerad}}
[[ -x "$facerad" ]] || { echo "cornell_pictures.sh: no facerad binary at $facerad (build first, or pass its path)" >&2; exit 1; }
scene=$root/scenes/cornell-box/cornell-box.json
out=$root/docs/images
size=256
exposure=0   # stops; one exposure for all four pictures so they compare directly
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

common=(--width "$size" --height "$size" --exposure "$exposure" --quiet)
"$facerad" render "$scene" -o "$work/pathtraced.exr" --method pathtrace --spp 1024 "${common[@]}" \
  --preview "$out/cornell-pathtraced.png"
for display in gather smooth flat; do
  "$facerad" render "$scene" -o "$work/$display.exr" --method fcr --display "$display" --pixel-samples 16 \
    --gather-rays 4 "${common[@]}" --preview "$out/cornell-$display.png"
done
echo "wrote $out/cornell-{pathtraced,gather,smooth,flat}.png"
# Each display against the path-traced reference (whole image, so the emitter's own pixels weigh
# in; tests/render/test_gather.cpp also measures away from the emitter).
for display in gather smooth flat; do
  echo "$display vs path-traced: $("$facerad" compare "$work/$display.exr" "$work/pathtraced.exr" | tr '\n' ' ')"
done
