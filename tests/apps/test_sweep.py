"""teleop-compare --sweep: a table and a figure per metric against an environment keyword or the
pilot; each value reaches the environment; a bad name or value is refused before anything runs."""

from __future__ import annotations

import csv
import json

import pytest

from teleop_env.apps import compare, sweep

pytestmark = pytest.mark.slow  # whole episodes or training: `-m "not slow"` skips them

SHORT = ["--task", "Carry", "--seeds", "1", "--first-seed", "0", "--no-progress"]
KWARGS = ["--kwargs", '{"duration": 1.0}']  # short episodes: the pilot is holding the box


def test_payload_sweep_writes_table_and_figures_and_each_value_reaches_the_env(tmp_path):
    out = tmp_path / "sweep"
    args = [*SHORT, *KWARGS, "--mappings", "DCM,Manual", "--sweep", "payload_mass=0.5,2.5", "--out", str(out)]
    assert compare.main(args) == 0
    rows = list(csv.DictReader((out / "sweep.csv").read_text().splitlines()))
    assert [(r["env_id"].split("-")[1], r["value"]) for r in rows] == [
        ("DCM", "0.5"), ("DCM", "2.5"), ("Manual", "0.5"), ("Manual", "2.5")
    ]  # fmt: skip
    assert all(r["sweep"] == "payload_mass" and r["episodes"] == "1" for r in rows)
    assert {"success_ci_low", "success_ci_high", "success_n", "F_hmi_rms_ci_low"} <= set(rows[0])
    report = json.loads((out / "sweep.json").read_text())
    assert [e["kwargs"] for e in report["episodes"]][:2] == [
        {"duration": 1.0, "payload_mass": 0.5}, {"duration": 1.0, "payload_mass": 2.5}
    ]  # fmt: skip
    manual = {e["value"]: e["metrics"] for e in report["episodes"] if "Manual" in e["env_id"]}
    assert manual["2.5"]["duration"] == pytest.approx(1.0)  # --kwargs reached it too
    assert manual["2.5"]["F_hmi_rms"] > 3 * manual["0.5"]["F_hmi_rms"]  # the pilot holds the payload
    md = (out / "sweep.md").read_text()
    assert "| env | pilot | payload_mass | n |" in md and "development seed 0" in md
    for key, _, _ in sweep.SWEEP_METRICS:
        assert (out / f"sweep_{key}.png").stat().st_size > 0
    assert (out / "sweep.png").stat().st_size > 0


def test_pilot_sweep_sweeps_the_pilots(tmp_path, monkeypatch):
    monkeypatch.setattr(sweep, "plot", lambda *args: [])  # drawn in the test above
    out = tmp_path / "pilots"
    pilots = ["--sweep", "pilot=scripted:expert,scripted:novice"]
    args = [*SHORT, "--kwargs", '{"duration": 0.2}', "--mappings", "DCM", *pilots, "--out", str(out)]
    assert compare.main(args) == 0
    rows = list(csv.DictReader((out / "sweep.csv").read_text().splitlines()))
    assert [(r["pilot"], r["value"]) for r in rows] == [
        ("scripted:expert", "scripted:expert"), ("scripted:novice", "scripted:novice")
    ]  # fmt: skip


@pytest.mark.parametrize(
    "spec, message",
    [
        ("payload=1,2", "'payload' is not an environment keyword"),
        ("K_fb=0,5", "K_fb=5: HMIParams.K_fb = 5 is above its maximum"),
        ("payload_mass=1,heavy", "'heavy' is not a finite JSON number"),
        ("payload_mass=-1", "payload_mass=-1: payload_mass must lie in"),
        ("latency=0.01,0.01", "repeated"),
        ("latency", "NAME=V1,V2"),
        ("duration=1,2", "also set in --kwargs"),
        ("pilot=scripted:expert,nobody", "pilot must be one of"),
    ],
)  # fmt: skip
def test_bad_sweeps_are_refused_in_one_line_before_anything_runs(tmp_path, capsys, spec, message):
    out = tmp_path / "never"
    assert compare.main([*SHORT, *KWARGS, "--sweep", spec, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and err.startswith("teleop-compare: ")
    assert not out.exists()


def test_every_environment_keyword_is_sweepable():
    from teleop_env.params import FIELD_GROUP

    names = sweep.sweepable()
    assert set(FIELD_GROUP) <= set(names)
    assert {"payload_mass", "duration", "lean_limit_deg", "auto_trigger", "pilot", "mass_error"} <= set(names)
    assert sweep.parse("K_fb=0,0.5,1").values == (0, 0.5, 1)
    assert sweep.parse("auto_trigger=true,false").values == (True, False)


def test_sweeps_of_one_keyword_merge_in_value_order():
    def report(values: list[str], envs: list[str]) -> dict:
        rows = [{"env_id": e, "pilot": "scripted:expert", "value": v} for e in envs for v in values]
        return {"sweep": "payload_mass", "values": values, "rows": rows}

    coarse = report(["2.0", "1.0"], ["teleop/Carry-DCM-v0", "teleop/Carry-Manual-v0"])
    fine = report(["1.5"], ["teleop/Carry-Manual-v0"])
    table, merged = sweep.merge([coarse, fine])
    assert merged.labels == ("1.0", "1.5", "2.0")
    assert [(r["env_id"][13:-3], r["value"]) for r in table] == [
        ("DCM", "1.0"), ("DCM", "2.0"), ("Manual", "1.0"), ("Manual", "1.5"), ("Manual", "2.0")
    ]  # fmt: skip
    with pytest.raises(ValueError, match="different names"):
        sweep.merge([coarse, {**fine, "sweep": "latency"}])
    with pytest.raises(ValueError, match="different --kwargs"):
        sweep.merge([coarse, {**fine, "kwargs": {"duration": 90.0}}])
