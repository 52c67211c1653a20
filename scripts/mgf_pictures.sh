#!/usr/bin/env bash
# Regenerates the MGF pictures of the README and the issue-8 note:
#   docs/images/mgf-{classroom,hospital}-{fcr,pathtrace}.png
# through the CLI at the automatic camera (scene/scene_framing.h), one exposure per scene for both
# methods, and prints each command's wall time and fcr against the path tracer (facerad compare).
# Needs ../shared/mgf (the classic scenes; never copied into the repository). The hospital is
# hosp.mgf with grey stand-ins (rd 0.5) for the ../Materials libraries it includes and the shared
# set lacks, exactly as tests/scene/test_mgf_scenes.cpp does.
#
#   scripts/mgf_pictures.sh [path/to/facerad]     (default: build/facerad, or $FACERAD)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
facerad=${1:-${FACERAD:-$root/build/facerad}}
[[ -x "$facerad" ]] || { echo "mgf_pictures.sh: no facerad binary at $facerad (build first, or pass its path)" >&2; exit 1; }
mgf=$root/../shared/mgf
[[ -d "$mgf" ]] || { echo "mgf_pictures.sh: no MGF scenes at $mgf" >&2; exit 1; }
out=$root/docs/images
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The hospital with material stand-ins, in a scratch copy (the user's files are never touched).
mkdir -p "$work/hospital" "$work/Materials"
cp "$mgf"/hospital/*.mgf "$work/hospital/"
for name in Sand Asphalt OakWood PineWood Redwood Chrome Dupont_Chip28 Dupont_Chip53 Dupont_Chip73 \
            Dupont_Chip80 Dupont_Chip90 Dupont_Chip105; do
  printf 'c %s =\nm %s =\n\tc %s\n\trd 0.5\n' "$name" "$name" "$name"
done > "$work/Materials/dupont.mgf"
for empty in illums.mgf realobj.mgf custommats.mgf; do : > "$work/Materials/$empty"; done

width=320
height=240
render() {  # scene name, input, exposure
  local name=$1 input=$2 exposure=$3 start
  local common=(--width "$width" --height "$height" --exposure "$exposure" --quiet)
  start=$(date +%s.%N)
  "$facerad" render "$input" -o "$work/$name-pt.exr" --method pathtrace --spp 256 "${common[@]}" \
    --preview "$out/mgf-$name-pathtrace.png"
  local pt=$(echo "$(date +%s.%N) - $start" | bc)
  start=$(date +%s.%N)
  "$facerad" render "$input" -o "$work/$name-fcr.exr" --method fcr --error 1e-3 --display gather "${common[@]}" \
    --preview "$out/mgf-$name-fcr.png" --stats "$work/$name-fcr.json"
  local fcr=$(echo "$(date +%s.%N) - $start" | bc)
  printf '%s: path tracer 256 spp %.1f s, fcr (--error 1e-3, gather) %.1f s wall (whole command)\n' "$name" "$pt" "$fcr"
  echo "  fcr vs path tracer: $("$facerad" compare "$work/$name-fcr.exr" "$work/$name-pt.exr" | tr '\n' ' ')"
}
render classroom "$mgf/salon/classroom.mgf" 1
render hospital "$work/hospital/hosp.mgf" 1
echo "wrote $out/mgf-{classroom,hospital}-{fcr,pathtrace}.png"
