#!/usr/bin/env bash
# Set everything up (scripts/setup.sh), then run the main job on a built-in
# example: generate a synthetic scan, segment it, draw the result and score it
# against the generator's ground truth. Everything lands in out/demo/.
# Usage: bash scripts/demo.sh [posture] [seed]     (default: a_pose 5)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
pose=${1:-a_pose}
seed=${2:-5}
out=out/demo
mkdir -p "$out"
pcseg=.venv/bin/pcseg
$pcseg synth --pose "$pose" --seed "$seed" -o "$out/scan.ply" --preview "$out/truth.png" --force
$pcseg segment "$out/scan.ply" -o "$out/scan.segmented.ply" \
  --landmarks-out "$out/scan.segmented.landmarks.json" --report "$out/report.png"
$pcseg baseline kmeans "$out/scan.ply" -o "$out/scan.kmeans.ply"
echo "== pcseg segment against the ground truth"
$pcseg eval "$out/scan.segmented.ply" --truth "$out/scan.truth.ply" \
  --landmarks "$out/scan.segmented.landmarks.json" --truth-landmarks "$out/scan.landmarks.json"
echo "== k-means baseline (clusters mapped to their majority part)"
$pcseg eval "$out/scan.kmeans.ply" --truth "$out/scan.truth.ply" | head -n 4
echo
echo "Pictures: $out/report.png (result with landmarks), $out/truth.png (ground truth)."
echo "Look at it in 3D: .venv/bin/pcseg view $out/scan.segmented.ply --landmarks $out/scan.segmented.landmarks.json"
