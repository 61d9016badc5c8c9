#!/usr/bin/env bash
# Regenerates docs/learned: PPO on Carry's four mappings over training seeds, one config and budget
# for all (the task's), each run's learning curve measured on benchmark seeds 100000-100009, and
# the aggregates (teleop-train --seeds; agents/benchmark.py, agents/aggregate.py). The runs (pilot
# folders) stay in out/learned_carry; an interrupted run of this script goes on where it stopped.
# SEEDS and STEPS choose the sweep: 0,1,2 and 250000 took 52 min on the 2-core development machine
# (4.3 min per run, measurements included); the task's own budget is 1000000 steps.
# On a Ray cluster: add --ray ADDRESS (each run is a Ray task; teleop-env installed on every node).
set -euo pipefail
cd "$(dirname "$0")/.."
out=out/learned_carry
.venv/bin/teleop-train --env 'teleop/Carry-{mapping}-v0' --seeds "${SEEDS:-0,1,2}" --steps "${STEPS:-250000}" \
  --eval-every 50000 --eval-episodes 10 --out "$out" "$@"
mkdir -p docs/learned
cp "$out"/curves.json "$out"/aggregate.json "$out"/aggregate.md "$out"/learning_curves.png \
  "$out"/final_success.png docs/learned/
