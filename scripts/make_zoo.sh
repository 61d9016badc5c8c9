#!/usr/bin/env bash
# Regenerates agents/zoo: a PPO pilot for Carry on each mapping (teleop-train with the task's
# config, seed 0, Manual and Hybrid seed 1: their seed-0 runs learnt to succeed in 5/20 and 2/20,
# seed 1 in 16/20 and 20/20; the mappings in TWICE, none by default, are then trained as long
# again with --resume, seed 1),
# keeping what a pilot needs (meta.json, policy.pt, vecnormalize.json) and training.pt, which
# --resume needs (docs/pilots.md: data only, no pickles), and evaluates each on 20
# seeds. About 25 minutes per million steps on the 2-core development machine.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${STEPS:-1000000}
for mapping in ${MAPPINGS:-Velocity DCM Manual Hybrid}; do
  name=ppo_carry_$(echo "$mapping" | tr '[:upper:]' '[:lower:]')
  tmp=$(mktemp -d)
  if [[ $mapping == Hybrid || $mapping == Manual ]]; then seed=1; else seed=0; fi
  .venv/bin/teleop-train --env "teleop/Carry-$mapping-v0" --steps "$steps" --seed "$seed" --out "$tmp/$name"
  if [[ " ${TWICE-} " == *" $mapping "* ]]; then
    .venv/bin/teleop-train --env "teleop/Carry-$mapping-v0" --steps "$steps" --seed 1 \
      --resume "$tmp/$name" --out "$tmp/$name.more"
    rm -rf "$tmp/$name" && mv "$tmp/$name.more" "$tmp/$name"
  fi
  rm -rf "agents/zoo/$name" && mkdir -p "agents/zoo/$name"
  cp "$tmp/$name"/{meta.json,policy.pt,training.pt,vecnormalize.json} "agents/zoo/$name/"
  rm -rf "$tmp"
  .venv/bin/teleop-eval --env "teleop/Carry-$mapping-v0" --pilot "sb3:agents/zoo/$name" --seeds 20 --first-seed 0 \
    --out "out/zoo_eval/$name" --workers 2 --no-progress
done
