"""The smaller ways records went wrong: a summary with a metric that is not a number, a full disk
while drawing, a best model kept from a discarded attempt, status making a sweep skip a job,
record files unreadable to others, SIGTERM during a report, a half-written checkpoint folder."""

import errno
import fcntl
import os
import shutil
import signal
import threading

import pytest

from harness import cli
from harness.cli import main
from harness.config import jobs_for
from harness.records import Record, read_json, write_bytes_atomic, write_json_atomic
from harness.rl import BEST_MODEL, RLRun, _restore_best
from harness.runner import acquire_lock
from tests.helpers import fake_checkpoint, write_record


@pytest.fixture
def basic(tmp_path):
    _, jobs = jobs_for("tch/basic", "smoke")
    root = tmp_path / "results"
    for job in jobs:
        write_record(root, job, [-900.0, -800.0])
    return root, jobs


@pytest.mark.parametrize("value", ["high", None, True])
def test_a_summary_with_a_metric_that_is_no_number_is_corrupt_in_status_and_report(basic, capsys, value):
    from harness.aggregate import load_records

    root, jobs = basic
    rec = Record(jobs[0].record_dir(root))
    s = read_json(rec.summary_path)
    s["metrics"]["final_eval_return"] = value
    write_json_atomic(rec.summary_path, s)
    assert main(["status", "tch/basic", "--profile", "smoke", "--results", str(root)]) == 0
    out = capsys.readouterr().out
    assert f"corrupt: summary.json has metric final_eval_return = {value!r}, not a number" in out
    assert "total: complete 3, corrupt 1 of 4" in out
    assert main(["report", "tch", "--profile", "smoke", "--results", str(root)]) == 0
    assert (load_records(root, "smoke", "tch")["state"] == "corrupt").sum() == 1


def test_a_full_disk_while_drawing_is_one_line_and_leaves_no_empty_figure(basic, capsys, monkeypatch):
    from matplotlib.figure import Figure

    root, _ = basic

    def full(self, fname, *args, **kwargs):
        with open(fname, "wb") as fh:
            fh.write(b"\x89PNG")  # a few bytes, then the disk is full
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Figure, "savefig", full)
    assert main(["report", "tch", "--profile", "smoke", "--results", str(root)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cannot write the tch report" in err and "No space left on device" in err, err
    figures = root / "smoke" / "tch" / "figures"
    assert not list(figures.glob("*")) if figures.exists() else True  # neither a 0-byte curves.png nor a temporary file


def test_sigterm_during_a_report_ends_with_a_message_and_143(basic, capsys, monkeypatch):
    root, _ = basic

    def killed(*_args):
        os.kill(os.getpid(), signal.SIGTERM)  # the handler raises at once, in this thread
        raise AssertionError("SIGTERM did not stop the report")

    monkeypatch.setattr("harness.report.build_chapter_report", killed)
    assert main(["report", "tch", "--profile", "smoke", "--results", str(root)]) == 128 + signal.SIGTERM
    err = capsys.readouterr().err.strip()
    assert err.startswith("interrupted by SIGTERM: complete records are kept") and len(err.splitlines()) == 1
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL or signal.getsignal(signal.SIGTERM) != cli._raise_interrupted


def test_a_job_waits_out_statuss_look_at_its_lock(tmp_path):
    lock = tmp_path / ".lock"
    lock.write_text("")
    status = open(lock)
    fcntl.flock(status, fcntl.LOCK_SH | fcntl.LOCK_NB)  # what Record.running holds for a moment
    threading.Timer(0.2, lambda: fcntl.flock(status, fcntl.LOCK_UN)).start()
    with open(lock, "a+") as job:
        assert acquire_lock(job, wait_s=2.0)
        with open(lock, "a+") as other:  # a job that really runs: the next one is busy after the wait
            assert not acquire_lock(other, wait_s=0.2)
    status.close()


def test_record_files_are_readable_by_others_as_the_umask_says(tmp_path):
    old = os.umask(0o022)
    try:
        write_bytes_atomic(tmp_path / "a.json", b"{}")
        assert (tmp_path / "a.json").stat().st_mode & 0o777 == 0o644
        os.umask(0o077)
        write_bytes_atomic(tmp_path / "b.json", b"{}")
        assert (tmp_path / "b.json").stat().st_mode & 0o777 == 0o600
    finally:
        os.umask(old)


def test_a_resume_puts_back_the_best_model_of_its_checkpoint(tmp_path):
    """A best model saved by the attempt the resume discards (after the checkpoint) is not kept."""
    rec = Record(tmp_path / "rec")
    rec.path.mkdir()
    d = fake_checkpoint(rec, 500)
    (d / BEST_MODEL).write_bytes(b"best as of step 500")
    rec.best_model_path.write_bytes(b"best of the discarded attempt, step 700")
    _restore_best(rec, d, read_json(d / "meta.json"))
    assert rec.best_model_path.read_bytes() == b"best as of step 500"
    (d / BEST_MODEL).unlink()  # a checkpoint taken before any best model: there is none to keep
    _restore_best(rec, d, read_json(d / "meta.json"))
    assert not rec.best_model_path.exists()


def test_a_checkpoint_that_fails_to_write_leaves_no_temporary_folder(tmp_path):
    _, jobs = jobs_for("tch/resume", "smoke")
    rec = Record(tmp_path / "rec")
    rec.path.mkdir()
    good = fake_checkpoint(rec, 500)
    run = RLRun(jobs[0], rec)

    class FullDisk:
        def save(self, path):
            with open(path, "wb") as fh:
                fh.write(b"PK")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    with pytest.raises(OSError, match="No space left"):
        run.checkpoint(FullDisk(), 1000)
    assert sorted(p.name for p in rec.checkpoint_dir.iterdir()) == ["latest.json", "step_500"]
    assert read_json(rec.checkpoint_dir / "latest.json")["dir"] == good.name
    shutil.rmtree(rec.path)
