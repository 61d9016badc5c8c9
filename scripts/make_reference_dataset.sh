#!/usr/bin/env bash
# Regenerates datasets/reference: the scripted expert on all nine IDs, state only.
# Carry: 2 episodes per mapping; BoxLift and BarbellLift: 1 (they are long), except BoxLift-DCM: 12,
# clean demonstrations for behaviour cloning (the zoo's BC pilot is cloned from the noisy expert's
# instead: scripts/make_bc_pilot.sh). Episode k has seed k.
set -euo pipefail
cd "$(dirname "$0")/.."
out=datasets/reference
rm -rf "$out"
first=1
for task in Carry BoxLift BarbellLift; do
  for mapping in Velocity DCM Manual; do
    n=1; [ "$task" = Carry ] && n=2; [ "$task-$mapping" = BoxLift-DCM ] && n=12
    flag=--resume; [ $first = 1 ] && flag=; first=0
    .venv/bin/teleop-record --env "teleop/$task-$mapping-v0" --pilot scripted:expert \
      --episodes "$n" --out "$out" --workers 2 --no-progress $flag
  done
done
