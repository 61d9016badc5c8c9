#!/usr/bin/env bash
# Regenerates docs/payload_sweep.png and the payload table of the README: the scripted expert on
# every mapping of Carry with payloads of 0.5-3.0 kg, then on Manual alone with 3.1-6.0 kg, 20
# benchmark seeds each (teleop_env/seeds.py); the figure draws the three sweeps as one. About an
# hour on the 2-core development machine, shared.
set -euo pipefail
cd "$(dirname "$0")/.."
export MUJOCO_GL=${MUJOCO_GL:-egl} HF_HUB_OFFLINE=1
run() { .venv/bin/teleop-compare --task Carry --pilots scripted:expert --seeds 20 --workers 2 --no-progress "$@"; }
run --sweep payload_mass=0.5,1.0,1.5,2.0,2.5,3.0 --out out/sweep_payload
run --mappings Manual --sweep payload_mass=3.1,3.2,3.3,3.4 --out out/sweep_payload_fine
run --mappings Manual --sweep payload_mass=3.5,4.0,4.5,5.0,6.0 --out out/sweep_payload_heavy
# The same pilot with three times Carry's 30 s: does it arrive later, or not at all?
run --mappings Manual --kwargs '{"duration": 90.0}' --sweep payload_mass=3.3,3.5,4.0,4.5,5.0 --out out/sweep_payload_90s
.venv/bin/python - <<'PY'
import json
import shutil
from pathlib import Path

from teleop_env.apps import sweep

reports = [json.loads(Path(f"out/{d}/sweep.json").read_text())
           for d in ("sweep_payload", "sweep_payload_fine", "sweep_payload_heavy")]
table, merged = sweep.merge(reports)
out = Path("out/sweep_payload_all")
out.mkdir(parents=True, exist_ok=True)
shutil.copy(sweep.plot(table, merged, out)[-1], "docs/payload_sweep.png")
print("wrote docs/payload_sweep.png")
PY
