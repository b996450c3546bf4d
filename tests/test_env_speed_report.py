"""The chapter 4 report's "Env speed" section, drawn from a bench_panda record."""

import json
from pathlib import Path

import pytest

from harness import plotting
from harness.report import ReportContext
from reproductions.ch4 import env_speed


def _record(same: float, goal_met: bool) -> dict:
    part = lambda physics, other: {env_speed.PHYSICS: physics, "other Python (observation)": other}  # noqa: E731
    return {
        "date": "2026-12-22", "commit": "abc", "host": {"cpu_model": "Test CPU", "cpu_mhz": 2000.0, "logical_cpus": 2},
        "load_average": 0.1, "episodes": 4, "joint_steps": 100, "rounds": 1,
        "rates": {"IK env, current": 10.0 * same, "IK env, reference": 10.0, "joint env, reference": 500.0,
                  "joint env, current": 550.0},
        "ratio": {"IK env, current": same, "IK env, reference": 1.0, "joint env, reference": 1.0, "joint env, current": 1.1},
        "unit": {"IK env, current": "moves/s", "IK env, reference": "moves/s"},
        "end_difference": {"IK env, current": {"max_joint_rad": 0.0, "max_tcp_m": 0.0}},
        "goal": {"goal_ratio": 3.0, "same_physics_ratio": same, "met": goal_met},
        "breakdown": {
            "IK env, current, random moves": {"steps": 4, "seconds_per_step": 0.1, "parts_s": part(0.08, 0.02),
                                              "physics_steps_per_step": {"drive to the IK iterates": 900, "settle": 100}},
            "joint env, current": {"steps": 20, "seconds_per_step": 0.002, "parts_s": part(0.001, 0.001),
                                   "physics_steps_per_step": {}},
        },
    }


def _ctx(tmp_path: Path) -> ReportContext:
    plotting.style()
    return ReportContext("ch4", "medium", tmp_path, {}, {}, tmp_path)


def test_ceiling_is_total_over_physics():
    assert env_speed.ceiling({env_speed.PHYSICS: 0.08, "x": 0.02}, 0.1) == pytest.approx(1.25)
    assert env_speed.ceiling({"x": 0.02}, 0.1) is None


def test_section_from_a_record(tmp_path):
    (tmp_path / env_speed.RECORD).write_text(json.dumps(_record(1.1, False)))
    a = env_speed.build(_ctx(tmp_path))
    assert a.status == "generated"
    assert "not met" in a.verdict and "×1.10" in a.verdict
    assert "Test CPU at 2000 MHz" in a.markdown
    # the reference comes first in the rate table, whatever the JSON's key order
    rows = [line for line in a.markdown.splitlines() if line.startswith("| IK env")]
    assert rows[0].startswith("| IK env, reference") and rows[1].startswith("| IK env, current")
    assert "×1.25 faster than today's (×1.38 the reference's)" in a.markdown  # 0.1 / 0.08, times 1.1
    assert "1000: drive to the IK iterates 90 %, settle 10 %" in a.markdown
    assert (tmp_path / "figures" / "env_speed.png").exists()
    (tmp_path / env_speed.RECORD).write_text(json.dumps(_record(3.2, True)))
    assert "met at the same physics (×3.20)" in env_speed.build(_ctx(tmp_path)).verdict


def test_no_record_and_a_bad_record(tmp_path):
    a = env_speed.build(_ctx(tmp_path))
    assert a.status == "not run" and "bench/bench_panda.py --record results/medium/ch4/env_speed.json" in a.markdown
    (tmp_path / env_speed.RECORD).write_text("{not json")
    with pytest.raises(ValueError, match="env_speed.json: not valid JSON"):
        env_speed.build(_ctx(tmp_path))
    (tmp_path / env_speed.RECORD).write_text(json.dumps({"rates": {}}))
    with pytest.raises(ValueError, match="lacks ratio, breakdown, goal"):
        env_speed.build(_ctx(tmp_path))


def test_another_profiles_record_is_used_and_named(tmp_path):
    (tmp_path / "medium" / "ch4").mkdir(parents=True)
    (tmp_path / "medium" / "ch4" / env_speed.RECORD).write_text(json.dumps(_record(1.1, False)))
    plotting.style()
    quick = ReportContext("ch4", "quick", tmp_path, {}, {}, tmp_path / "quick" / "ch4")
    a = env_speed.build(quick)
    assert a.status == "generated" and "From `../../medium/ch4/env_speed.json`" in a.markdown
