#!/usr/bin/env bash
# Regenerates docs/learned, the learned-pilot benchmark (agents/benchmark.py, agents/aggregate.py),
# every run's learning curve measured on benchmark seeds 100000-100009:
#   1. PPO on Carry's four mappings over SEEDS (default 5) training seeds, STEPS (default 250000)
#      timesteps each, with the task's tuned config ("PPO") and with one config for every mapping
#      ("PPO-one-config", the headline comparison);
#   2. PPO tried on a lift: BoxLift-DCM, the task's config, LIFT_SEEDS (default 0,1), STEPS each;
#   3. BC on all 12 IDs over BC_SEEDS (default 3) training seeds, each ID cloning its own noisy-expert
#      demonstrations (scripts/make_noisy_datasets.sh), one BC config for all: BC_OPTIONS.
# The runs (pilot folders) stay in out/learned; an interrupted run of this script goes on where it
# stopped (finished runs are kept). Wall time on the 2-core development machine: README, "Learned
# pilots over training seeds". The task's own PPO budget is 1000000 steps (about 11 min per run).
# On a Ray cluster: add --ray ADDRESS (each run is a Ray task; teleop-env installed on every node).
set -euo pipefail
cd "$(dirname "$0")/.."
out=out/learned
ppo=(--env 'teleop/Carry-{mapping}-v0' --seeds "${SEEDS:-0,1,2,3,4}" --steps "${STEPS:-250000}"
     --eval-every 50000 --eval-episodes 10 --out "$out")
.venv/bin/teleop-train "${ppo[@]}" "$@"
.venv/bin/teleop-train "${ppo[@]}" --one-config "$@"
.venv/bin/teleop-train --env teleop/BoxLift-DCM-v0 --seeds "${LIFT_SEEDS:-0,1}" --steps "${STEPS:-250000}" \
  --eval-every 50000 --eval-episodes 10 --out "$out" "$@"
bash scripts/make_noisy_datasets.sh
# shellcheck disable=SC2086  # BC_OPTIONS is a list of options
.venv/bin/teleop-train --algo BC --env 'teleop/{task}-{mapping}-v0' --dataset 'datasets/noisy/{task}-{mapping}' \
  --seeds "${BC_SEEDS:-0,1,2}" ${BC_OPTIONS:---chunk 25 --lean-range-deg 16} --eval-episodes 10 --out "$out" "$@"
mkdir -p docs/learned
cp "$out"/curves.json "$out"/aggregate.json "$out"/aggregate.md "$out"/learning_curves.png \
  "$out"/final_success.png docs/learned/
