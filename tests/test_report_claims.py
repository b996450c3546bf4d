"""Each chapter's claims rebuilt from a few committed records copied aside: the claim is there, its
cell shows n, the effect and an interval, and the effect equals one computed here from the records'
own files (summary.json, curve.csv), without the chapter's code."""

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from harness.config import jobs_for, load_chapter
from harness.report import ReportContext, load_reference
from tests.conftest import ROOT

QUICK = ROOT / "results" / "quick"


def _copy(tmp: Path, chapter: str, experiment: str, prefixes: tuple[str, ...], seeds=(0, 1, 2)) -> Path:
    """Copy the records of ``prefixes`` (``algorithm__env``) and ``seeds``; where a rerun left records of
    an earlier config beside complete ones of the current config, the current config's."""
    current = {j.record_dir(ROOT / "results").name for j in jobs_for(f"{chapter}/{experiment}", "quick")[1]}
    for prefix in prefixes:
        for seed in seeds:
            found = [d for d in sorted((QUICK / chapter / experiment).glob(f"{prefix}__seed{seed}__*"))
                     if (d / "summary.json").exists()]
            if len(found) > 1:
                found = [d for d in found if d.name in current]
            (src,) = found
            shutil.copytree(src, tmp / "quick" / chapter / experiment / src.name)
    return tmp


def _ctx(tmp: Path, chapter: str) -> ReportContext:
    out = tmp / "quick" / chapter
    return ReportContext(chapter, "quick", tmp, load_chapter(chapter), load_reference(chapter), out)


def _metric(tmp, chapter, experiment, prefix, metric) -> dict[int, float]:
    out = {}
    for d in (tmp / "quick" / chapter / experiment).glob(f"{prefix}__seed*"):
        s = json.loads((d / "summary.json").read_text())
        out[s["seed"]] = float(s["metrics"][metric])
    return out


def _curve(d: Path, column: str) -> list[float]:
    with open(d / "curve.csv") as fh:
        return [float(r[column]) for r in csv.DictReader(fh) if r.get(column) not in (None, "")]


def _paired_mean(a: dict, b: dict) -> float:
    return float(np.mean([a[s] - b[s] for s in sorted(a)]))


def _claim(artefacts, text: str):
    claims = [v for a in (artefacts if isinstance(artefacts, list) else [artefacts]) for v in a.claims]
    hits = [v for v in claims if text in v.claim]
    assert len(hits) == 1, [v.claim for v in claims]
    return hits[0]


def _check_cell(v, n: str):
    cell = v.cell()
    assert "at this budget" in cell and "95 % CI [" in cell and f"(n = {n}" in cell, cell


@pytest.mark.skipif(not (QUICK / "ch3" / "matrix").exists(), reason="committed chapter 3 records")
def test_ch3_claims_from_records(tmp_path):
    from reproductions.ch3 import claims

    _copy(tmp_path, "ch3", "matrix", ("cdsac__Hopper-v4", "sac__Hopper-v4"))
    v = _claim(claims.build(_ctx(tmp_path, "ch3")), "Hopper")
    speed = {}
    for algo in ("cdsac", "sac"):
        for d in (tmp_path / "quick" / "ch3" / "matrix").glob(f"{algo}__Hopper-v4__seed*"):
            speed.setdefault(algo, {})[int(d.name.split("__seed")[1].split("__")[0])] = np.mean(_curve(d, "eval_return_mean"))
    assert v.effects[0].estimate == pytest.approx(_paired_mean(speed["cdsac"], speed["sac"]))
    _check_cell(v, "3/3 paired")
    assert v.quote.startswith("Although C-DSAC and SAC reach the same average rollout")


@pytest.mark.skipif(not (QUICK / "ch4" / "ppo_ik").exists(), reason="committed chapter 4 records")
def test_ch4_claims_from_records(tmp_path):
    from reproductions.ch4 import smoothness

    for exp in ("ppo_joint", "ppo_ik"):
        _copy(tmp_path, "ch4", exp, ("ppo__*",))
    v = _claim(smoothness.build(_ctx(tmp_path, "ch4")), "PPO-IK moves more smoothly")

    def last3(exp, column):
        out = []
        for d in (tmp_path / "quick" / "ch4" / exp).iterdir():
            out.append(np.mean(_curve(d, column)[-3:]))
        return np.mean(out)

    assert [e.name.split(", ")[-1] for e in v.effects] == ["240 Hz", "20 Hz"]
    for e, column in zip(v.effects, ("eval_joint_log_dimensionless_jerk", "eval_joint_log_dimensionless_jerk_20hz")):
        assert e.estimate == pytest.approx(last3("ppo_ik", column) - last3("ppo_joint", column))
    _check_cell(v, "3/3")


@pytest.mark.skipif(not (QUICK / "ch6" / "ll_nl").exists(), reason="committed chapter 6 records")
def test_ch6_claims_from_records(tmp_path):
    from reproductions.ch6 import tab_6_2_6_3_6_4

    _copy(tmp_path, "ch6", "ll_nl", ("dda_nl__cifar10-3v2", "dda_ll__cifar10-3v2"))
    arts = tab_6_2_6_3_6_4.build(_ctx(tmp_path, "ch6"))
    v = _claim(arts, "NL below LL on Experiment B")
    nl = _metric(tmp_path, "ch6", "ll_nl", "dda_nl__cifar10-3v2", "misclassified_val")
    ll = _metric(tmp_path, "ch6", "ll_nl", "dda_ll__cifar10-3v2", "misclassified_val")
    assert v.effects[0].estimate == pytest.approx(_paired_mean(nl, ll))
    _check_cell(v, "3/3 paired")


@pytest.mark.skipif(not (QUICK / "ch7" / "lsb_multiclass").exists(), reason="committed chapter 7 records")
def test_ch7_claims_from_records(tmp_path):
    from reproductions.ch7 import sec_7_4

    _copy(tmp_path, "ch7", "lsb_multiclass", ("lsb__cifar10", "lsb_nodiv__cifar10"))
    v = _claim(sec_7_4.build(_ctx(tmp_path, "ch7")), "diversity term")
    lsb = _metric(tmp_path, "ch7", "lsb_multiclass", "lsb__cifar10", "test_accuracy")
    lsb0 = _metric(tmp_path, "ch7", "lsb_multiclass", "lsb_nodiv__cifar10", "test_accuracy")
    assert v.effects[0].estimate == pytest.approx(_paired_mean(lsb, lsb0))
    _check_cell(v, "3/3 paired")


MEDIUM = ROOT / "results" / "medium"


@pytest.mark.skipif(not list((MEDIUM / "ch3" / "matrix").glob("sac__Hopper-v4__seed0__*/summary.json")),
                    reason="committed chapter 3 medium records")
def test_a_run_still_going_stays_out_of_the_hopper_measures(tmp_path):
    """A record without its summary (a sweep resumed across sessions) would cut the horizon of every
    learning-speed measure at its current step; the measures read complete records only."""
    from reproductions.ch3 import claims

    out = tmp_path / "medium" / "ch3" / "matrix"
    for prefix in ("cdsac__Hopper-v4__seed0", "sac__Hopper-v4__seed0"):
        (src,) = [d for d in (MEDIUM / "ch3" / "matrix").glob(prefix + "__*") if (d / "summary.json").exists()]
        shutil.copytree(src, out / src.name, ignore=shutil.ignore_patterns("checkpoint", "best_model.zip"))
    done = claims.hopper_measures(ReportContext("ch3", "medium", tmp_path, load_chapter("ch3"), load_reference("ch3"),
                                                tmp_path / "medium" / "ch3"))
    # a C-DSAC seed 1 that has run 10k steps so far: its curve, no summary
    (src,) = [d for d in out.iterdir() if d.name.startswith("cdsac")]
    part = out / src.name.replace("seed0", "seed1")
    part.mkdir()
    lines = (src / "curve.csv").read_text().splitlines(keepends=True)
    (part / "curve.csv").write_text("".join(lines[:3]))
    shutil.copy(src / "job.json", part / "job.json")
    again = claims.hopper_measures(ReportContext("ch3", "medium", tmp_path, load_chapter("ch3"), load_reference("ch3"),
                                                 tmp_path / "medium" / "ch3"))
    assert done[0] and {k: e.estimate for k, e in again[0].items()} == {k: e.estimate for k, e in done[0].items()}
    assert done[1] == again[1]


@pytest.mark.skipif(not (QUICK / "ch3" / "matrix").exists(), reason="committed chapter 3 records")
def test_kernels_note_names_each_arms_kernels_and_a_mixed_arm(tmp_path):
    from reproductions.ch3 import claims

    _copy(tmp_path, "ch3", "matrix", ("cdsac__Hopper-v4",))
    ctx = _ctx(tmp_path, "ch3")
    assert "Hopper-v4 eager (3 runs). Every arm ran on one implementation." in claims.kernels_note(ctx)
    # one run's records say oneDNN: the arm now mixes kernels, and the note says so
    run = next((tmp_path / "quick" / "ch3" / "matrix").glob("cdsac__Hopper-v4__seed1__*"))
    for name in ("job.json", "summary.json"):
        (run / name).write_text(json.dumps({**json.loads((run / name).read_text()), "implementation": "onednn"}))
    note = claims.kernels_note(ctx)
    assert "Hopper-v4 eager (2 runs), onednn (1 run)." in note and "**Mixed kernels** in the arm of Hopper-v4" in note
