"""Bad input on the command line: exit status 2, one line naming the value and what is accepted,
and existing records untouched."""

import hashlib
import json
import subprocess
import time

import pytest

from harness.cli import main
from harness.records import Record, write_json_atomic
from tests.conftest import ROOT, harness_cmd, slack


def _tree_digest(root):
    h = hashlib.sha256()
    for p in sorted(root.rglob("*")):
        h.update(str(p.relative_to(root)).encode())
        if p.is_file():
            h.update(p.read_bytes())
    return h.hexdigest()


@pytest.fixture
def results(tmp_path):
    root = tmp_path / "results"
    rec = root / "smoke" / "tch" / "basic" / "sac__Pendulum-v1__seed0__deadbeef"
    write_json_atomic(rec / "summary.json", {"status": "done", "metrics": {"final_eval_return": -1.0}})
    return root


CASES = [
    (["run", "ch99", "--profile", "smoke"], "unknown experiment 'ch99' (accepted: ch3"),
    (["run", "tch/nope", "--profile", "smoke"], "unknown experiment 'tch/nope' (accepted: tch, tch/basic"),
    (["run", "tch", "--profile", "fast"], "unknown profile 'fast' (accepted: smoke, quick, medium, full)"),
    (["run", "tch", "--profile", "smoke", "--executor", "slurm"], "unknown executor 'slurm' (accepted: local, ray)"),
    (["run", "tch", "--profile", "smoke", "--workers", "0"], "--workers must be a positive integer, got 0"),
    (["run", "tch", "--profile", "smoke", "--address", "x:1"], "--address 'x:1' needs --executor ray"),
    (["run", "tch", "--profile", "smoke", "--executor", "ray", "--address", "garbage:::1"],
     "--address 'garbage:::1' is not a Ray address (accepted: HOST:PORT with PORT 1-65535, ray://HOST[:PORT], auto)"),
    (["run", "tch", "--profile", "smoke", "--executor", "ray", "--address", "head:99999"], "--address 'head:99999' is not a Ray address"),
    (["run", "tch", "--profile", "smoke", "--data-dir", ""], "--data-dir must name a folder, got ''"),
    (["run", "tch", "--profile", "smoke", "--data-dir", "/no/such/dir"], "--data-dir '/no/such/dir' is not a directory"),
    (["status", "tch", "--profile", "huge"], "unknown profile 'huge'"),
    (["report", "ch42", "--profile", "smoke"], "unknown chapter 'ch42' (accepted: ch3"),
    (["frobnicate"], "invalid choice: 'frobnicate'"),
]


@pytest.mark.parametrize("argv, message", CASES)
def test_bad_input_exits_2_with_one_line(argv, message, results, capsys, monkeypatch):
    monkeypatch.delenv("AZIZ_DATA_DIR", raising=False)
    before = _tree_digest(results)
    rc = main(argv + ["--results", str(results)] if argv[0] in ("run", "status", "report") else argv)
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1, err
    assert err.startswith("error: ") and message in err, err
    assert _tree_digest(results) == before


def test_unwritable_results_dir(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    rc = main(["run", "tch/basic", "--profile", "smoke", "--results", str(blocker / "r")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "is not writable" in err and len(err.splitlines()) == 1


BROKEN_CHAPTERS = [
    ("e: {kind: rl, profiles: {smoke: {total_timesteps: -3}}}", "profile e.smoke: missing required key 'eval_freq' (env steps between evaluations (> 0))"),
    ("e: {kind: rl, profiles: {smoke: {total_timesteps: -3, eval_freq: 1, n_eval_episodes: 1, checkpoint_freq: 1}}}",
     "profile e.smoke: total_timesteps must be a positive integer, got -3"),
]


@pytest.mark.parametrize("experiments, message", BROKEN_CHAPTERS)
def test_malformed_config_via_extra_chapter(tmp_path, monkeypatch, capsys, experiments, message):
    bad = tmp_path / "chapters" / "broken"
    bad.mkdir(parents=True)
    (bad / "config.yaml").write_text(f"chapter: broken\nexperiments:\n  {experiments}\n")
    monkeypatch.setenv("AZIZ_CHAPTERS", f"{ROOT / 'tests' / 'chapters'}:{tmp_path / 'chapters'}")
    rc = main(["run", "broken", "--profile", "smoke", "--results", str(tmp_path / "r")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err == f"error: {message}"


def test_a_bad_shared_value_is_caught_by_dry_run(tmp_path, monkeypatch, capsys):
    bad = tmp_path / "chapters" / "negbatch"
    bad.mkdir(parents=True)
    (bad / "config.yaml").write_text(
        "chapter: negbatch\nenvs: {Pendulum-v1: {}}\nalgorithms: {sac: {algo: sac, hyperparams: {batch_size: -32}}}\n"
        "experiments:\n  e: {algorithms: [sac], envs: [Pendulum-v1], profiles: {smoke: {total_timesteps: 10, eval_freq: 5, "
        "n_eval_episodes: 1, checkpoint_freq: 10}}}\n")
    monkeypatch.setenv("AZIZ_CHAPTERS", f"{ROOT / 'tests' / 'chapters'}:{tmp_path / 'chapters'}")
    rc = main(["run", "negbatch", "--profile", "smoke", "--dry-run", "--results", str(tmp_path / "r")])
    assert rc == 2
    assert capsys.readouterr().err.strip() == "error: algorithm 'sac': batch_size must be a positive integer, got -32"
    assert not (tmp_path / "r").exists()


def test_real_process_exit_status(results):
    before = _tree_digest(results)
    p = subprocess.run(harness_cmd("run", "tch/basic", "--profile", "quick", "--results", str(results)),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(120))
    assert p.returncode == 2
    assert p.stderr.strip() == "error: unknown profile of tch/basic: 'quick' (accepted: smoke)"
    assert _tree_digest(results) == before


def _file(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    return blocker


@pytest.mark.parametrize("command", [["report", "tch"], ["status", "tch"], ["run", "tch/basic", "--dry-run"]])
def test_a_results_path_that_is_a_file_is_bad_input(tmp_path, capsys, command):
    blocker = _file(tmp_path)
    rc = main(command + ["--profile", "smoke", "--results", str(blocker)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err == f"error: results directory {str(blocker)!r} is not a directory; pass a folder as --results DIR"
    assert blocker.read_text() == "x"


def test_report_into_an_unwritable_folder_is_bad_input(tmp_path, capsys):
    rc = main(["report", "tch", "--profile", "smoke", "--results", str(_file(tmp_path) / "r")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.startswith("error: results directory ") and err.endswith("is not writable (Not a directory); pass a writable --results DIR")


@pytest.mark.parametrize("command", ["run", "status", "report"])
def test_empty_results_is_bad_input(command, capsys):
    target = "tch/basic" if command != "report" else "tch"
    rc = main([command, target, "--profile", "smoke", "--results", ""])
    assert rc == 2
    assert capsys.readouterr().err.strip().startswith("error: --results must name a folder, got '' (leave it out for the default")


def test_a_bad_data_dir_variable_is_named_as_such(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("AZIZ_DATA_DIR", "/no/such/data")
    rc = main(["run", "tch/basic", "--profile", "smoke", "--dry-run", "--results", str(tmp_path)])
    assert rc == 2 and capsys.readouterr().err.strip() == "error: $AZIZ_DATA_DIR '/no/such/data' is not a directory"


def test_more_workers_than_cores_is_said(tmp_path, capsys):
    rc = main(["run", "tch/basic", "--profile", "smoke", "--dry-run", "--workers", "99999", "--results", str(tmp_path)])
    out = capsys.readouterr()
    assert rc == 0 and out.err.startswith("note: --workers 99999 is more than the ")
    assert "on 99999 local worker(s)" in out.out


def _fake_complete(tmp_path, target):
    from harness.config import jobs_for

    _, jobs = jobs_for(target, "smoke")
    for job in jobs:
        write_json_atomic(job.record_dir(tmp_path) / "summary.json", {**job.to_dict(), "status": "done", "metrics": {}})
    return jobs


def test_an_unreachable_ray_cluster_is_bad_input_and_nothing_runs(tmp_path, capsys):
    pytest.importorskip("ray")
    t0 = time.monotonic()
    rc = main(["run", "tch/task", "--profile", "smoke", "--executor", "ray", "--address", "127.0.0.1:1",
               "--results", str(tmp_path), "--no-progress", "--no-report"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and time.monotonic() - t0 < 30
    assert err == ("error: no Ray cluster answers at '127.0.0.1:1' within 20 s (Connection refused); "
                   "start one with `ray start --head`, or leave out --address for a local Ray")
    assert not (tmp_path / "smoke" / "tch" / "task").exists()


def test_no_ray_when_nothing_is_left_to_run(tmp_path, capsys):
    _fake_complete(tmp_path, "tch/task")
    # an unreachable address is never contacted: there is nothing to run
    rc = main(["run", "tch/task", "--profile", "smoke", "--executor", "ray", "--address", "127.0.0.1:1",
               "--results", str(tmp_path), "--no-progress", "--no-report"])
    assert rc == 0 and "summary: done 0, skipped 4, failed 0" in capsys.readouterr().out


def test_corrupt_records_are_reported_not_crashed_on(tmp_path, capsys):
    jobs = _fake_complete(tmp_path, "tch/task")
    summaries = [job.record_dir(tmp_path) / "summary.json" for job in jobs]
    summaries[0].write_text("[]")
    summaries[1].write_text("null")
    (summaries[2].parent / "curve.csv").write_bytes(b"epoch,train_error\n1,\xff\n")
    assert main(["status", "tch/task", "--profile", "smoke", "--results", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "corrupt: summary.json holds list, not a mapping" in out and "corrupt: summary.json holds NoneType" in out
    assert "corrupt: curve.csv is not UTF-8" in out and "total: complete 1, corrupt 3 of 4" in out
    assert main(["run", "tch/task", "--profile", "smoke", "--dry-run", "--results", str(tmp_path)]) == 0
    assert capsys.readouterr().out.count("[   corrupt]") == 3
    assert main(["report", "tch", "--profile", "smoke", "--results", str(tmp_path)]) == 0
    report = (tmp_path / "smoke" / "tch" / "REPORT.md").read_text()
    assert "| task | 1 | 0 | 0 | 3 |" in report and "**Corrupt records**" in report
    assert "curve.csv is not UTF-8" in report


def test_run_sets_corrupt_records_aside_and_reruns_them(tmp_path, capsys):
    jobs = _fake_complete(tmp_path, "tch/task")
    logreg = [job for job in jobs if job.algorithm == "logreg"]
    (logreg[0].record_dir(tmp_path) / "summary.json").write_text("[]")
    (logreg[1].record_dir(tmp_path) / "curve.csv").write_bytes(b"epoch\n\xff\n")
    rc = main(["run", "tch/task", "--profile", "smoke", "--results", str(tmp_path), "--workers", "2", "--no-progress"])
    out = capsys.readouterr()
    assert rc == 0 and "summary: done 2, skipped 2, failed 0" in out.out, out
    assert out.err.count("its record was corrupt") == 2
    for job, kept in zip(logreg, (["summary"], ["curve", "summary"])):
        rec = Record(job.record_dir(tmp_path))
        assert rec.state() == "complete" and len(rec.curve()) == 4
        assert sorted(p.name.split(".")[0] for p in rec.path.glob("*.corrupt-*")) == kept  # the bad files, kept aside
    assert json.loads(next(logreg[0].record_dir(tmp_path).glob("summary.corrupt-*.json")).read_text()) == []


def test_the_report_lists_incomplete_records(tmp_path):
    jobs = _fake_complete(tmp_path, "tch/task")
    rec = Record(jobs[0].record_dir(tmp_path))
    rec.summary_path.unlink()
    write_json_atomic(rec.job_path, jobs[0].to_dict())
    assert main(["report", "tch", "--profile", "smoke", "--results", str(tmp_path)]) == 0
    report = (tmp_path / "smoke" / "tch" / "REPORT.md").read_text()
    assert "| task | 3 | 1 | 0 |" in report
    assert "**Incomplete records**" in report and f"- task {jobs[0].algorithm} digits-1v7 seed {jobs[0].seed} (" in report


def _chapter(tmp_path, monkeypatch, name="bad", sac=None, envs="{Pendulum-v1: {}}", env_kwargs=None, seeds="1",
             experiments=None, algo="sac", chapter=None):
    """A one-experiment chapter ``name`` on AZIZ_CHAPTERS: one algorithm (``sac``: its hyperparams) on Pendulum."""
    d = tmp_path / "chapters" / name
    d.mkdir(parents=True)
    spec = f"{{algo: {algo}, hyperparams: {sac or '{}'}" + (f", env_kwargs: {env_kwargs}" if env_kwargs else "") + "}"
    exps = experiments or ("\n  e: {algorithms: [a], envs: [Pendulum-v1], profiles: {smoke: {seeds: " + seeds
                           + ", total_timesteps: 10, eval_freq: 5, n_eval_episodes: 1, checkpoint_freq: 10}}}")
    (d / "config.yaml").write_text(f"chapter: {chapter or name}\nenvs: {envs}\nalgorithms: {{a: {spec}}}\nexperiments:{exps}\n")
    monkeypatch.setenv("AZIZ_CHAPTERS", f"{ROOT / 'tests' / 'chapters'}:{tmp_path / 'chapters'}")
    return name


# Values that passed --dry-run and failed in training, and config shapes that gave a traceback or
# trained every job before failing: each is exit 2 from --dry-run with one line that names it.
BAD_VALUES = [
    ({"sac": "{learning_rate: .inf}"}, "algorithm 'a': learning_rate must be a finite number, got inf"),
    ({"sac": "{gamma: .nan}"}, "algorithm 'a': gamma must be a finite number, got nan"),
    ({"sac": "{policy_kwargs: {net_arch: [64, 64], n_critic: 3}}"},
     "unknown policy_kwargs key of SACPolicy (sac MlpPolicy) in algorithm 'a': 'n_critic' (accepted: "),
    ({"sac": "{policy_kwargs: {net_arch: [64, -64]}}"},
     "algorithm 'a': policy_kwargs.net_arch must be a list of positive layer sizes, or {pi: [...], vf: [...]} / "
     "{pi: [...], qf: [...]}, got [64, -64]"),
    ({"sac": "{policy_kwargs: {n_critics: two}}"}, "algorithm 'a': policy_kwargs.n_critics must be a positive integer, got 'two'"),
    ({"sac": "{ent_coef: lots}"}, "algorithm 'a': ent_coef must be a number >= 0, 'auto' or 'auto_<initial value>', got 'lots'"),
    ({"sac": "{ent_coef: auto_x}"}, "ent_coef must be a number >= 0, 'auto' or 'auto_<initial value>', got 'auto_x'"),
    ({"sac": "{action_noise: {type: normal, sigma: wide}}"},
     "algorithm 'a': action_noise must be {type: normal|ornstein-uhlenbeck, sigma: a number > 0}, got {'type': 'normal', 'sigma': 'wide'}"),
    ({"sac": "{use_sde: 1}"}, "algorithm 'a': use_sde must be true or false, got 1"),
    ({"sac": "{target_kl: high}", "algo": "ppo"}, "algorithm 'a': target_kl must be a finite number or null, got 'high'"),
    ({"sac": "{n_epochs: 2.5}", "algo": "ppo"}, "algorithm 'a': n_epochs must be a positive integer, got 2.5"),
    ({"sac": "{vf_coef: ten}", "algo": "ppo"}, "algorithm 'a': vf_coef must be a finite number, got 'ten'"),
    ({"sac": "{sigma_min: small}", "algo": "cdsac"}, "algorithm 'a': sigma_min must be a finite number, got 'small'"),
    ({"env_kwargs": "{gravity: 9.81}"},
     "unknown env kwarg of Pendulum-v1 in experiment 'e', algorithm 'a' on Pendulum-v1: 'gravity' (accepted: "),
    ({"env_kwargs": "{g: heavy}"}, "experiment 'e', algorithm 'a' on Pendulum-v1: env_kwargs.g must be a finite number, got 'heavy'"),
    ({"envs": "{Pendulum-v1: {kwargs: {g: .inf}}}"}, "env_kwargs.g must be a finite number"),
    ({"seeds": "[0, 4294967296]"}, "profile e.smoke: seed 4294967296 is outside 0..4294967295 (2**32 - 1)"),
    ({"seeds": "[-1]"}, "profile e.smoke: seed -1 is outside 0..4294967295"),
    ({"seeds": "[0, 3, 0]"}, "profile e.smoke: seeds must differ from each other; 0 listed more than once in [0, 3, 0]"),
    ({"experiments": " [e1, e2]"}, "must be a mapping, got list"),
    ({"envs": "[Pendulum-v1]"}, "envs must be a mapping, got list"),
    ({"chapter": "ch3x"}, "chapter: 'ch3x' is not its folder's name 'bad'"),
]


@pytest.mark.parametrize("case, message", BAD_VALUES, ids=[m[:40] for _, m in BAD_VALUES])
def test_every_bad_value_is_caught_by_dry_run(tmp_path, monkeypatch, capsys, case, message):
    name = _chapter(tmp_path, monkeypatch, **case)
    rc = main(["run", name, "--profile", "smoke", "--dry-run", "--results", str(tmp_path / "r")])
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and message in err, err
    assert not (tmp_path / "r").exists()


def test_the_committed_chapters_pass_the_checks():
    """Every value of the project's own chapters is one the checks accept (they train as they are)."""
    from harness.config import chapters, load_chapter

    for chapter in chapters():
        assert load_chapter(chapter)["chapter"] == chapter
