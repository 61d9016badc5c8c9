#!/usr/bin/env bash
# Regenerates agents/zoo/bc_boxlift_dcm: records the BC pilot's demonstrations (the scripted
# expert with three times its motor noise, profile "noisy", on BoxLift-DCM, seeds 3000-3149, the
# 66 successful episodes kept: datasets/boxlift_dcm_noisy, 135 MB, not in git; a dataset already
# there is reused, so delete it to record afresh after changing the code), clones them with
# 25-step action chunks, and evaluates the pilot on seeds 0-19. About 10 minutes on 2 cores.
# The zoo's pilot was made at commit 23be32d (see agents/zoo/README.md); today's scripted pilot
# grips higher, succeeds in 94 of the 150, and the pilot cloned from them measured 8/20.
set -euo pipefail
cd "$(dirname "$0")/.."
data=datasets/boxlift_dcm_noisy
if [ ! -d "$data" ]; then
  .venv/bin/teleop-record --env teleop/BoxLift-DCM-v0 --pilot scripted:noisy --episodes 150 --seed 3000 \
    --out "$data" --workers 2 --only-success
fi
tmp=$(mktemp -d)
.venv/bin/teleop-train --algo BC --dataset "$data" --env teleop/BoxLift-DCM-v0 --epochs 30 --chunk 25 \
  --out "$tmp/bc_boxlift_dcm"
rm -rf agents/zoo/bc_boxlift_dcm && mkdir -p agents/zoo/bc_boxlift_dcm
cp "$tmp/bc_boxlift_dcm"/{bc.pt,meta.json} agents/zoo/bc_boxlift_dcm/
rm -rf "$tmp"
.venv/bin/teleop-eval --env teleop/BoxLift-DCM-v0 --pilot bc:agents/zoo/bc_boxlift_dcm --seeds 20 \
  --out out/zoo_eval/bc_boxlift_dcm --workers 2 --no-progress
