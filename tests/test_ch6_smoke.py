"""Chapter 6's whole pipeline at the smoke budget: every job through the CLI, then the report."""

import json
import os
import subprocess
from pathlib import Path

import pytest

from tests.conftest import ROOT, harness_cmd, slack
from tests.figure_checks import assert_figure, assert_generated
from tests.helpers import assert_rerun_skips_everything

pytestmark = pytest.mark.slow

IDS = ("Tab 6.1", "Tab 6.2", "Tab 6.3", "Tab 6.4", "Tab 6.5", "Tab 6.6", "Tab 6.7", "Tab 6.8", "Tab 6.9", "Tab 6.10",
       "Fig 6.1", "Fig 6.2", "Fig 6.3", "Fig 6.4")


def _data_dir() -> Path:
    d = os.environ.get("AZIZ_DATA_DIR", "").strip()
    d = Path(d) if d else ROOT.parent / "shared" / "data"
    if not (d / "cifar10-jpeg.tar.gz").exists() and not any(d.glob("cifar-10-batches-py*")):
        pytest.skip(f"CIFAR-10 not found in {d}: set AZIZ_DATA_DIR to the folder holding cifar10-jpeg.tar.gz")
    return d


def test_reproduce_ch6_smoke(tmp_path):
    data = _data_dir()
    env = {**os.environ, "AZIZ_DATA_DIR": str(data), "OMP_NUM_THREADS": "1"}
    p = subprocess.run(harness_cmd("run", "ch6", "--profile", "smoke", "--results", str(tmp_path), "--no-progress",
                                   "--no-report"), capture_output=True, text=True, cwd=ROOT, timeout=slack(600), env=env)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "failed 0" in p.stdout

    # every job of the profile left a complete record with the metrics the report reads
    from harness.config import jobs_for
    from harness.records import Record

    _, jobs = jobs_for("ch6", "smoke")
    assert len(jobs) >= 20
    for job in jobs:
        rec = Record(job.record_dir(tmp_path))
        assert rec.state() == "complete", job.name
        summ = rec.summary()
        m = summ["metrics"]
        assert summ["status"] == "done" and m["n_train"] > 0 and m["n_val"] > 0, job.name
        assert 0 <= m["misclassified_val"] <= m["n_val"], job.name
        assert m["data_source"], job.name
        rows = rec.curve_path.read_text().splitlines()
        assert len(rows) >= 2, job.name  # header + at least one iteration
        if job.config["params"].get("method") == "dda":
            alpha = m["alpha"]
            assert len(alpha) == m["n_learners"] and abs(sum(alpha) - 1) < 1e-6, job.name

    p = subprocess.run(harness_cmd("report", "ch6", "--profile", "smoke", "--results", str(tmp_path)),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(300), env=env)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    out = tmp_path / "smoke" / "ch6"
    report = (out / "REPORT.md").read_text()
    assert "SMOKE budget" in report
    assert_generated(report, IDS)
    assert "JPEG copy" in report  # the data copy is named
    assert "Reduced data" in report
    assert "The same DDA NL runs at another data size" in report and "480/240 images" in report
    for stem in ("fig_6_1", "fig_6_2", "fig_6_3", "fig_6_4", "tab_6_5_nu"):
        assert_figure(out, stem, report)
    for stem in ("tab_6_1", "tab_6_2", "tab_6_3", "tab_6_4", "tab_6_5", "tab_6_6", "tab_6_7"):
        assert (out / "tables" / f"{stem}.csv").exists(), stem

    # the rerun skips every complete record
    assert_rerun_skips_everything("ch6", tmp_path, env)
    summ = json.loads(next((out / "nu").glob("*/summary.json")).read_text())
    assert summ["metrics"]["method"] == "dda"


@pytest.mark.parametrize("profile", ["smoke", "quick", "full"])
def test_ch6_config_builds_every_job(profile):
    """Every job of every profile has parameters the task accepts (checked before any training)."""
    from harness.config import jobs_for
    from reproductions.ch6.task import DDAJobParams

    _, jobs = jobs_for("ch6", profile)
    assert jobs
    for job in jobs:
        p = DDAJobParams(**job.config["params"])
        assert p.method in ("dda", "lpboost", "bagging", "big_cnn", "single")
        assert job.config["dataset"], job.name
        # every learner of the chapter starts as the thesis's Keras code did; DDA and LPBoost keep
        # degenerate learners out of the master except in the diagnosis arms that show what they do
        assert p.weight_init == "keras", job.name
        if p.method in ("dda", "lpboost"):
            assert (p.degenerate_action == "off") == job.algorithm.endswith("_off"), job.name


@pytest.mark.parametrize("bad, word", [({"variant": "XL"}, "'XL'"), ({"nu": 1.5}, "1.5"), ({"n_train": 0}, "n_train"),
                                       ({"solver": "gurobi"}, "'gurobi'"), ({"refinement": {"epoch": 3}}, "epoch"),
                                       ({"generation_stop": "never"}, "'never'"), ({"method": "svm"}, "'svm'")])
def test_ch6_params_reject_bad_values(bad, word):
    from reproductions.ch6.task import DDAJobParams

    with pytest.raises(ValueError, match=word):
        DDAJobParams(**bad)
