"""RL jobs: an SB3 algorithm trained with periodic deterministic evaluation, checkpoints and resume.

Protocol (thesis 3.5.2): every ``eval_freq`` env steps, ``n_eval_episodes`` episodes with the
deterministic (mean) policy on an evaluation env seeded apart from the training env
(``seed + EVAL_SEED_OFFSET``). The best model so far is kept as ``best_model.zip`` and, when
``final_eval_episodes > 0``, re-evaluated at the end on fresh episodes (Table 3.3 uses 100).

At the first rollout boundary at or past every ``checkpoint_freq`` env steps (each step for an
off-policy algorithm with ``train_freq`` 1, each ``n_steps`` for PPO) the model and the replay
buffer are saved under ``checkpoint/step_N/`` and ``checkpoint/latest.json`` is switched to it atomically. A job that
finds a checkpoint resumes from it: the curve keeps its rows up to the checkpoint's step, wall time
continues from the checkpoint's, and training goes on to ``total_timesteps``. The resumed run is
continuous but not bit-identical to an uninterrupted one: the simulator state of the episode in
progress is not saved, so training restarts with a fresh episode.

SIGTERM (a sweep being stopped) does not end a job where it stands: the job checkpoints at its next
rollout boundary and stops there (:mod:`harness.stopping`), so a resume loses nothing it had
trained. A request that comes during the last rollout leaves a checkpoint at the final step, and the
job goes on to its final evaluation.

A profile's ``eval_env_kwargs`` are merged over the env kwargs of the evaluation envs only (e.g. a
training-only start switched off, so that every evaluation starts where the task starts).

An algorithm with ``normalize`` (VecNormalize options) trains on a ``VecNormalize``-wrapped env; the
evaluation env normalises observations with the training env's statistics, copied before every
evaluation, and never its rewards (returns are the env's own). The statistics are saved with every
checkpoint (``vecnormalize.pkl``, restored on resume) and with the best model
(``best_model_vecnormalize.pkl``), which the final evaluation loads.
"""

from __future__ import annotations

import os
import shutil
import signal
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from harness import stopping
from harness.algorithms import algorithm_class, build_kwargs, import_object, policy_class
from harness.checkpoints import (  # noqa: F401  (latest_checkpoint: the chapters read it from here)
    KEEP_CHECKPOINTS,
    LATEST,
    MODEL_FILE,
    NORMALIZE_FILE,
    REPLAY_FILE,
    latest_checkpoint,
    resume_plan,
    set_aside_checkpoint,
    step_of,
)
from harness.config import merge_kwargs
from harness.records import (
    BEST_MODEL,
    Record,
    fsync_dir,
    fsync_tree,
    read_csv,
    read_json,
    write_csv_atomic,
    write_json_atomic,
)
from harness.seeding import EVAL_SEED_OFFSET, seed_everything

CURVE_COLUMNS = ["step", "wall_time_s", "eval_return_mean", "eval_return_std", "eval_ep_len_mean"]
PROGRESS_INTERVAL_S = 2.0
STOP_HOOK_ENV = "AZIZ_TEST_STOP"
STOP_ACTIONS = ("exit", "raise", "hold", "term")
STOP_MARKER = ".stop-hook.json"
STOP_RELEASE = ".stop-hook.release"
STOP_EXIT_CODE = 75
BEST_NORMALIZE_FILE = "best_model_vecnormalize.pkl"


def make_env(env_id: str, env_kwargs: dict[str, Any], max_episode_steps: int | None = None, entry_point: str | None = None):
    """One gymnasium env (not vectorised), for analyses that step an env themselves."""
    return _env_factory(env_id, env_kwargs, max_episode_steps, entry_point)()


def eval_env_kwargs(cfg: dict[str, Any]) -> dict[str, Any]:
    """The evaluation envs' kwargs: the job's ``env_kwargs`` with the profile's ``eval_env_kwargs`` merged
    over them (e.g. a share of training resets from a grasped state switched off: evaluation always starts
    where the task starts)."""
    return merge_kwargs(cfg["env_kwargs"], cfg.get("eval_env_kwargs") or {})


def _env_factory(env_id: str, env_kwargs: dict[str, Any], max_episode_steps: int | None, entry_point: str | None):
    """A function that makes the env: the project's envs registered, ``entry_point`` registered under ``env_id``
    when given, gymnasium's notices about v4 being out of date silenced."""
    import gymnasium as gym

    import envs  # noqa: F401  registers the project's own environments

    if entry_point is not None and env_id not in gym.registry:
        gym.register(id=env_id, entry_point=entry_point)
    kwargs = dict(env_kwargs)
    if max_episode_steps is not None:
        kwargs["max_episode_steps"] = int(max_episode_steps)

    def make():
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*is out of date.*")
            warnings.filterwarnings("ignore", category=DeprecationWarning)
            return gym.make(env_id, **kwargs)

    return make


def make_vec_env(env_id: str, env_kwargs: dict[str, Any], seed: int, n_envs: int = 1, max_episode_steps: int | None = None,
                 entry_point: str | None = None):
    """A Monitor-wrapped DummyVecEnv of ``n_envs`` copies, seeded ``seed, seed+1, ...``."""
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env

    return sb3_make_vec_env(_env_factory(env_id, env_kwargs, max_episode_steps, entry_point), n_envs=n_envs, seed=seed)


def summarise_episode_info(finals: list[dict[str, Any]], keys: list[str]) -> dict[str, float]:
    """Episode-end info values as curve columns: numbers (and booleans) averaged into
    ``eval_<key>``, strings counted into fractions ``eval_<key>=<value>`` (e.g. termination causes)."""
    out: dict[str, float] = {}
    if not finals:
        return out
    for key in keys:
        values = [f[key] for f in finals if key in f]
        if not values:
            continue
        if all(isinstance(v, (bool, int, float, np.number, np.bool_)) for v in values):
            out[f"eval_{key}"] = float(np.mean([float(v) for v in values]))
        else:
            for v in sorted({str(v) for v in values}):
                out[f"eval_{key}={v}"] = sum(str(x) == v for x in values) / len(finals)
    return out


def _stop_hook_spec() -> list[tuple[str, int, str]] | None:
    spec = os.environ.get(STOP_HOOK_ENV)
    if not spec:
        return None
    out = []
    for one in spec.split(","):
        try:
            algorithm, at, action = one.split(":")
            at_step = int(at)
        except ValueError:
            raise ValueError(f"{STOP_HOOK_ENV}={spec!r}: expected <algorithm>:<step>:<action>[,...]") from None
        if action not in STOP_ACTIONS:
            raise ValueError(f"{STOP_HOOK_ENV}={spec!r}: unknown action {action!r} (accepted: {', '.join(STOP_ACTIONS)})")
        out.append((algorithm, at_step, action))
    return out


def stop_hook(run: RLRun, step: int, at_checkpoint: bool = True) -> None:
    """The test hook :data:`STOP_HOOK_ENV`: ``<algorithm>:<step>:<action>`` (several separated by
    commas) makes that algorithm's jobs (``*``: every job's) stop themselves once per record (a retry
    or a rerun goes on). ``exit``,
    ``raise`` and ``hold`` act right after the first checkpoint at or past ``step``: ``exit`` ends the
    process as a kill would, ``raise`` fails the job, ``hold`` waits until the test writes
    :data:`STOP_RELEASE` into the record, the process is asked to stop, or it is killed. ``term``
    acts at the first env step at or past ``step``: the job sends itself SIGTERM, as a sweep's stop
    would. Tests interrupt a job at a known point this way instead of timing a kill from outside."""
    for spec in run.stop_spec or []:
        _stop_hook_one(run, step, at_checkpoint, spec)


def _stop_hook_one(run: RLRun, step: int, at_checkpoint: bool, spec: tuple[str, int, str]) -> None:
    algorithm, at_step, action = spec
    if algorithm not in ("*", run.job.algorithm) or step < at_step or (action == "term") == at_checkpoint:
        return
    marker = run.rec.path / STOP_MARKER
    if marker.exists():
        return
    write_json_atomic(marker, {"step": int(step), "action": action, "pid": os.getpid()})
    if action == "term":
        os.kill(os.getpid(), signal.SIGTERM)
    elif action == "exit":
        os._exit(STOP_EXIT_CODE)
    elif action == "raise":
        raise RuntimeError(f"{STOP_HOOK_ENV}: stopped at step {step}")
    else:
        while not (run.rec.path / STOP_RELEASE).exists() and stopping.requested() is None:
            time.sleep(0.2)


def _callback_class():
    from stable_baselines3.common.callbacks import BaseCallback

    class HarnessCallback(BaseCallback):
        """Evaluates, keeps the best model, checkpoints and reports progress, on env-step counts."""

        def __init__(self, runner: RLRun):
            super().__init__(verbose=0)
            self.runner = runner
            self.train_metrics: dict[str, float] = {}

        def _on_step(self) -> bool:
            run = self.runner
            for key, value in self.model.logger.name_to_value.items():
                if key.startswith("train/"):
                    self.train_metrics[key] = float(value)
            step = self.num_timesteps
            if step >= run.next_eval:
                run.evaluate(self.model, step, self.train_metrics)
                while run.next_eval <= step:
                    run.next_eval += run.cfg["eval_freq"]
            run.report_progress(step)
            stop_hook(run, step, at_checkpoint=False)
            return True

        def _on_rollout_start(self) -> None:
            # Checkpoints are taken between rollouts, where the model is whole: every transition
            # collected so far is stored and trained on (off-policy: after each ``train_freq``
            # chunk's gradient steps; on-policy: after the update on the last rollout, so a
            # resumed PPO job keeps its rollout boundaries and ends at the same step count).
            run = self.runner
            step = self.num_timesteps
            if step >= run.next_checkpoint:
                run.checkpoint(self.model, step)
                stop_hook(run, step)
            signum = stopping.requested()
            if signum is not None:  # asked to stop: here, where the model is whole
                run.checkpoint(self.model, step)
                raise stopping.JobStopped(signum, step)

    return HarnessCallback


class RLRun:
    """The state of one RL job while it runs."""

    def __init__(self, job, rec: Record):
        self.job = job
        self.rec = rec
        self.cfg = job.config
        self.rows: list[dict[str, Any]] = []
        self.best_mean = -np.inf
        self.best_step: int | None = None
        self.wall_offset = 0.0
        self.t0 = time.perf_counter()
        self.next_eval = self.cfg["eval_freq"]
        self.next_checkpoint = self.cfg["checkpoint_freq"]
        self._last_progress = 0.0
        self.eval_env = None
        self.resumed_from: int | None = None
        self.off_policy = False
        self.normalized = bool(self.cfg.get("normalize"))
        self.stop_spec = _stop_hook_spec()
        self.checkpoint_step: int | None = None  # the step of the newest checkpoint (this attempt's or the resumed one)

    # -- bookkeeping -------------------------------------------------------------------------
    def wall_time(self) -> float:
        return self.wall_offset + (time.perf_counter() - self.t0)

    def report_progress(self, step: int, force: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - self._last_progress < PROGRESS_INTERVAL_S:
            return
        self._last_progress = now
        last = self.rows[-1]["eval_return_mean"] if self.rows else None
        write_json_atomic(
            self.rec.progress_path,
            {"step": int(step), "total": int(self.cfg["total_timesteps"]), "wall_time_s": self.wall_time(),
             "last_eval_return": last, "pid": os.getpid(),
             # this attempt alone, for its rate: it started at resumed_from_step (0 unless resumed)
             "resumed_from_step": int(self.resumed_from or 0), "attempt_wall_time_s": time.perf_counter() - self.t0},
        )

    def evaluate(self, model, step: int, train_metrics: dict[str, float] | None = None) -> None:
        from stable_baselines3.common.evaluation import evaluate_policy
        from stable_baselines3.common.vec_env import sync_envs_normalization

        keys = self.cfg.get("episode_info") or []
        finals: list[dict[str, Any]] = []

        def grab(local_vars, _globals):  # the info dict at the end of each evaluation episode
            if keys and local_vars["dones"][local_vars["i"]]:
                finals.append(dict(local_vars["infos"][local_vars["i"]]))

        if self.normalized:  # the statistics the policy was trained on
            sync_envs_normalization(model.get_env(), self.eval_env)
        returns, lengths = evaluate_policy(
            model, self.eval_env, n_eval_episodes=self.cfg["n_eval_episodes"], deterministic=True,
            return_episode_rewards=True, warn=False, callback=grab if keys else None,
        )
        row: dict[str, Any] = {
            "step": int(step),
            "wall_time_s": self.wall_time(),
            "eval_return_mean": float(np.mean(returns)),
            "eval_return_std": float(np.std(returns)),
            "eval_ep_len_mean": float(np.mean(lengths)),
        }
        row.update(summarise_episode_info(finals[: self.cfg["n_eval_episodes"]], keys))
        row.update(self.run_hooks(model, step))
        row.update(train_metrics or {})
        self.rows.append(row)
        write_csv_atomic(self.rec.curve_path, self.rows, self._columns())
        if row["eval_return_mean"] > self.best_mean:
            self.best_mean = row["eval_return_mean"]
            self.best_step = int(step)
            tmp = self.rec.path / ".best_model.tmp.zip"
            model.save(tmp)
            if self.normalized:
                stats = self.rec.path / f".{BEST_NORMALIZE_FILE}.tmp"
                model.get_env().save(stats)
                os.replace(stats, self.rec.path / BEST_NORMALIZE_FILE)
            os.replace(tmp, self.rec.best_model_path)
        self.report_progress(step, force=True)

    def run_hooks(self, model, step: int) -> dict[str, float]:
        """Profile ``eval_hooks`` (``module:function``), every ``eval_hook_every``-th evaluation:
        ``fn(model, hook_ctx) -> {name: number}``, added to the curve row as ``hook/<name>``."""
        hooks = self.cfg.get("eval_hooks") or []
        # the evaluation's index from its step, so that a resumed run keeps the same cadence
        index = max(int(step) // int(self.cfg["eval_freq"]), 1)
        if not hooks or (index - 1) % int(self.cfg.get("eval_hook_every") or 1):
            return {}
        cfg = self.cfg
        hook_ctx = {
            "make_env": lambda: make_env(cfg["env_id"], eval_env_kwargs(cfg), cfg.get("max_episode_steps"), cfg.get("env_entry_point")),
            "seed": self.job.seed + 3 * EVAL_SEED_OFFSET + int(step),
            "step": int(step), "record": self.rec.path, "config": cfg,
        }
        out: dict[str, float] = {}
        for path in hooks:
            for k, v in (import_object(path)(model, hook_ctx) or {}).items():
                out[f"hook/{k}"] = v
        return out

    def _columns(self) -> list[str]:
        cols = list(CURVE_COLUMNS)
        for row in self.rows:
            for k in row:
                if k not in cols:
                    cols.append(k)
        return cols

    def checkpoint(self, model, step: int) -> None:
        """Save model, replay buffer, normalisation and the best model so far at ``step`` (once per step)
        and move the periodic schedule past it: a checkpoint taken on a stop request keeps the schedule
        of the periodic ones.

        Durable: the files are written into a temporary folder and fsynced, the folder renamed to
        ``step_N`` and its parent fsynced, then ``latest.json`` switched to it; a crash at any point
        leaves the previous checkpoints whole. The newest :data:`KEEP_CHECKPOINTS` are kept, so that a
        damaged newest one (see :func:`resume_plan`) still leaves one to resume from."""
        while self.next_checkpoint <= step:
            self.next_checkpoint += self.cfg["checkpoint_freq"]
        if self.checkpoint_step == step:
            return
        root = self.rec.checkpoint_dir
        final = root / f"step_{step}"
        tmp = root / f".step_{step}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        try:
            tmp.mkdir(parents=True)
            model.save(tmp / MODEL_FILE)
            if self.off_policy:
                model.save_replay_buffer(tmp / REPLAY_FILE)
            if self.normalized:
                model.get_env().save(tmp / NORMALIZE_FILE)
            for name in (BEST_MODEL, BEST_NORMALIZE_FILE):  # the best model as of this step, for a resume
                if (self.rec.path / name).exists():
                    shutil.copyfile(self.rec.path / name, tmp / name)
            files = {p.name: p.stat().st_size for p in sorted(tmp.iterdir())}
            write_json_atomic(tmp / "meta.json", {
                "step": int(step), "wall_time_s": self.wall_time(), "best_mean": float(self.best_mean),
                "best_step": self.best_step, "n_rows": len(self.rows),
                "next_eval": self.next_eval, "next_checkpoint": self.next_checkpoint, "files": files,
            })
            fsync_tree(tmp)
            shutil.rmtree(final, ignore_errors=True)
            os.replace(tmp, final)
            fsync_dir(root)
        except BaseException:  # a full disk, a kill signal's exception: leave no half-written folder
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        write_json_atomic(root / LATEST, {"step": int(step), "dir": final.name})
        older = sorted((d for d in root.glob("step_*") if d != final and step_of(d) is not None), key=step_of)
        for old in older[: max(0, len(older) - (KEEP_CHECKPOINTS - 1))]:
            shutil.rmtree(old, ignore_errors=True)
        self.checkpoint_step = int(step)


def _usable_checkpoint(rec: Record) -> tuple[tuple[Path, dict[str, Any]] | None, list[dict[str, str]]]:
    """The checkpoint to resume from (see :func:`resume_plan`), the damaged ones set aside first;
    returns it and what was set aside (``{checkpoint, reason}`` each)."""
    plan = resume_plan(rec)
    for path, why in plan.damaged:
        set_aside_checkpoint(rec, path, why)
    return plan.checkpoint, [{"checkpoint": p.name, "reason": why} for p, why in plan.damaged]


def _restore_best(rec: Record, checkpoint_dir: Path, meta: dict[str, Any]) -> None:
    """Put back the best model as it was at the checkpoint: one saved by the attempt that the resume
    discards (after the checkpoint's step) is not this run's. Checkpoints from before they held the
    best model leave ``best_model.zip`` as it is."""
    for name in (BEST_MODEL, BEST_NORMALIZE_FILE):
        saved, live = checkpoint_dir / name, rec.path / name
        if saved.exists():
            shutil.copyfile(saved, rec.path / f".{name}.restore.tmp")
            os.replace(rec.path / f".{name}.restore.tmp", live)
        elif "files" in meta and live.exists():  # a new checkpoint without one: there was no best model yet
            live.unlink()


def normalized_env(venv, options: dict[str, Any], stats: Path | None, training: bool = True):
    """``venv`` in SB3's VecNormalize with ``options``; ``stats`` (a saved VecNormalize) restores the running
    statistics. An evaluation env (``training=False``) keeps its statistics fixed and returns raw rewards."""
    from stable_baselines3.common.vec_env import VecNormalize

    if stats is not None and stats.exists():
        env = VecNormalize.load(str(stats), venv)
    else:
        env = VecNormalize(venv, **options)
    if not training:
        env.training, env.norm_reward = False, False
    return env


def _record_implementation(rec: Record, implementation: str) -> None:
    """job.json's ``implementation`` set to the kernels the model really has: a checkpoint made before the
    choice existed resumes as ``"eager"``, whatever a fresh model of the class would get."""
    if not rec.job_path.exists():
        return
    meta = read_json(rec.job_path)
    if isinstance(meta, dict) and meta.get("implementation") != implementation:
        write_json_atomic(rec.job_path, {**meta, "implementation": implementation})


def run_rl_job(job, rec: Record, data_dir: str | None = None) -> dict[str, Any]:
    """Train, evaluate and checkpoint one RL job; returns its final metrics."""
    # SB3 (and torch) are imported by the job, not by whoever imports the harness.
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    cfg = job.config
    seed_everything(job.seed, torch_threads=cfg.get("torch_threads", 1))
    cls = algorithm_class(cfg["algo"])
    run = RLRun(job, rec)
    run.off_policy = issubclass(cls, OffPolicyAlgorithm)
    def env_for(seed: int, n: int, evaluation: bool = True):
        kwargs = eval_env_kwargs(cfg) if evaluation else cfg["env_kwargs"]
        return make_vec_env(cfg["env_id"], kwargs, seed, n, cfg.get("max_episode_steps"), cfg.get("env_entry_point"))

    latest, set_aside = _usable_checkpoint(rec)
    run.eval_env = env_for(job.seed + EVAL_SEED_OFFSET, 1)
    if run.normalized:
        run.eval_env = normalized_env(run.eval_env, cfg["normalize"], None, training=False)
    model = None
    while True:
        env = env_for(job.seed, cfg.get("n_envs", 1), evaluation=False)
        try:  # a checkpoint can pass every check and still not load (a hand edit, another SB3)
            if run.normalized:
                env = normalized_env(env, cfg["normalize"], latest[0] / NORMALIZE_FILE if latest else None)
            if latest is not None:
                model = cls.load(latest[0] / MODEL_FILE, env=env, device="cpu")
                if run.off_policy and (latest[0] / REPLAY_FILE).exists():
                    model.load_replay_buffer(latest[0] / REPLAY_FILE)
            break
        except Exception as exc:  # whatever a damaged file raises, the previous checkpoint is tried
            if latest is None:
                raise
            env.close()
            why = f"does not load ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})"
            set_aside.append({"checkpoint": latest[0].name, "reason": why})
            set_aside_checkpoint(rec, latest[0], why)
            latest, more = _usable_checkpoint(rec)
            set_aside.extend(more)
    kwargs = build_kwargs(cfg["hyperparams"], int(np.prod(env.action_space.shape)))
    notes: list[str] = []
    if run.off_policy:
        # A buffer larger than the run never wraps, so capping it at the run's length changes
        # nothing but the memory it takes (and the size of its checkpoints).
        default_size = 1_000_000
        size = kwargs.get("buffer_size", default_size)
        if size > cfg["total_timesteps"]:
            kwargs["buffer_size"] = int(cfg["total_timesteps"])
            notes.append(f"buffer_size {size} capped at total_timesteps {cfg['total_timesteps']} (never wraps)")
    if set_aside:
        notes.append("checkpoints set aside as damaged: " + "; ".join(f"{d['checkpoint']}: {d['reason']}" for d in set_aside))
    if latest is not None:
        checkpoint_dir, meta = latest
        _restore_best(rec, checkpoint_dir, meta)
        # Continue the random streams from somewhere new rather than replaying the first ones.
        model.set_random_seed(job.seed + int(meta["step"]))
        run.rows = [r for r in read_csv(rec.curve_path) if r.get("step") is not None and r["step"] <= meta["step"]]
        run.best_mean = meta["best_mean"]
        run.best_step = meta["best_step"]
        run.wall_offset = meta["wall_time_s"]
        run.next_eval = meta["next_eval"]
        run.next_checkpoint = meta["next_checkpoint"]
        run.resumed_from = int(meta["step"])
        run.checkpoint_step = int(meta["step"])
        write_csv_atomic(rec.curve_path, run.rows, run._columns())
        seed_everything(job.seed + int(meta["step"]), torch_threads=cfg.get("torch_threads", 1))
    else:
        for stale in (rec.curve_path, rec.best_model_path, rec.path / BEST_NORMALIZE_FILE):
            if stale.exists():
                stale.unlink()
        policy = policy_class(cfg["algo"], cfg["policy"]) if ":" in cfg["policy"] else cfg["policy"]
        model = cls(policy, env, seed=job.seed, verbose=0, device="cpu", **kwargs)
    _record_implementation(rec, getattr(model, "implementation", "eager"))

    remaining = cfg["total_timesteps"] - model.num_timesteps
    callback = _callback_class()(run)
    with stopping.checkpoint_on_sigterm():
        if remaining > 0:
            model.learn(total_timesteps=remaining, callback=callback, reset_num_timesteps=False, progress_bar=False)
        steps = int(model.num_timesteps)
        if stopping.requested() is not None:  # asked during the last rollout: keep it, then finish
            run.checkpoint(model, steps)
        return _finish(run, model, env, steps, callback.train_metrics, notes, cls, env_for)


def _finish(run: RLRun, model, env, steps: int, train_metrics: dict[str, float], notes: list[str], cls, env_for) -> dict[str, Any]:
    """The final evaluation, Table 3.3's re-evaluation of the best model and the job's metrics."""
    cfg, rec, job = run.cfg, run.rec, run.job
    if not run.rows or run.rows[-1]["step"] < steps:
        run.evaluate(model, steps, train_metrics)
    train_wall = run.wall_time()

    metrics: dict[str, Any] = {
        "total_timesteps": steps,
        "final_eval_return": run.rows[-1]["eval_return_mean"],
        "best_eval_return": float(run.best_mean),
        "best_eval_step": run.best_step,
        "train_wall_time_s": train_wall,
        "steps_per_s": steps / train_wall if train_wall > 0 else None,
        "resumed_from_step": run.resumed_from,
        # the wall time of the earlier attempts this one resumed from (the checkpoint's), 0 for a fresh run;
        # the runner adds it to this attempt's time for the summary's cumulative ``wall_time_s``
        "resumed_wall_time_s": float(run.wall_offset),
        "n_eval_points": len(run.rows),
        # the kernels of this attempt's training ("eager" for classes without the choice)
        "implementation": getattr(model, "implementation", "eager"),
    }
    n_final = cfg.get("final_eval_episodes", 0)
    if n_final and rec.best_model_path.exists():
        from stable_baselines3.common.evaluation import evaluate_policy

        best = cls.load(rec.best_model_path, device="cpu")
        final_env = env_for(job.seed + 2 * EVAL_SEED_OFFSET, 1)
        if run.normalized:
            final_env = normalized_env(final_env, cfg["normalize"], rec.path / BEST_NORMALIZE_FILE, training=False)
        returns, _ = evaluate_policy(best, final_env, n_eval_episodes=n_final, deterministic=True, return_episode_rewards=True, warn=False)
        metrics["best_model_eval_mean"] = float(np.mean(returns))
        metrics["best_model_eval_std"] = float(np.std(returns))
        metrics["best_model_eval_episodes"] = int(n_final)
        final_env.close()
    if notes:
        metrics["notes"] = notes
    run.report_progress(steps, force=True)
    env.close()
    run.eval_env.close()
    # The job is complete: its checkpoints are no longer needed to resume it.
    shutil.rmtree(rec.checkpoint_dir, ignore_errors=True)
    return metrics
