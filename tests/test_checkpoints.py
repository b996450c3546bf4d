"""Checkpoints checked before a resume: a damaged one (cut short, an archive that does not open, a
curve that lost rows since it was taken) is set aside with its reason and the job resumes from the
previous good one, or starts again; status says which beforehand."""

import os
import pickle
import subprocess
import sys
import zipfile

import pytest

from harness.checkpoints import checkpoint_problem, resume_plan, set_aside_checkpoint
from harness.config import jobs_for
from harness.records import CorruptFile, Record, read_json, write_csv_atomic, write_json_atomic
from tests.conftest import ROOT, harness_cmd, slack
from tests.helpers import fake_checkpoint


@pytest.fixture
def rec(tmp_path):
    rec = Record(tmp_path / "rec")
    rec.path.mkdir()
    write_csv_atomic(rec.curve_path, [{"step": s, "eval_return_mean": -1.0} for s in (250, 500, 750, 1000)])
    return rec


def _steps(rec):
    return [r["step"] for r in rec.curve()]


def test_a_whole_checkpoint_passes(rec):
    d = fake_checkpoint(rec, 500, n_rows=2)
    assert checkpoint_problem(d, _steps(rec)) is None
    assert resume_plan(rec).checkpoint[0] == d and resume_plan(rec).describe() == "resumes from its checkpoint at step 500"


@pytest.mark.parametrize("n_rows, have", [(3, 2), (1, 2)])
def test_a_checkpoint_whose_rows_the_curve_does_not_hold_is_damaged(rec, n_rows, have):
    """The curve cut at a line boundary (fewer rows than the checkpoint had), or holding rows the
    checkpoint never had: a resume from it would leave a gap or a duplicate."""
    d = fake_checkpoint(rec, 500, n_rows=n_rows)
    assert checkpoint_problem(d, _steps(rec)) == (f"curve.csv holds {have} rows up to step 500 where the checkpoint had "
                                                  f"{n_rows} (resuming from it would leave a gap)")


def test_the_previous_checkpoint_is_used_when_the_newest_is_damaged(rec):
    older = fake_checkpoint(rec, 500, n_rows=2)
    newest = fake_checkpoint(rec, 1000, n_rows=4)
    size = (newest / "model.zip").stat().st_size
    with open(newest / "model.zip", "r+b") as fh:
        fh.truncate(size // 2)
    plan = resume_plan(rec)
    assert plan.checkpoint[0] == older
    assert plan.damaged == [(newest, f"model.zip holds {size // 2} bytes where {size} were written (cut short)")]
    assert plan.describe("it") == (f"resumes it from its checkpoint at step 500; damaged, set aside then: step_1000: "
                                   f"model.zip holds {size // 2} bytes where {size} were written (cut short)")
    moved = set_aside_checkpoint(rec, newest, plan.damaged[0][1])
    assert not newest.exists() and (moved / "step_1000" / "model.zip").exists()
    assert (moved / "reason.txt").read_text().startswith("model.zip holds")
    assert resume_plan(rec).damaged == [] and resume_plan(rec).checkpoint[0] == older


def test_checkpoints_from_before_sizes_were_kept_are_opened_to_check_them(rec):
    d = fake_checkpoint(rec, 500, n_rows=2)
    meta = read_json(d / "meta.json")
    del meta["files"]
    write_json_atomic(d / "meta.json", meta)
    (d / "model.zip").write_bytes((d / "model.zip").read_bytes()[:30])
    assert checkpoint_problem(d, _steps(rec)).startswith("model.zip does not open (BadZipFile")
    with zipfile.ZipFile(d / "model.zip", "w") as zf:
        zf.writestr("policy.pth", b"x")
    assert checkpoint_problem(d, _steps(rec)) == "model.zip holds no SB3 'data' entry"
    with zipfile.ZipFile(d / "model.zip", "w") as zf:
        zf.writestr("data", "{}")
    (d / "replay_buffer.pkl").write_bytes(pickle.dumps(list(range(1000)))[:-40])
    assert checkpoint_problem(d, _steps(rec)) == "replay_buffer.pkl is cut short (no pickle STOP at its end)"
    (d / "replay_buffer.pkl").write_bytes(pickle.dumps(list(range(1000))))
    assert checkpoint_problem(d, _steps(rec)) is None


@pytest.mark.parametrize("latest", [b"{not json", b"[1]"])
def test_a_garbage_latest_file_is_passed_over_not_a_traceback(rec, latest, tmp_path, capsys):
    d = fake_checkpoint(rec, 500, n_rows=2)
    (rec.checkpoint_dir / "latest.json").write_bytes(latest)
    plan = resume_plan(rec)
    assert plan.checkpoint[0] == d and [p.name for p, _ in plan.damaged] == ["latest.json"]
    write_json_atomic(d / "meta.json", {"step": 500})
    assert resume_plan(rec).checkpoint is None
    assert "step_500: meta.json lacks wall_time_s, best_mean" in resume_plan(rec).describe()


def test_job_exceptions_survive_pickling():
    """Exceptions that cross a process boundary (a Ray task's, a worker's) come back whole."""
    import signal

    from harness.errors import ConfigError, HarnessError, Interrupted
    from harness.stopping import JobStopped

    e = pickle.loads(pickle.dumps(JobStopped(signal.SIGTERM, 1)))
    assert (type(e), e.signum, e.step, str(e)) == (JobStopped, signal.SIGTERM, 1, str(JobStopped(signal.SIGTERM, 1)))
    i = pickle.loads(pickle.dumps(Interrupted(signal.SIGTERM, [{"status": "done"}], ["a: resumes"], ["b"])))
    assert (i.signum, i.finished, i.interrupted, i.not_started, str(i)) == (signal.SIGTERM, [{"status": "done"}],
                                                                            ["a: resumes"], ["b"], "SIGTERM")
    for exc in (HarnessError("bad"), ConfigError("worse"), CorruptFile("cut")):
        back = pickle.loads(pickle.dumps(exc))
        assert type(back) is type(exc) and str(back) == str(exc)


@pytest.mark.slow
def test_a_truncated_newest_model_resumes_from_the_previous_checkpoint(tmp_path):
    """The job stops after its checkpoint at step 1000 (as a kill would); the newest model.zip is cut
    short; the next run sets it aside, resumes from step 500 and completes with every evaluation."""
    root = tmp_path / "results"
    _, jobs = jobs_for("tch/resume", "smoke")
    job = next(j for j in jobs if j.algorithm == "td3")
    rec = Record(job.record_dir(root))
    env = {**os.environ, "AZIZ_TEST_STOP": "td3:1000:exit", "PYTHONPATH": str(ROOT)}
    code = (f"from harness.config import jobs_for; from harness.runner import run_job; "
            f"run_job(next(j for j in jobs_for('tch/resume', 'smoke')[1] if j.algorithm == 'td3'), {str(root)!r})")
    p = subprocess.run([sys.executable, "-c", code],
                       env=env, capture_output=True, text=True, cwd=ROOT, timeout=slack(300))
    assert p.returncode == 75, p.stderr[-2000:]
    assert sorted(d.name for d in rec.checkpoint_dir.glob("step_*")) == ["step_1000", "step_500"]
    model = rec.checkpoint_dir / "step_1000" / "model.zip"
    with open(model, "r+b") as fh:
        fh.truncate(model.stat().st_size // 2)
    st = subprocess.run(harness_cmd("status", "tch/resume", "--profile", "smoke", "--results", str(root)),
                        capture_output=True, text=True, cwd=ROOT, timeout=slack(120))
    assert "resumes it from its checkpoint at step 500; damaged, set aside then: step_1000: model.zip holds" in st.stdout
    r = subprocess.run(harness_cmd("run", "tch/resume", "--profile", "smoke", "--results", str(root), "--no-report",
                                   "--no-progress", "--workers", "1"),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(300), env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    s = rec.summary()
    assert rec.state() == "complete" and s["metrics"]["resumed_from_step"] == 500
    assert [row["step"] for row in rec.curve()] == list(range(250, 2501, 250))
    assert any("step_1000: model.zip holds" in n for n in s["metrics"]["notes"])
    assert not rec.checkpoint_dir.exists()  # a complete job keeps no checkpoint, damaged ones included


def test_a_checkpoint_is_fsynced_before_its_folder_is_renamed_and_the_parent_after(tmp_path, monkeypatch):
    """Power lost at any moment leaves either the previous checkpoints or the whole new one."""
    from harness.rl import RLRun

    _, jobs = jobs_for("tch/resume", "smoke")
    rec = Record(tmp_path / "rec")
    rec.path.mkdir()
    run = RLRun(jobs[0], rec)
    run.off_policy = True
    events = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        events.append(("fsync", os.readlink(f"/proc/self/fd/{fd}")))
        return real_fsync(fd)

    def replace(src, dst):
        events.append(("replace", str(src), str(dst)))
        return real_replace(src, dst)

    class Model:
        def save(self, path):
            with zipfile.ZipFile(path, "w") as zf:
                zf.writestr("data", "{}")

        def save_replay_buffer(self, path):
            with open(path, "wb") as fh:
                pickle.dump([1, 2, 3], fh)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    run.checkpoint(Model(), 500)
    final = rec.checkpoint_dir / "step_500"
    tmp = rec.checkpoint_dir / ".step_500.tmp"
    rename = events.index(("replace", str(tmp), str(final)))
    synced_before = {e[1] for e in events[:rename] if e[0] == "fsync"}
    assert {str(tmp / n) for n in ("model.zip", "replay_buffer.pkl", "meta.json")} | {str(tmp)} <= synced_before
    assert ("fsync", str(rec.checkpoint_dir)) in events[rename:]
    assert checkpoint_problem(final, []) is None and read_json(rec.checkpoint_dir / "latest.json")["dir"] == "step_500"
