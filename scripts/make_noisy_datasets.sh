#!/usr/bin/env bash
# Records the demonstrations that BC clones on every ID: the scripted expert with three times its
# motor noise (profile "noisy"), EPISODES episodes per ID (default 30) on development seeds
# 3000, 3001, ..., the successful ones kept, state only, in datasets/noisy/<Task>-<Mapping> (not
# in git). Where the noisy expert succeeds in none (BoxLift-Manual: 0 of 30, as measured), the
# plain expert is recorded instead, on the same seeds, and the dataset says so (its episodes'
# pilot). A dataset already there is kept, so an interrupted run goes on with the next ID; delete
# datasets/noisy to record afresh after changing the code. Then:
#   teleop-train --algo BC --env 'teleop/{task}-{mapping}-v0' --dataset 'datasets/noisy/{task}-{mapping}' --seeds 0,1,2
# (scripts/make_learned_benchmark.sh runs both).
set -euo pipefail
cd "$(dirname "$0")/.."
episodes() { .venv/bin/python -c "import json, sys; print(json.load(open(sys.argv[1]))['total_episodes'])" "$1/meta/info.json"; }
for task in Carry BoxLift BarbellLift; do
  for mapping in Velocity DCM Manual Hybrid; do
    out=datasets/noisy/$task-$mapping
    if [ -d "$out" ] && [ "$(episodes "$out")" -gt 0 ]; then echo "$out is there: kept"; continue; fi
    for profile in noisy expert; do
      .venv/bin/teleop-record --env "teleop/$task-$mapping-v0" --pilot "scripted:$profile" --episodes "${EPISODES:-30}" \
        --seed 3000 --only-success --workers 2 --no-progress --force --out "$out"
      [ "$(episodes "$out")" -gt 0 ] && break
    done
  done
done
