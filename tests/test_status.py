"""`harness status` on incomplete records: whether a process runs the job now (the record's lock), its
rate and time left, or what the next `harness run` does with it."""

import contextlib
import fcntl
import os

from harness.cli import main
from harness.config import jobs_for
from harness.records import LOCK, Record, write_csv_atomic, write_json_atomic
from tests.helpers import fake_checkpoint


def _incomplete(tmp_path, progress, target="tch/basic", algorithm=None):
    _, jobs = jobs_for(target, "smoke")
    job = next(j for j in jobs if algorithm in (None, j.algorithm))
    rec = Record(job.record_dir(tmp_path))
    write_json_atomic(rec.job_path, {**job.to_dict(), "config_hash": job.config_hash})
    write_json_atomic(rec.progress_path, progress)
    return job, rec


def _line(capsys, job):
    out = capsys.readouterr().out
    lines = [ln for ln in out.splitlines() if ln.lstrip().startswith("incomplete") and f"seed {job.seed}" in ln]
    assert len(lines) == 1, out
    return lines[0]


def _status(tmp_path, target="tch/basic"):
    return main(["status", target, "--profile", "smoke", "--results", str(tmp_path)])


def _says(tmp_path, capsys, job, rec, ending, progress=None, curve=None):
    """Write the record's progress file and curve where given, run `status` and check the job's line."""
    if curve is not None:
        write_csv_atomic(rec.curve_path, curve)
    if progress is not None:
        write_json_atomic(rec.progress_path, progress)
    assert _status(tmp_path) == 0
    line = _line(capsys, job)
    assert line.endswith(ending), line


@contextlib.contextmanager
def _held(rec):
    """Hold the record's lock, as the process running its job does, with this process's pid in it."""
    with open(rec.path / LOCK, "a+") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        fh.write(str(os.getpid()))
        fh.flush()
        yield


def test_a_running_job_shows_its_pid_rate_and_time_left(tmp_path, capsys):
    # resumed at step 400, 200 steps in this attempt's 20 s: 10 steps/s, 400 steps (40 s) to go (PPO: no
    # random steps to leave out, see the off-policy test below)
    job, rec = _incomplete(tmp_path, {"step": 600, "total": 1000, "wall_time_s": 500.0,
                                      "resumed_from_step": 400, "attempt_wall_time_s": 20.0}, algorithm="ppo")
    with _held(rec):
        assert rec.running() == os.getpid()
        me = f"running (pid {os.getpid()})"
        _says(tmp_path, capsys, job, rec, f"step 600/1000 (60 %)  {me}: 10 steps/s, about 40 s left")
        # a progress file written before it said where the attempt started: the job's mean rate
        _says(tmp_path, capsys, job, rec, f"{me}: 10 steps/s, about 40 s left",
              progress={"step": 600, "total": 1000, "wall_time_s": 60.0})
        # two evaluations in this attempt (after step 400): the rate between them, 100 steps in 20 s
        _says(tmp_path, capsys, job, rec, f"{me}: 5 steps/s, about 80 s left",
              curve=[{"step": 300, "wall_time_s": 1.0}, {"step": 500, "wall_time_s": 10.0}, {"step": 600, "wall_time_s": 30.0}],
              progress={"step": 600, "total": 1000, "wall_time_s": 500.0, "resumed_from_step": 400, "attempt_wall_time_s": 20.0})
        _says(tmp_path, capsys, job, rec, "training done, final evaluation",
              progress={"step": 1000, "total": 1000, "wall_time_s": 60.0})
    assert rec.running() is None  # the lock went with the file's closing


def test_a_stopped_job_says_what_the_next_run_does(tmp_path, capsys):
    job, rec = _incomplete(tmp_path, {"step": 600, "total": 1000, "wall_time_s": 50.0})
    assert _status(tmp_path) == 0
    assert _line(capsys, job).endswith("step 600/1000 (60 %)  not running: the next `harness run` starts it again")
    assert not (rec.path / LOCK).exists()  # status only reads: it never creates the lock file
    step = fake_checkpoint(rec, 500)
    (rec.path / LOCK).write_text("12345")  # a dead holder's pid: the kernel dropped its lock
    assert _status(tmp_path) == 0
    assert _line(capsys, job).endswith("not running: the next `harness run` resumes it from its checkpoint at step 500")
    written = (step / "model.zip").stat().st_size
    (step / "model.zip").write_bytes(b"")  # cut to nothing: status says so, and what the run does instead
    assert _status(tmp_path) == 0
    assert _line(capsys, job).endswith("not running: the next `harness run` starts it again (no usable checkpoint); damaged, "
                                       f"set aside then: step_500: model.zip holds 0 bytes where {written} were written (cut short)")
    assert (step / "model.zip").exists()  # status only reads: the run sets it aside


def test_a_running_task_counts_in_percent_whatever_its_rows_say(tmp_path, capsys):
    # 40 % in 20 s: 60 % (30 s) to go; the logged rows' own "step" column is not a percentage
    job, rec = _incomplete(tmp_path, {"step": 40, "total": 100, "wall_time_s": 20.0,
                                      "resumed_from_step": 0, "attempt_wall_time_s": 20.0}, target="tch/task")
    write_csv_atomic(rec.curve_path, [{"step": 1, "wall_time_s": 1.0}, {"step": 2, "wall_time_s": 2.0}])
    with _held(rec):
        assert _status(tmp_path, "tch/task") == 0
        assert _line(capsys, job).endswith(f"40 % done  running (pid {os.getpid()}): about 30 s left")


def test_an_off_policy_jobs_rate_leaves_out_its_random_steps(tmp_path, capsys):
    # tch/basic's sac learns from step 100 (learning_starts); the steps before are random actions
    job, rec = _incomplete(tmp_path, {"step": 80, "total": 400, "wall_time_s": 1.0,
                                      "resumed_from_step": 0, "attempt_wall_time_s": 1.0}, algorithm="sac")
    assert job.config["hyperparams"]["learning_starts"] == 100
    with _held(rec):
        me = f"running (pid {os.getpid()})"
        _says(tmp_path, capsys, job, rec, f"{me}: random steps until learning starts at step 100")
        # 50 -> 120 spans the random steps: no rate yet
        _says(tmp_path, capsys, job, rec, "learning since step 100, its rate shows after two evaluations",
              curve=[{"step": 50, "wall_time_s": 0.5}, {"step": 120, "wall_time_s": 3.0}],
              progress={"step": 130, "total": 400, "wall_time_s": 4.0, "resumed_from_step": 0, "attempt_wall_time_s": 4.0})
        # 100 -> 200 in 20 s: 5 steps/s, 200 steps to go
        _says(tmp_path, capsys, job, rec, f"{me}: 5 steps/s, about 40 s left",
              curve=[{"step": 50, "wall_time_s": 0.5}, {"step": 100, "wall_time_s": 1.0}, {"step": 200, "wall_time_s": 21.0}],
              progress={"step": 200, "total": 400, "wall_time_s": 21.0, "resumed_from_step": 0, "attempt_wall_time_s": 21.0})
