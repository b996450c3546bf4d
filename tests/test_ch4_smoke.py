"""Chapter 4: the verdict rules on synthetic curves (fast), and the whole pipeline at the smoke budget (slow)."""

import math
import subprocess

import pandas as pd
import pytest

from reproductions.ch4 import common as C  # noqa: E402
from tests.conftest import ROOT, harness_cmd, slack
from tests.figure_checks import assert_figure, assert_generated  # noqa: E402

IDS = ("Fig 2.1", "Fig 4.1", "Fig 4.2", "Fig 4.3", "Fig 4.4", "Terminations", "Smoothness", "Narrowness")


def _run(experiment, seed, points, **const):
    """Curve rows of one run: points = [(step, hours, {metric: value})]."""
    rows = []
    for step, hours, vals in points:
        rows.append({"experiment": experiment, "seed": seed, "step": step, "wall_time_s": hours * 3600.0,
                     "state": "complete", **const, **vals})
    return rows


def _curves(rows):
    return C.prepare_curves(pd.DataFrame(rows))


def _wallclock_case(ik_success, joint_success, joint_late_success=None, seeds=(0, 1, 2)):
    """RL-IK runs last 1 h, joint runs 2 h; joint_late_success is the joint success after 1 h. A nonzero
    success rate falls by 0.05 a seed (identical runs would give no interval)."""
    rows = []
    for s in seeds:
        ik, joint = (x - 0.05 * s if x else 0.0 for x in (ik_success, joint_success))
        rows += _run("ppo_ik", s, [(k * 100, k * 0.1, {"eval_is_success": ik, "eval_return_mean": 5.0 + s * 0.1})
                                   for k in range(1, 11)])
        pts = [(k * 10_000, k * 0.1, {"eval_is_success": joint, "eval_return_mean": 1.0 + s * 0.1}) for k in range(1, 11)]
        pts += [(k * 10_000, k * 0.1, {"eval_is_success": joint_late_success if joint_late_success is not None else joint_success,
                                       "eval_return_mean": 9.0}) for k in range(11, 21)]
        rows += _run("ppo_joint", s, pts)
    return _curves(rows)


Q = {"profile": "quick"}


def test_wallclock_verdicts_read_the_common_horizon():
    # Joint control only catches up after the RL-IK runs have ended: at the common horizon (1 h) RL-IK leads.
    cur = _wallclock_case(ik_success=0.8, joint_success=0.0, joint_late_success=1.0)
    cmp = C.compare_wallclock(cur, "ppo_joint", "ppo_ik", ("PPO", "PPO-IK"))
    assert cmp["T_hours"] == pytest.approx(1.0)
    assert cmp["eval_return_mean"]["joint"][0] == pytest.approx(1.0)  # the late 9.0 is past T
    solves, higher = C.verdict_faster(cmp, **Q)
    assert solves.label == "supported" and higher.label == "supported"
    assert solves.effects[0].estimate == pytest.approx(0.75) and "at this budget" in solves.cell()
    # the reverse: joint control solves the task by T, RL-IK does not
    cur = _wallclock_case(ik_success=0.0, joint_success=0.9)
    solves, _ = C.verdict_faster(C.compare_wallclock(cur, "ppo_joint", "ppo_ik", ("PPO", "PPO-IK")), **Q)
    assert solves.label == "contradicted"
    # nobody solves anything: the task-solving claims cannot be judged, "sooner" nor "neither solves" (the
    # reach rule), unless a positive control (Fig 4.3's PPO-IK) reaches it
    cur = _wallclock_case(ik_success=0.0, joint_success=0.0)
    cmp = C.compare_wallclock(cur, "ppo_joint", "ppo_ik", ("TD3", "TD3-IK"))
    assert C.verdict_faster(cmp, **Q)[0].label == "not testable at this budget"
    neither, higher = C.verdict_td3(cmp, **Q)
    assert neither.label == "not testable at this budget" and higher.label == "supported"
    assert "does not reach yet" in neither.note
    neither, _ = C.verdict_td3(cmp, controls={"PPO-IK": {0: 0.9, 1: 0.6, 2: 0.7}}, **Q)
    assert neither.label == "not resolved" and "identical runs" in neither.cell()  # zeros give no interval
    low = _wallclock_case(ik_success=0.2, joint_success=0.1)
    neither, _ = C.verdict_td3(C.compare_wallclock(low, "ppo_joint", "ppo_ik", ("TD3", "TD3-IK")),
                               controls={"PPO-IK": {0: 0.9, 1: 0.6, 2: 0.7}}, **Q)
    assert neither.label == "supported"
    # one seed each: nothing is decided
    cur = _wallclock_case(ik_success=0.8, joint_success=0.0, seeds=(0,))
    cmp = C.compare_wallclock(cur, "ppo_joint", "ppo_ik", ("PPO", "PPO-IK"))
    assert [v.label for v in C.verdict_faster(cmp, **Q)] == ["not resolved", "not resolved"]


def test_overlapping_seeds_are_not_resolved():
    rows = []
    for s, (ri, rj) in enumerate([(5.0, 1.0), (0.5, 2.0), (3.0, 2.5)]):
        rows += _run("ppo_ik", s, [(100, 0.5, {"eval_is_success": 0.0, "eval_return_mean": ri})])
        rows += _run("ppo_joint", s, [(10_000, 0.5, {"eval_is_success": 0.0, "eval_return_mean": rj})])
    cmp = C.compare_wallclock(_curves(rows), "ppo_joint", "ppo_ik", ("PPO", "PPO-IK"))
    assert C.verdict_faster(cmp, **Q)[1].label == "not resolved"


def _termination_case(naive_final, shaped_final, naive_with, seeds=(0, 1, 2)):
    rows = []
    start = {"eval_termination=move_limit": 1.0, "eval_collision_with=None": 1.0, "eval_return_mean": -38.0, "eval_ep_len_mean": 8.0}
    for s in seeds:
        jitter = 0.02 * s
        end = {"eval_termination=collision": naive_final - jitter, "eval_termination=move_limit": 1.0 - naive_final + jitter,
               "eval_return_mean": -12.0, "eval_ep_len_mean": 1.5, "eval_collision_with=None": 1.0 - naive_final + jitter}
        end.update({f"eval_collision_with={k}": (v + (jitter if k == "wall" else -jitter)) * naive_final
                    for k, v in naive_with.items()})
        rows += _run("reward_naive", s, [(k * 100, k * 0.01, start if k <= 3 else end) for k in range(1, 11)])
        shaped = {"eval_termination=collision": shaped_final + jitter, "eval_termination=move_limit": 1.0 - shaped_final - jitter,
                  "eval_return_mean": 1.0, "eval_ep_len_mean": 7.0}
        rows += _run("ppo_ik", s, [(k * 100, k * 0.01, shaped) for k in range(1, 11)])
    return _curves(rows)


def test_termination_verdicts():
    cur = _termination_case(0.9, 0.1, {"wall": 0.8, "table": 0.2})
    suicide, wall = C.verdict_terminations(cur, **Q)
    assert suicide.label == "supported", suicide.cell()
    assert wall.label == "supported" and wall.effects[0].estimate == pytest.approx(0.32, abs=0.03)
    # the naive agent crashes, but into the table
    _, wall = C.verdict_terminations(_termination_case(0.9, 0.1, {"wall": 0.1, "table": 0.9}), **Q)
    assert wall.label == "contradicted"
    # the naive agent crashes less often than the shaped one at the end: contradicted
    suicide, _ = C.verdict_terminations(_termination_case(0.1, 0.2, {"wall": 1.0}), **Q)
    assert suicide.label == "contradicted"
    # a missing cause column means that cause did not occur (0), not an unknown value
    assert cur["early_end_rate"].notna().all()


def test_smoothness_readings_that_disagree_are_mixed():
    def case(jerk20_ik):
        rows = []
        for s in range(3):
            rows += _run("ppo_ik", s, [(100, 0.1, {"eval_joint_log_dimensionless_jerk": 8.0 + 0.1 * s,
                                                   "eval_joint_log_dimensionless_jerk_20hz": jerk20_ik + 0.1 * s})])
            rows += _run("ppo_joint", s, [(10_000, 0.1, {"eval_joint_log_dimensionless_jerk": 11.0 + 0.1 * s,
                                                         "eval_joint_log_dimensionless_jerk_20hz": 5.0 + 0.1 * s})])
        return C.verdict_smoothness(_curves(rows), "ppo_joint", "ppo_ik", ("PPO", "PPO-IK"), **Q)
    assert case(jerk20_ik=3.0).label == "supported"
    assert case(jerk20_ik=6.0).label == "mixed"  # smoother at 240 Hz, rougher at 20 Hz


def test_values_at_averages_the_last_window_before_the_horizon():
    cur = _curves(_run("x", 0, [(k, k * 0.1, {"m": float(k)}) for k in range(1, 11)]))
    assert C.values_at(cur, "x", "m", hours=0.5)[0] == pytest.approx((3 + 4 + 5) / 3)
    assert C.values_at(cur, "x", "m")[0] == pytest.approx(9.0)
    assert C.values_at(cur, "x", "m", hours=0.05) == {}
    assert math.isnan(C.mean({}))


def test_first_solved_hours_is_the_first_evaluation_at_half_success_or_none():
    rows = _run("ppo_ik", 0, [(100, 0.1, {"eval_is_success": 0.2}), (200, 0.2, {"eval_is_success": 0.5}),
                              (300, 0.3, {"eval_is_success": 0.1}), (400, 0.4, {"eval_is_success": 0.9})])
    rows += _run("ppo_ik", 1, [(100, 0.15, {"eval_is_success": 0.0}), (200, 0.25, {"eval_is_success": 0.4})])
    got = C.first_solved_hours(_curves(rows), "ppo_ik")
    assert got[0] == (pytest.approx(0.2), pytest.approx(0.4))
    assert got[1] == (None, pytest.approx(0.25))


def test_machines_of_counts_each_arms_complete_runs_per_machine():
    recs = pd.DataFrame({"experiment": ["ppo_ik"] * 4 + ["ppo_joint"],
                         "state": ["complete", "complete", "complete", "running", "complete"],
                         "machine": ["EPYC at 2596 MHz", "EPYC at 1996 MHz", "EPYC at 2596 MHz", "EPYC at 1996 MHz", None]})
    assert C.machines_of(recs, "ppo_ik") == "EPYC at 2596 MHz (2), EPYC at 1996 MHz (1)"
    assert C.machines_of(recs, "ppo_joint") == "not recorded"
    assert C.machines_of(recs.drop(columns="machine"), "ppo_ik") == "not recorded"
    assert C.machines_of(recs.assign(machine=["a", None, "a", "b", "c"]), "ppo_ik") == "a (2), not recorded (1)"
    assert C.machines_of(recs, "td3_joint") == "no complete runs"  # an arm without runs is not "not recorded"
    assert C.machines_of(recs.assign(state="running"), "ppo_joint") == "no complete runs"
    assert C.machines_of(recs.iloc[0:0], "ppo_ik") == "no complete runs"


def test_the_figure_band_is_the_95_percent_t_interval_over_seeds():
    from reproductions.ch4.fig_4_3_4_4 import mean_on_grid

    rows = []
    for seed, v in enumerate((1.0, 2.0, 3.0)):  # constant curves: mean 2, sample std 1 at every point
        rows += _run("ppo_ik", seed, [(k * 100, k * 0.1, {"eval_return_mean": v}) for k in range(1, 5)])
    grid, m, half, n = mean_on_grid(_curves(rows), "ppo_ik", "hours", "eval_return_mean")
    assert n == 3 and m == pytest.approx([2.0] * len(grid))
    assert half == pytest.approx([4.302652729749464 / math.sqrt(3)] * len(grid))  # t(0.975, 2) * 1 / sqrt(3)
    _, _, half_one, _ = mean_on_grid(_curves(rows[:4]), "ppo_ik", "hours", "eval_return_mean")
    assert list(half_one) == [0.0] * len(half_one)


def test_budget_of_names_steps_seeds_and_time():
    recs = pd.DataFrame([
        {"experiment": "ppo_joint", "state": "complete", "total_timesteps": 200_000, "seed": s, "wall_time_s": 720.0} for s in (0, 1)
    ] + [{"experiment": "ppo_ik", "state": "complete", "total_timesteps": 5120, "seed": s, "wall_time_s": 780.0} for s in (0, 1)]
      + [{"experiment": "ppo_ik", "state": "failed", "total_timesteps": 5120, "seed": 2, "wall_time_s": 5.0}])
    text = C.budget_of(recs, ["ppo_joint", "ppo_ik"])
    assert text == "ppo_joint 200k steps, ppo_ik 5120 steps; 2 seed(s); 0.21 h per run"
    short = recs.assign(wall_time_s=30.0)
    assert C.budget_of(short, ["ppo_ik"]).endswith("0.5 min per run")
    assert C.budget_of(recs.iloc[0:0], ["ppo_ik"]) == "—"
    assert max(len(line) for line in C.budget_label("quick", text, 30).splitlines()) <= 30


def test_profiles_are_sized_and_estimated():
    from harness.config import load_chapter, resolve_jobs
    from reproductions.ch4 import throughput, why_no_learning

    cfg = load_chapter("ch4")
    for name, exp in cfg["experiments"].items():
        if name in ("why_false_grip", "why_one_hour"):  # a claim arm's first run (seed 0), kept as H9's or H10's
            # evidence when the arm moved
            assert set(exp["profiles"]) == {"smoke", "medium"}
            assert [j.seed for j in resolve_jobs(cfg, name, "medium")] == [0]
            continue
        if name in why_no_learning.EXPERIMENTS:  # issue 37's root-cause runs: smoke and medium, seeds 200 and up
            assert set(exp["profiles"]) == {"smoke", "medium"}, name
            assert min(j.seed for j in resolve_jobs(cfg, name, "medium")) >= 200, name
            continue
        if name in {e for pair in C.STAGED_PAIRS.values() for e in pair}:  # the staged reading's claim arms: the
            assert set(exp["profiles"]) == {"smoke", "medium"}, name  # claim profile, and smoke for the pipeline
            assert len(resolve_jobs(cfg, name, "medium")) >= 3, name
            continue
        if name.startswith("search_"):  # a search has smoke and medium profiles only (seed 100, never reported)
            assert set(exp["profiles"]) == {"smoke", "medium"}, name
            assert {j.seed for p in exp["profiles"] for j in resolve_jobs(cfg, name, p)} == {100}, name
            continue
        if exp.get("kind") == "task":  # the narrowness check: episodes, not steps
            assert len(resolve_jobs(cfg, name, "quick")) == len(exp["envs"]), name
            continue
        quick, full = (resolve_jobs(cfg, name, p)[0].config for p in ("quick", "full"))
        assert full["total_timesteps"] > quick["total_timesteps"], name
        # the first and the last WINDOW evaluations (terminations: what was learnt) must not overlap
        assert quick["total_timesteps"] // quick["eval_freq"] >= 2 * C.WINDOW, name
        assert len(resolve_jobs(cfg, name, "full")) >= len(resolve_jobs(cfg, name, "quick")) >= 3, name
    wall, cpu, per_job = throughput.estimate("quick", workers=2)
    assert len(per_job) == 15 + 2 and cpu >= wall  # the RL jobs and the two narrowness checks
    assert 1.0 <= wall / 3600.0 <= 2.5, f"quick profile estimated at {wall / 3600:.2f} h on 2 workers"
    # the variants compared at equal wall-clock time get about the same time per run
    secs = {label.split("/")[1].split()[0]: s for label, s in per_job if "narrowness" not in label}
    for joint, ik in (*C.FIGURE_PAIRS.values(), C.REWARD_PAIR):
        assert 0.7 <= secs[ik] / secs[joint] <= 1.4, (joint, ik, secs)


@pytest.mark.parametrize("argv, named", [
    (["measure", "nope"], "'nope'"),
    (["measure", "ppo_ik", "--seconds", "0"], "--seconds must be > 0, got 0.0"),
    (["measure", "ppo_ik", "--set", "[1]"], "'[1]'"),
    (["estimate", "--profile", "fast"], "'fast'"),
    (["estimate", "--workers", "0"], "got 0"),
])
def test_throughput_bad_input_is_one_line_naming_the_value(argv, named, capsys):
    from reproductions.ch4 import throughput

    assert throughput.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert named in err and len(err.splitlines()) == 1, err


@pytest.mark.slow
def test_reproduce_ch4_smoke(tmp_path):
    p = subprocess.run(harness_cmd("run", "ch4", "--profile", "smoke", "--results", str(tmp_path), "--no-progress"),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(600))
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "failed 0" in p.stdout
    out = tmp_path / "smoke" / "ch4"
    report = (out / "REPORT.md").read_text()
    assert "SMOKE budget" in report and "What is reduced or missing" in report
    assert_generated(report, IDS, accepted=("generated", "partial"))
    for stem in ("fig_2_1", "fig_4_1", "fig_4_2", "fig_4_3", "fig_4_4", "terminations", "smoothness", "narrowness"):
        assert_figure(out, stem, report)
    assert report.count("Machines of the complete runs") == 2  # Figs 4.3 and 4.4 say where each arm ran
    for table in ("terminations.csv", "smoothness.csv", "fig_4_3_at_T.csv", "fig_4_4_at_T.csv", "narrowness.csv"):
        assert (out / "tables" / table).exists(), table
    # the termination causes and smoothness reached the curves
    curve = next((out / "ppo_ik").glob("*/curve.csv")).read_text().splitlines()[0]
    assert "eval_termination=" in curve and "eval_joint_log_dimensionless_jerk" in curve and "eval_is_success" in curve
    # the rollout tool replays a record's best model: the same episode twice, each reward the sum of its terms
    from reproductions.ch4 import rollout

    record = next((out / "ppo_ik").glob("*/best_model.zip")).parent
    first, again = rollout.rollout(record, seed=3), rollout.rollout(record, seed=3)
    assert first == again and 1 <= len(first[0]) <= 8
    assert [s["termination"] is not None for s in first[0]] == [False] * (len(first[0]) - 1) + [True]
    for s in first[0]:
        assert s["reward"] == pytest.approx(sum(s["terms"].values()), abs=1e-9) and len(s["target_xyz"]) == 3
    assert "| action | target x, y, z |" in rollout.to_markdown(first)


def test_search_rows_are_one_per_setting_and_env(tmp_path):
    """A setting run on both readings of the start is two rows, each read from its own curve and ranked."""
    from harness.config import load_chapter
    from harness.report import ReportContext
    from reproductions.ch4 import search

    cfg = load_chapter("ch4")
    ctx = ReportContext("ch4", "medium", tmp_path, cfg, {}, tmp_path)
    fixed, rand = "PandaPickPlaceWallIK-shaped-fixed-v0", "PandaPickPlaceWallIK-shaped-v0"
    rows = []
    for env, success in ((fixed, 1.0), (rand, 0.0)):
        rows += _run("search_ppo_ik_long", 100, [(k * 3072, k * 0.05, {"eval_is_success": success if k > 2 else 0.0,
                                                                       "eval_cube_lifted": success if k == 4 else 0.0,
                                                                       "eval_termination=collision": 1.0 - success,
                                                                       "eval_return_mean": 10.0 * success})
                                                 for k in range(1, 6)], algorithm="ppo_ik_t25", env=env)
    got = search.trial_rows(ctx, _curves(rows), "search_ppo_ik_long")
    assert [(r["trial"], r["env"]) for r in got] == [("ppo_ik_t25", fixed), ("ppo_ik_t25", rand)]
    assert [r["success_last"] for r in got] == [1.0, 0.0]
    assert [(r["lifted_best"], r["lifted_last"], r["crash_last"]) for r in got] == [(1.0, 1 / 3, 0.0), (0.0, 0.0, 1.0)]
    assert got[0]["moves"] == 5 * 3072 and got[0]["learning_rate"] == cfg["algorithms"]["ppo_ik_t25"]["search"]["values"][
        "hyperparams.learning_rate"]


def test_search_effort_sums_each_search_over_its_experiments(tmp_path):
    """The effort table counts a search's complete trials over every experiment that ran its settings,
    adds their steps and hours, and leaves a running trial out."""
    from harness.config import load_chapter
    from harness.report import ReportContext
    from reproductions.ch4 import search

    cfg = load_chapter("ch4")
    ctx = ReportContext("ch4", "medium", tmp_path, cfg, {}, tmp_path)
    rows = []
    for exp, algo, env, lifted, state in (
            ("search_ppo_ik", "ppo_ik_t25", "PandaPickPlaceWallIK-shaped-v0", 0.0, "complete"),
            ("search_ppo_ik_long", "ppo_ik_t25", "PandaPickPlaceWallIK-shaped-fixed-v0", 0.5, "complete"),
            ("search_ppo_ik", "ppo_ik_t12", "PandaPickPlaceWallIK-shaped-v0", 1.0, "incomplete"),
            ("search_ppo_joint", "ppo_joint_t00", "PandaPickPlaceWall-shaped-fixed-overwall-v0", 0.2, "complete")):
        rows += _run(exp, 100, [(k * 1000, k * 0.1, {"eval_is_success": 0.0, "eval_cube_lifted": lifted,
                                                     "eval_return_mean": 1.0}) for k in range(1, 5)],
                     algorithm=algo, env=env, state=state)
    cur = _curves(rows)
    all_rows = [r for exp in ("search_ppo_ik", "search_ppo_ik_long", "search_ppo_joint") for r in search.trial_rows(ctx, cur, exp)]
    effort = {e["search"]: e for e in search.effort_rows(ctx, all_rows)}
    assert sorted(effort) == ["ppo_ik", "ppo_joint"]
    ik = effort["ppo_ik"]
    assert (ik["trials"], ik["settings"], ik["env_steps"], ik["ever_lifted"]) == (2, 1, 8000, 1)
    assert ik["hours"] == pytest.approx(0.8) and ik["experiments"] == "search_ppo_ik search_ppo_ik_long"
    assert ik["best_trial"] == "ppo_ik_t25" and ik["best_lifted_last"] == pytest.approx(0.5)
    assert effort["ppo_joint"]["trials"] == 1 and effort["ppo_joint"]["variant"] == cfg["searches"]["ppo_joint"]["description"]
    md = "\n".join(search._effort_markdown(list(effort.values())))
    assert "| `ppo_ik` |" in md and "| 2 | 1 | 8,000 | 0.8 |" in md


def test_search_why_counts_the_lifts_the_cheap_crashes_and_the_narrowness(tmp_path):
    from harness.config import load_chapter
    from harness.report import ReportContext
    from reproductions.ch4 import search

    cfg = load_chapter("ch4")
    ctx = ReportContext("ch4", "medium", tmp_path, cfg, {}, tmp_path)
    base = {"experiment": "e", "env": "PandaPickPlaceWallIK-shaped-fixed-overwall-v0", "state": "complete",
            "success_last": 0.0, "success_best": 0.0}
    rows = [{**base, "trial": "a", "lifted_best": 1.0, "crash_last": 1.0},   # lifts, crashes, crash cheap
            {**base, "trial": "b", "lifted_best": 1.0, "crash_last": 0.9},   # lifts, crashes, crash dear
            {**base, "trial": "c", "lifted_best": 0.5, "crash_last": 0.0},   # lifts, no crash
            {**base, "trial": "d", "lifted_best": 0.0, "crash_last": 1.0}]   # never lifts
    weights = {("e", "a", base["env"]): {"collision_early": 1.0, "grip_bonus": 3.0, "grasp_bonus": 7.0},
               ("e", "b", base["env"]): {"collision_early": 12.0, "grip_bonus": 0.0, "grasp_bonus": 2.0}}
    levels = pd.DataFrame([{"env": base["env"], "noise": s, "success_rate": p} for s, p in ((0.0, 1.0), (0.05, 0.6), (0.07, 0.3))])
    text = search._why_markdown(ctx, rows, levels, weights)[0]
    assert "0 of 4 ever succeed" in text and "3 of 4 lift the cube" in text and "2 of those 3 end" in text
    assert "for 1 of these 2 the crash costs less" in text and "from noise 0.07 (fixed start)" in text
    # a trial that solves the task: nothing to explain
    assert search._why_markdown(ctx, [{**rows[0], "success_last": 0.6}], levels, weights) == []


def test_wilson_interval_matches_scipy():
    from scipy.stats import binomtest

    from reproductions.ch4 import narrowness

    for k, n in ((0, 50), (1, 50), (25, 50), (49, 50), (50, 50), (3, 7)):
        ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert narrowness.wilson(k, n) == pytest.approx((ci.low, ci.high), abs=1e-9), (k, n)


def test_narrowness_levels_and_the_ik_searches_exploration(tmp_path):
    """The level table reads each env's rows, shares of terminations and intervals; the exploration bars
    are the RL-IK searches' ranges only (a joint-control action is another space)."""
    from harness.config import load_chapter
    from reproductions.ch4 import narrowness

    cfg = load_chapter("ch4")
    cur = pd.DataFrame([
        {"env": "A", "noise": 0.0, "episodes": 50, "success_rate": 1.0, "lift_rate": 1.0, "termination=success": 50},
        {"env": "A", "noise": 0.1, "episodes": 50, "success_rate": 0.1, "lift_rate": 0.2, "termination=success": 5,
         "termination=collision": 45}])
    levels = narrowness.level_rows(cur)
    assert list(levels["noise"]) == [0.0, 0.1]
    assert list(levels["termination=collision"]) == [0.0, 0.9] and list(levels["termination=success"]) == [1.0, 0.1]
    assert levels.loc[1, "success_lo"] < 0.1 < levels.loc[1, "success_hi"]
    scales = {(s["search"], s["what"]): (s["lo"], s["hi"]) for s in narrowness.exploration_scales(cfg)}
    assert set(scales) == {("ppo_ik", "initial policy std"), ("td3_ik", "action noise σ")}
    lo, hi = cfg["searches"]["ppo_ik"]["space"]["hyperparams.policy_kwargs.log_std_init"]["uniform"]
    assert scales[("ppo_ik", "initial policy std")] == pytest.approx((math.exp(lo), math.exp(hi)))
    # a trial's exploration read against the solution's success on the same start, interpolated between levels
    assert narrowness.success_at(levels, "A", 0.05) == pytest.approx(0.55)
    assert math.isnan(narrowness.success_at(levels, "A", 0.2)) and math.isnan(narrowness.success_at(levels, "B", 0.05))
    assert narrowness.exploration_of({"policy_kwargs.log_std_init": -1.0}) == ("initial policy std", pytest.approx(math.exp(-1.0)))
    assert narrowness.exploration_of({"action_noise.sigma": 0.1}) == ("action noise σ", 0.1)
    assert narrowness.exploration_of({"learning_rate": 1e-3}) is None
    fixed, rand = cfg["experiments"]["narrowness"]["envs"]
    assert narrowness.matching_env(cfg, "PandaPickPlaceWallIK-shaped-fixed-forfeit-v0") == fixed
    assert narrowness.matching_env(cfg, "PandaPickPlaceWallIK-shaped-v0") == rand
    assert C.is_ik_env(cfg, rand) and not C.is_ik_env(cfg, "PandaPickPlaceWall-shaped-v0")


def test_rollout_names_what_a_directory_lacks(tmp_path, capsys):
    from reproductions.ch4 import rollout

    assert rollout.main([str(tmp_path)]) == 2
    assert f"{tmp_path} is not a record directory: it has no job.json" in capsys.readouterr().err
    (tmp_path / "job.json").write_text('{"config": {"algo": "ppo"}}')
    assert rollout.main([str(tmp_path)]) == 2
    assert "has no best_model.zip" in capsys.readouterr().err
    assert rollout.main([str(tmp_path), "--checkpoint"]) == 2
    assert "has no checkpoint" in capsys.readouterr().err


def test_a_figure_without_records_says_how_many_runs_the_profile_defines(tmp_path):
    from harness.config import load_chapter
    from harness.report import ReportContext, load_reference
    from reproductions.ch4 import fig_4_3_4_4

    def ctx(profile):
        return ReportContext("ch4", profile, tmp_path, load_chapter("ch4"), load_reference("ch4"), tmp_path / profile / "ch4")

    medium = {a.id: a for a in fig_4_3_4_4.build(ctx("medium"))}
    assert medium["Fig 4.3"].status == "not run"
    assert "The profile defines 5 of `ppo_joint` and 5 of `ppo_ik`" in medium["Fig 4.3"].markdown
    assert "The profile defines 3 of `td3_joint` and 3 of `td3_ik`" in medium["Fig 4.4"].markdown
    assert "python -m harness status ch4 --profile medium" in medium["Fig 4.4"].markdown


def test_step_axis_labels_are_short_counts():
    from reproductions.ch4.fig_4_3_4_4 import _mantissa, short_count

    assert [short_count(v) for v in (500, 3000, 20000, 49152, 1e6, 1.5e6, 0, float("nan"))] == \
        ["500", "3k", "20k", "49.2k", "1M", "1.5M", "", ""]
    assert [_mantissa(v) for v in (2000, 19999.9, 5e4, 3e3, 1e5)] == [2, 2, 5, 3, 1]
