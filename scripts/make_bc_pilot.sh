#!/usr/bin/env bash
# Regenerates agents/zoo/bc_boxlift_dcm: records the BC pilot's demonstrations (the scripted
# expert with three times its motor noise, profile "noisy", on BoxLift-DCM, seeds 3000-3149, the
# successful episodes kept: 124 of the 150, datasets/boxlift_dcm_noisy, 283 MB, not in git; a
# dataset already there is reused, so delete it to record afresh after changing the code), clones
# them with 25-step action chunks and training seed 1, and evaluates the pilot on seeds 0-19.
# About 15 minutes on 2 cores (8 with the dataset already there). The training seed matters as
# much as the data: seeds 0, 1 and 2 of the same run measured 11/20, 20/20 and 0/20
# (agents/zoo/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
data=datasets/boxlift_dcm_noisy
if [ ! -d "$data" ]; then
  .venv/bin/teleop-record --env teleop/BoxLift-DCM-v0 --pilot scripted:noisy --episodes 150 --seed 3000 \
    --out "$data" --workers 2 --only-success
fi
tmp=$(mktemp -d)
.venv/bin/teleop-train --algo BC --dataset "$data" --env teleop/BoxLift-DCM-v0 --epochs 30 --chunk 25 \
  --seed 1 --out "$tmp/bc_boxlift_dcm"
rm -rf agents/zoo/bc_boxlift_dcm && mkdir -p agents/zoo/bc_boxlift_dcm
cp "$tmp/bc_boxlift_dcm"/{bc.pt,meta.json} agents/zoo/bc_boxlift_dcm/
rm -rf "$tmp"
.venv/bin/teleop-eval --env teleop/BoxLift-DCM-v0 --pilot bc:agents/zoo/bc_boxlift_dcm --seeds 20 --first-seed 0 \
  --out out/zoo_eval/bc_boxlift_dcm --workers 2 --no-progress
