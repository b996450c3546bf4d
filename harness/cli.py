"""``python -m harness``: list, run, status, report.

Exit status: 0 when everything asked for succeeded; 1 when a sweep finished with failed jobs or
found jobs that another process is still running; 2 for bad input (unknown name, malformed config,
bad value, unusable results or data folder, bad or unreachable Ray address), with one line on
stderr that names the value and what is accepted; 128 + the signal's number (130 for Ctrl-C, 143
for SIGTERM) when a sweep is interrupted.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from pathlib import Path

from harness.algorithms import known_algorithms
from harness.config import PROFILES, chapters, jobs_for, load_chapter, parse_target
from harness.errors import HarnessError, Interrupted, unknown
from harness.estimate import estimate, human
from harness.executors import EXECUTORS, default_workers, parse_ray_address, run_jobs
from harness.records import Record, check_readable, check_writable, folder_hash, stale_folders, stale_line

DEFAULT_RESULTS = Path(__file__).resolve().parents[1] / "results"
RESULTS_ENV = "AZIZ_RESULTS"
DATA_ENV = "AZIZ_DATA_DIR"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2
        raise HarnessError(f"{self.prog}: {message}")


def _profile_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--profile", default="smoke", help="smoke | quick | medium | full (default: smoke)")
    p.add_argument("--results", default=None, help=f"results root (default: {DEFAULT_RESULTS}, or ${RESULTS_ENV})")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m harness", description="Reproduce the tables and figures of Aziz (2025) from seeded jobs.")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    sub.required = True

    sub.add_parser("list", help="chapters, experiments, algorithms, envs and profiles")

    run = sub.add_parser("run", help="run an experiment's jobs (skips complete records, resumes incomplete ones)")
    run.add_argument("experiment", help="a chapter (ch3: every experiment) or one experiment (ch3/matrix)")
    _profile_arg(run)
    run.add_argument("--executor", default="local", help="local | ray (default: local)")
    run.add_argument("--workers", type=int, default=None, help="parallel jobs (default: number of cores)")
    run.add_argument("--address", default=None, help="Ray cluster address (with --executor ray; default: start a local Ray)")
    run.add_argument("--data-dir", default=None, help=f"data sets directory (default: ${DATA_ENV})")
    run.add_argument("--dry-run", action="store_true", help="list the jobs and the estimate, run nothing")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument("--no-report", action="store_true", help="don't regenerate the chapter report afterwards")

    st = sub.add_parser("status", help="which records are complete, incomplete, failed or missing")
    st.add_argument("experiment")
    _profile_arg(st)

    rep = sub.add_parser("report", help="regenerate a chapter's figures, tables and REPORT.md from records only")
    rep.add_argument("chapter")
    _profile_arg(rep)
    return parser


def _results_root(args) -> Path:
    if args.results is not None:
        if not args.results.strip():
            raise HarnessError(f"--results must name a folder, got {args.results!r} (leave it out for the default, {DEFAULT_RESULTS})")
        return Path(args.results)
    return Path(os.environ.get(RESULTS_ENV) or DEFAULT_RESULTS)


def _data_dir(args) -> str | None:
    """``--data-dir``, else ``$AZIZ_DATA_DIR`` (unset or empty: none); an error names which was bad."""
    if args.data_dir is not None:
        if not args.data_dir.strip():
            raise HarnessError(f"--data-dir must name a folder, got {args.data_dir!r} (leave it out to use ${DATA_ENV})")
        data_dir, source = args.data_dir, "--data-dir"
    else:
        data_dir, source = os.environ.get(DATA_ENV) or None, f"${DATA_ENV}"
    if data_dir is not None and not Path(data_dir).is_dir():
        raise HarnessError(f"{source} {data_dir!r} is not a directory")
    return data_dir


def _check_profile(profile: str) -> None:
    if profile not in PROFILES:
        raise unknown("profile", profile, PROFILES)


def _build_report(chapter: str, profile: str, root: Path) -> Path:
    # Deferred: reports import pandas, matplotlib and the chapter's scripts, which list, status and a
    # run's start (and its bad-input errors) should not wait for.
    from harness.report import build_chapter_report

    # SIGTERM while drawing ends with a message and 143, as a sweep's does; every file the report
    # writes is atomic, so the previous report stands where the new one was cut short.
    previous = signal.signal(signal.SIGTERM, _raise_interrupted)
    try:
        return build_chapter_report(chapter, profile, root)
    except OSError as exc:  # a full disk, a folder that went read-only: the records are fine, the report is not drawn
        raise HarnessError(f"cannot write the {chapter} report under {str(root / profile / chapter)!r} "
                           f"({exc.strerror or type(exc).__name__}); the records are kept: free the space and run "
                           f"`python -m harness report {chapter} --profile {profile}`") from None
    finally:
        signal.signal(signal.SIGTERM, previous)


def cmd_list(args) -> int:
    print("profiles:   " + ", ".join(PROFILES))
    print("executors:  " + ", ".join(EXECUTORS))
    print("algorithms: " + ", ".join(known_algorithms()))
    for ch in chapters():
        cfg = load_chapter(ch)
        print(f"\n{ch}: {cfg.get('title', '')}")
        print("  envs: " + ", ".join(cfg.get("envs", {})))
        print("  algorithms: " + ", ".join(f"{n} ({s.get('algo') or s.get('entry')})" for n, s in cfg.get("algorithms", {}).items()))
        for name, exp in cfg["experiments"].items():
            profs = ", ".join(exp.get("profiles", {}))
            print(f"  {ch}/{name} [{exp.get('kind', 'rl')}; profiles: {profs}]: {exp.get('description', '').strip()}")
    return 0


def _raise_interrupted(signum: int, _frame) -> None:
    raise Interrupted(signum)


def _print_interrupted(exc: Interrupted, n_complete: int) -> None:
    statuses = [r["status"] for r in exc.finished]
    complete = n_complete + statuses.count("done") + statuses.count("skipped")
    print(f"interrupted by {signal.Signals(exc.signum).name}: {complete} complete, {statuses.count('failed')} failed, "
          f"{len(exc.interrupted)} interrupted (checkpoints kept), {len(exc.not_started)} not started; "
          "rerun the same command to resume", file=sys.stderr)
    for line in exc.interrupted:
        print(f"  {line}", file=sys.stderr)


def cmd_run(args) -> int:
    _check_profile(args.profile)
    if args.executor not in EXECUTORS:
        raise unknown("executor", args.executor, EXECUTORS)
    if args.workers is not None and args.workers <= 0:
        raise HarnessError(f"--workers must be a positive integer, got {args.workers}")
    if args.address is not None:
        if args.executor != "ray":
            raise HarnessError(f"--address {args.address!r} needs --executor ray (got --executor {args.executor})")
        parse_ray_address(args.address)
    root = _results_root(args)
    check_readable(root)
    data_dir = _data_dir(args)
    cfg, jobs = jobs_for(args.experiment, args.profile)
    workers = args.workers or default_workers()
    if args.executor == "local" and workers > default_workers():
        print(f"note: --workers {workers} is more than the {default_workers()} cores here: jobs will share them "
              "and each will run slower", file=sys.stderr)
    states = {job.name: Record(job.record_dir(root)).state() for job in jobs}
    todo = [j for j in jobs if states[j.name] != "complete"]
    wall, cpu = estimate(todo, root, workers)
    n_complete = len(jobs) - len(todo)
    print(f"{args.experiment} @ {args.profile}: {len(jobs)} jobs ({n_complete} complete, {len(todo)} to run)")
    print(f"estimated time: {human(wall)} on {workers} {args.executor} worker(s) ({human(cpu)} of CPU)")
    print(f"records: {root / args.profile / cfg['chapter']}")
    stale = _stale(root, args, cfg, jobs)
    if stale:
        print(f"note: {stale_line(stale)}; `status` lists them")
    if args.dry_run:
        for job in jobs:
            budget = f"{job.config['total_timesteps']} steps" if job.kind == "rl" else "task"
            print(f"  [{states[job.name]:>10}] {job.experiment:<14} {job.algorithm:<12} {job.env:<16} seed {job.seed}  "
                  f"{budget}  {job.name}")
        return 0
    check_writable(root)
    previous_sigterm = signal.signal(signal.SIGTERM, _raise_interrupted)
    try:
        results = run_jobs(todo, root, executor=args.executor, workers=workers, address=args.address,
                           data_dir=data_dir, show_progress=not args.no_progress)
    except Interrupted as exc:
        _print_interrupted(exc, n_complete)
        return 128 + exc.signum
    finally:
        signal.signal(signal.SIGTERM, previous_sigterm)
    counts = {"done": 0, "skipped": n_complete, "failed": 0, "busy": 0}
    for r in results:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    print(f"summary: done {counts['done']}, skipped {counts['skipped']}, failed {counts['failed']}"
          + (f", busy {counts['busy']} (running in another process)" if counts["busy"] else ""))
    for r in results:
        if r.get("corrupt"):
            print(f"  RERUN {r['label']}: its record was corrupt ({r['corrupt']}); the bad files are kept as *.corrupt-*",
                  file=sys.stderr)
    unfinished = [r for r in results if r["status"] in ("failed", "busy")]
    for r in unfinished:
        print(f"  {'FAILED' if r['status'] == 'failed' else 'BUSY'} {r['label']}: {r.get('error', '')}\n"
              f"         record: {r['record']}", file=sys.stderr)
    if not args.no_report:
        path = _build_report(cfg["chapter"], args.profile, root)
        print(f"report: {path}")
    return 1 if unfinished else 0


def _incomplete_note(rec: Record, job) -> str:
    """How far an incomplete job got and whether a process runs it now: its pid, its rate and the time
    left at that rate, or, when none does, what the next ``harness run`` does with it."""
    from harness.checkpoints import resume_plan

    progress = rec.progress() or {}
    step = int(progress.get("step") or 0)
    task = job.kind == "task"  # a task's progress is a percentage
    total = 100 if task else int(progress.get("total") or job.config.get("total_timesteps") or 0)
    done = f"{step} % done" if task else f"step {step}/{total}" + (f" ({100 * step / total:.0f} %)" if total else "")
    pid = rec.running()
    if pid is None:
        plan = None if task else resume_plan(rec)
        if plan is not None and (plan.checkpoint is not None or plan.damaged):
            return f"{done}  not running: the next `harness run` {plan.describe('it')}"
        return f"{done}  not running: the next `harness run` starts it again"
    who = f"running (pid {pid})" if pid else "running"
    if total and step >= total:
        return f"{done}  {who}: training done, final evaluation"
    # The rate between this attempt's last two evaluations (their cost included, as it will recur); before
    # there are two, this attempt's mean where the progress file says where it started, else the job's.
    start, seconds = progress.get("resumed_from_step"), progress.get("attempt_wall_time_s")
    if start is None or not seconds:
        start, seconds = 0, progress.get("wall_time_s")
    rate = (step - int(start)) / float(seconds) if seconds else 0.0
    try:  # an RL curve's rows are its evaluations, in env steps (a task's rows are in its own units)
        evals = [] if task else [r for r in rec.curve() if isinstance(r.get("step"), int) and r["step"] > int(start)
                                 and isinstance(r.get("wall_time_s"), (int, float))]
    except (OSError, ValueError):
        evals = []
    # An off-policy learner's first learning_starts steps are random actions, many times faster than
    # learning ones: a rate over them would promise far too little time left.
    learning_starts = 0 if task else int((job.config.get("hyperparams") or {}).get("learning_starts") or 0)
    if learning_starts > int(start) and not (len(evals) >= 2 and evals[-2]["step"] >= learning_starts):
        if step < learning_starts:
            return f"{done}  {who}: random steps until learning starts at step {learning_starts}"
        return f"{done}  {who}: learning since step {learning_starts}, its rate shows after two evaluations"
    if len(evals) >= 2 and evals[-1]["wall_time_s"] > evals[-2]["wall_time_s"]:
        rate = (evals[-1]["step"] - evals[-2]["step"]) / (evals[-1]["wall_time_s"] - evals[-2]["wall_time_s"])
    if rate <= 0:
        return f"{done}  {who}"
    speed = "" if task else f"{rate:.0f} steps/s, "
    return f"{done}  {who}: {speed}about {human((total - step) / rate)} left"


def cmd_status(args) -> int:
    _check_profile(args.profile)
    root = _results_root(args)
    check_readable(root)
    cfg, jobs = jobs_for(args.experiment, args.profile)
    counts: dict[str, int] = {}
    for job in jobs:
        rec = Record(job.record_dir(root))
        state = rec.state()
        counts[state] = counts.get(state, 0) + 1
        extra = ""
        if state == "corrupt":
            extra = f"  corrupt: {rec.check()}"
        elif state == "failed":
            extra = f"  {rec.summary().get('error', '')}"
        elif state == "incomplete":
            extra = "  " + _incomplete_note(rec, job)
        elif state == "complete":
            metrics = rec.summary()["metrics"]
            if "final_eval_return" in metrics:
                extra = f"  final {metrics['final_eval_return']:.1f}  best {metrics['best_eval_return']:.1f}"
        print(f"{state:>10}  {job.experiment:<14} {job.algorithm:<12} {job.env:<16} seed {job.seed}{extra}")
    stale = _stale(root, args, cfg, jobs)
    for d in stale:
        algorithm, env, seed = (d.name.split("__") + ["?", "?", "?"])[:3]
        print(f"{'stale':>10}  {d.parent.name:<14} {algorithm:<12} {env:<16} {seed.replace('seed', 'seed ')}  "
              f"config {folder_hash(d) or '?'}, not counted: {d}")
    print("total: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) + f" of {len(jobs)}")
    if stale:
        print(stale_line(stale))
    return 0


def _stale(root: Path, args, cfg, jobs) -> list[Path]:
    """The stale records beside the jobs asked for (the same ones the report leaves out)."""
    _, experiment = parse_target(args.experiment)
    return stale_folders(root, args.profile, cfg["chapter"], {job.record_dir(root) for job in jobs}, experiment)


def cmd_report(args) -> int:
    _check_profile(args.profile)
    if args.chapter not in chapters():
        raise unknown("chapter", args.chapter, chapters())
    root = _results_root(args)
    check_readable(root)
    check_writable(root)
    path = _build_report(args.chapter, args.profile, root)
    print(f"report: {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return {"list": cmd_list, "run": cmd_run, "status": cmd_status, "report": cmd_report}[args.command](args)
    except HarnessError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        print(f"interrupted by {signal.Signals(signum).name}: complete records are kept; rerun the same command to "
              "resume (a report cut short keeps its previous files)", file=sys.stderr)
        return 128 + signum
