#!/usr/bin/env bash
# Regenerates docs/learned: PPO on Carry's four mappings over training seeds, one config and budget
# for all (the task's), each run's learning curve measured on benchmark seeds 100000-100009, and
# the aggregates (teleop-train --seeds; agents/benchmark.py, agents/aggregate.py). The runs (pilot
# folders) stay in out/learned_carry; an interrupted run of this script goes on where it stopped.
# SEEDS and STEPS choose the sweep: the defaults (5 seeds, 250000 steps) took about 75 min on the
# 2-core development machine (3.2-4.3 min per run, measurements included); the task's own budget is
# 1000000 steps (about 11 min per run). --one-config adds the headline rows (one config for all).
# On a Ray cluster: add --ray ADDRESS (each run is a Ray task; teleop-env installed on every node).
set -euo pipefail
cd "$(dirname "$0")/.."
out=out/learned_carry
.venv/bin/teleop-train --env 'teleop/Carry-{mapping}-v0' --seeds "${SEEDS:-0,1,2,3,4}" --steps "${STEPS:-250000}" \
  --eval-every 50000 --eval-episodes 10 --out "$out" "$@"
mkdir -p docs/learned
cp "$out"/curves.json "$out"/aggregate.json "$out"/aggregate.md "$out"/learning_curves.png \
  "$out"/final_success.png docs/learned/
