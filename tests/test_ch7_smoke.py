"""Chapter 7's whole pipeline at the smoke budget (every job through the CLI, then the report),
and the checks of its task parameters, data split and verdicts."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tests.conftest import ROOT, harness_cmd, slack
from tests.figure_checks import assert_figure, assert_generated, report_rows  # noqa: E402
from tests.helpers import assert_rerun_skips_everything

IDS = ("Alg 7.1", "Sec 7.4 accuracy per parameter", "Sec 7.4 diversity", "Sec 7.4 verdict")
METHODS = ("lsb", "single", "single_big", "bagging", "dda")


def _data_dir() -> Path:
    d = os.environ.get("AZIZ_DATA_DIR", "").strip()
    d = Path(d) if d else ROOT.parent / "shared" / "data"
    if not (d / "cifar10-jpeg.tar.gz").exists() and not any(d.glob("cifar-10-batches-py*")):
        pytest.skip(f"CIFAR-10 not found in {d}: set AZIZ_DATA_DIR to the folder holding cifar10-jpeg.tar.gz")
    return d


@pytest.mark.slow
def test_reproduce_ch7_smoke(tmp_path):
    data = _data_dir()
    env = {**os.environ, "AZIZ_DATA_DIR": str(data), "OMP_NUM_THREADS": "1"}
    p = subprocess.run(harness_cmd("run", "ch7", "--profile", "smoke", "--results", str(tmp_path), "--no-progress",
                                   "--no-report"), capture_output=True, text=True, cwd=ROOT, timeout=slack(300), env=env)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "failed 0" in p.stdout

    from harness.config import jobs_for
    from harness.records import Record

    _, jobs = jobs_for("ch7", "smoke")
    assert {j.config["params"]["method"] for j in jobs} == set(METHODS)
    for job in jobs:
        rec = Record(job.record_dir(tmp_path))
        assert rec.state() == "complete", job.name
        summ = rec.summary()
        m = summ["metrics"]
        assert summ["status"] == "done" and m["n_train"] > 0 and m["n_val"] > 0 and m["n_test"] > 0, job.name
        for key in ("train_accuracy", "val_accuracy", "test_accuracy"):
            assert 0 <= m[key] <= 100, (job.name, key)
        assert m["n_parameters"] > 0 and m["fit_wall_time_s"] > 0 and m["data_source"], job.name
        rows = pd.read_csv(rec.curve_path)
        assert len(rows) >= 1, job.name
        assert rows["n_learners"].is_monotonic_increasing and rows["n_parameters"].is_monotonic_increasing, job.name
        if m["method"] == "lsb":
            params = job.config["params"]
            # one row per ensemble size, from the p initial learners to at most max_learners
            assert rows["n_learners"].iloc[0] == params["p"] and rows["n_learners"].iloc[-1] <= params["max_learners"]
            assert m["n_learners"] in set(rows["n_learners"]), job.name
            diverse = rows[rows["added"] == "diverse"]
            assert diverse["distance_to_mean"].notna().all(), job.name
        if m["method"] == "single_big":
            assert m["n_parameters"] > m["base_learner_parameters"], job.name

    p = subprocess.run(harness_cmd("report", "ch7", "--profile", "smoke", "--results", str(tmp_path)),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(300), env=env)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    out = tmp_path / "smoke" / "ch7"
    report = (out / "REPORT.md").read_text()
    assert "SMOKE budget" in report
    assert_generated(report, IDS)
    rows = report_rows(report)
    for fid in ("Sec 7.4 diversity", "Sec 7.4 verdict"):
        assert "not testable at this budget" in " | ".join(rows[fid]), rows[fid]
    assert "JPEG copy" in report and "Reduced data" in report
    for stem in ("fig_7_accuracy_per_learner", "fig_7_accuracy_vs_parameters", "fig_7_diversity"):
        assert_figure(out, stem, report)
    for stem in ("tab_7_models", "tab_7_per_learner", "tab_7_verdict"):
        assert (out / "tables" / f"{stem}.csv").exists(), stem
    models = pd.read_csv(out / "tables" / "tab_7_models.csv")
    assert set(models["algorithm"]) == {"lsb", "lsb_nodiv", "single", "single_big", "bagging", "dda"}

    # the rerun skips every complete record
    assert_rerun_skips_everything("ch7", tmp_path, env)
    summ = json.loads(next((out / "binary").glob("dda__*/summary.json")).read_text())
    assert summ["metrics"]["method"] == "dda"


@pytest.mark.parametrize("profile", ["smoke", "quick", "full"])
def test_ch7_config_builds_every_job(profile):
    """Every job of every profile has parameters the task accepts, and DDA runs on binary data only."""
    from harness.config import jobs_for
    from reproductions.ch7.task import LSBJobParams

    _, jobs = jobs_for("ch7", profile)
    assert jobs
    for job in jobs:
        p = LSBJobParams(**job.config["params"])
        assert p.method in METHODS
        if p.method == "dda":
            assert len(job.config["dataset"].get("classes") or []) == 2, job.name
    deltas = {LSBJobParams(**j.config["params"]).delta for j in jobs if j.algorithm in ("lsb", "lsb_nodiv")}
    assert 0.0 in deltas and any(d > 0 for d in deltas)


@pytest.mark.parametrize("bad, word", [({"method": "svm"}, "'svm'"), ({"delta": -1.0}, "-1.0"),
                                       ({"n_train": 0}, "n_train"),
                                       ({"p": 5, "max_learners": 4}, "max_learners"),
                                       ({"learner": {"epoch": 3}}, "epoch"), ({"learner": {"delta": 1.0}}, "delta"),
                                       ({"method": "dda", "dda": {"nu": 1.5}}, "1.5"),
                                       ({"method": "dda", "dda": {"nus": 0.2}}, "nus"),
                                       ({"n_learners": 0}, "n_learners")])
def test_ch7_params_reject_bad_values(bad, word):
    from reproductions.ch7.task import LSBJobParams

    with pytest.raises(ValueError, match=word):
        LSBJobParams(**bad)


class _Ctx:
    def __init__(self, params, dataset, seed=0):
        self.params_obj, self.dataset, self.seed, self.data_dir, self.rows = params, dataset, seed, None, []

    def log_row(self, row):
        self.rows.append(row)

    def progress(self, done, total):
        pass


def test_ch7_problem_split_is_disjoint_stratified_and_seeded():
    from reproductions.ch7.task import load_problem

    spec = {"dataset": "digits", "n_train": 300, "n_val": 100, "n_test": 150}
    a, info = load_problem(spec, seed=3)
    b, _ = load_problem(spec, seed=3)
    c, _ = load_problem(spec, seed=4)
    assert (len(a.y_train), len(a.y_val), len(a.y_test)) == (300, 100, 150) and a.n_classes == 10
    np.testing.assert_array_equal(a.x_train, b.x_train)
    assert not np.array_equal(a.x_train, c.x_train)
    # validation images are not training images (rows of the same split)
    tr = {x.tobytes() for x in a.x_train}
    assert sum(x.tobytes() in tr for x in a.x_val) <= 2  # digits has a few duplicate images
    assert np.bincount(a.y_train).min() >= 300 // 10 - 2  # class shares kept
    pair, info = load_problem({"dataset": "digits", "classes": [4, 9], "n_train": 100, "n_val": 40, "n_test": 40})
    assert pair.n_classes == 2 and set(np.unique(pair.y_train)) == {0, 1} and len(info["classes"]) == 2
    with pytest.raises(ValueError, match="n_train"):
        load_problem({"dataset": "digits", "n_train": 10**6, "n_val": 100, "n_test": 10})


def test_ch7_stand_in_takes_what_it_has():
    from reproductions.ch7.task import load_problem

    spec = {"candidates": [{"dataset": "mnist"}, {"dataset": "digits"}], "n_train": 55000, "n_val": 5000,
            "n_test": 10000}
    prob, info = load_problem(spec)
    if not info["stand_in"]:
        pytest.skip("MNIST is present here: no stand-in to check")
    assert info["dataset"] == "digits" and info["tried"] and info["tried"][0].startswith("mnist")
    assert 0 < info["n_val"] < info["n_train"] and info["n_test"] > 0
    assert (len(prob.y_train), len(prob.y_val), len(prob.y_test)) == (info["n_train"], info["n_val"], info["n_test"])


def test_ch7_dda_refuses_a_multiclass_problem():
    from reproductions.ch7.task import LSBJobParams, run

    p = LSBJobParams(method="dda", dda={"refinement_iters": 1})
    with pytest.raises(ValueError, match="binary"):
        run(_Ctx(p, {"dataset": "digits", "n_train": 100, "n_val": 50, "n_test": 50}))


def test_ch7_single_big_matches_the_ensemble_parameter_count():
    from reproductions.ch7.task import LSBJobParams, ensemble_parameters, learner_parameters, match_learner_parameters

    cfg = LSBJobParams(learner={"conv_layers": [8, 8], "latent_dim": 8}, max_learners=6).lsb_config(0)
    target = ensemble_parameters(cfg, (1, 8, 8), 10, 6)
    big, factor = match_learner_parameters(cfg, (1, 8, 8), 10, target)
    assert factor > 1
    assert abs(learner_parameters(big, (1, 8, 8), 10) - target) / target < 0.05


def test_ch7_lsb_rows_match_the_model():
    """The task's rows are Algorithm 7.1's history, with a test accuracy the final model reproduces."""
    from reproductions.ch7.task import LSBJobParams, run

    p = LSBJobParams(method="lsb", delta=1e-3, p=2, max_learners=3, n_train=240, n_val=80, n_test=80,
               learner={"conv_layers": [4], "latent_dim": 4, "epochs": 2, "combiner_epochs": 2})
    ctx = _Ctx(p, {"dataset": "digits"})
    m = run(ctx)
    assert [r["n_learners"] for r in ctx.rows] == [2, 3][: len(ctx.rows)]
    chosen = next(r for r in ctx.rows if r["n_learners"] == m["n_learners"])
    assert m["test_accuracy"] == chosen["test_accuracy"] and m["n_parameters"] == chosen["n_parameters"]
    assert ctx.rows[0]["added"] == "initial" and all(r["added"] == "diverse" for r in ctx.rows[1:])


def test_ch7_verdicts_follow_the_records():
    """The verdicts change with the numbers (none is fixed), and say so at the smoke budget."""
    from reproductions.ch7 import verdicts

    def runs(acc: dict):
        rows = []
        for algo, per_seed in acc.items():
            for seed, a in enumerate(per_seed):
                rows.append({"algorithm": algo, "env": "e", "seed": seed, "test_accuracy": a,
                             "n_parameters": 8 if algo in ("lsb", "lsb_nodiv", "single_big", "bagging") else 1,
                             "fit_wall_time_s": 4.0 if algo != "single" else 1.0})
        return pd.DataFrame(rows)

    # per-seed differences vary a little (identical differences give no interval)
    slight = runs({"lsb": [51, 52.5, 53.2], "lsb_nodiv": [50, 51, 51.5], "single": [50, 51, 52],
                   "single_big": [55, 56.4, 57], "bagging": [54, 54.3, 54.1]})
    q = "quick"
    assert verdicts.thesis_verdict(slight, profile=q)[0].label == "supported"
    assert verdicts.diversity_verdict(slight, profile=q).label == "supported"
    assert "at this budget" in verdicts.diversity_verdict(slight, profile=q).cell()
    strong = runs({"lsb": [60, 61.4, 62.1], "lsb_nodiv": [63, 64.5, 65.2], "single": [50, 51, 52],
                   "single_big": [55, 56.4, 57], "bagging": [54, 54.3, 54.1]})
    assert verdicts.thesis_verdict(strong, profile=q)[0].label == "mixed"  # a reduction, and worth its cost
    assert verdicts.diversity_verdict(strong, profile=q).label == "contradicted"
    none = runs({"lsb": [49, 50.4, 51.1], "lsb_nodiv": [49, 50, 51], "single": [50, 51, 52],
                 "single_big": [55, 56.4, 57], "bagging": [54, 54.3, 54.1]})
    assert verdicts.thesis_verdict(none, profile=q)[0].label == "mixed"  # no reduction at all
    few = slight[slight["seed"] < 2]
    assert verdicts.thesis_verdict(few, profile=q)[0].label == "not resolved"
    assert verdicts.thesis_verdict(slight, profile="smoke")[0].label == "not testable at this budget"
    assert verdicts.thesis_verdict(slight[slight["algorithm"] != "bagging"], profile=q)[0].label == \
        "not testable at this budget"
    table = verdicts.thesis_verdict(slight, profile=q)[1]
    assert table["parameter_ratio_lsb_to_single"].iloc[0] == 8 and table["time_ratio_lsb_to_single"].iloc[0] == 4
