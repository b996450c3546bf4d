"""From records to tables: pandas summaries (mean ± std, as the thesis reports) and rliable.

rliable's estimates use a stratified bootstrap over runs; every function here takes ``reps`` and
``seed`` explicitly so that a rebuilt report shows the same intervals. Scores are normalised with
reference values that a chapter's config writes down (``normalisation``), because MuJoCo has no
standard normalisation.
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.records import Record, read_csv, read_json, record_folders, stale_folders
from harness.versions import recorded_probe

DEFAULT_REPS = 2000
DEFAULT_SEED = 0


_CURRENT_CACHE: dict[tuple, frozenset[str]] = {}


def current_job_folders(profile: str, chapter: str) -> frozenset[str] | None:
    """``<experiment>/<folder>`` of every job the chapter's config defines at ``profile`` now, or
    ``None`` for a chapter without a config (its records are taken as they are). Cached per config
    file and its modification time: a report reads records many times."""
    from harness.config import chapter_dir, chapters, load_chapter, resolve_jobs

    if chapter not in chapters():
        return None
    path = chapter_dir(chapter) / "config.yaml"
    st = path.stat()
    key = (str(path), st.st_mtime_ns, st.st_size, profile)
    if key not in _CURRENT_CACHE:
        cfg = load_chapter(chapter)
        names = {f"{job.experiment}/{job.name}" for exp, spec in cfg["experiments"].items()
                 if profile in (spec.get("profiles") or {}) for job in resolve_jobs(cfg, exp, profile)}
        _CURRENT_CACHE[key] = frozenset(names)
    return _CURRENT_CACHE[key]


def record_dirs(results_root: Path, profile: str, chapter: str, experiment: str | None = None) -> list[Path]:
    """The record folders of the profile's current jobs (stale records of other configs left out,
    see :func:`stale_record_dirs`)."""
    base = Path(results_root) / profile / chapter
    current = current_job_folders(profile, chapter)
    dirs = record_folders(base, f"{experiment}/*" if experiment else "*/*")
    if current is None:
        return dirs
    return [d for d in dirs if f"{d.parent.name}/{d.name}" in current]


def stale_record_dirs(results_root: Path, profile: str, chapter: str, experiment: str | None = None) -> list[Path]:
    """Record folders that are no current job's (another config's, or of a job the profile no longer
    has): listed by status and the report, never read for a number."""
    current = current_job_folders(profile, chapter)
    if current is None:
        return []
    base = Path(results_root) / profile / chapter
    return stale_folders(results_root, profile, chapter, {base / name for name in current}, experiment)


def _identity(rec: Record) -> dict[str, Any]:
    """The record's summary, else its job.json, else what its folder name says
    (``<algorithm>__<env>__seed<N>__<hash>``): a corrupt or half-written record is still listed."""
    meta = rec.summary()
    if meta is None and rec.job_path.exists():
        try:
            job = read_json(rec.job_path)
            meta = job if isinstance(job, dict) else None
        except (OSError, ValueError):
            meta = None
    if meta is None:
        parts = rec.path.name.split("__")
        meta = {"experiment": rec.path.parent.name}
        if len(parts) == 4 and parts[2].startswith("seed") and parts[2][4:].isdigit():
            meta.update(algorithm=parts[0], env=parts[1], seed=int(parts[2][4:]), config_hash=parts[3])
    return meta


def _job_wall_time(meta: dict[str, Any]) -> float | None:
    """A record's whole wall time [s], earlier attempts included.

    Records written before summaries carried the cumulative time hold the last attempt's time in
    ``wall_time_s``; an RL record's ``train_wall_time_s`` (training and evaluations up to the end,
    resumed attempts included) is then the better of the two. For newer records the summary's is
    never less, so the larger of the two is right for both.
    """
    wall = meta.get("wall_time_s")
    train = (meta.get("metrics") or {}).get("train_wall_time_s")
    values = [float(v) for v in (wall, train) if isinstance(v, (int, float)) and not isinstance(v, bool)]
    return max(values) if values else None


def machine_name(meta: dict[str, Any]) -> str | None:
    """The record's machine as its CPU model and clock (``host.cpu_model``, ``host.cpu_mhz``), e.g.
    ``"AMD EPYC at 2596 MHz"``; None when the summary holds neither. Hostnames say nothing here: every
    session's machine is called the same."""
    host = meta.get("host")
    if not isinstance(host, dict):
        return None
    model, mhz = host.get("cpu_model"), host.get("cpu_mhz")
    clock = f"{mhz:.0f} MHz" if isinstance(mhz, (int, float)) and not isinstance(mhz, bool) and mhz > 0 else None
    if not model and not clock:
        return None
    return " at ".join(str(x) for x in (model or "unknown CPU", clock) if x)


def load_records(results_root: Path, profile: str, chapter: str, experiment: str | None = None) -> pd.DataFrame:
    """One row per record folder: identity, state, status, error, wall time and flattened metrics."""
    rows = []
    for d in record_dirs(results_root, profile, chapter, experiment):
        rec = Record(d)
        state = rec.state()
        meta = _identity(rec)
        row: dict[str, Any] = {
            "experiment": meta.get("experiment", d.parent.name),
            "algorithm": meta.get("algorithm"),
            "env": meta.get("env"),
            "seed": meta.get("seed"),
            "config_hash": meta.get("config_hash"),
            "state": state,
            "error": meta.get("error"),
            "wall_time_s": _job_wall_time(meta),
            "git_commit": meta.get("git_commit"),
            # how fast the machine was when the (last) attempt started; None before records held it
            "cpu_probe_s": recorded_probe(meta),
            # which machine: the probe is compared within and between these (see harness.report.machine_speed)
            "machine": machine_name(meta),
            # the kernels that trained it (metrics, below, say the last attempt's): records from before
            # the choice existed were all eager
            "implementation": meta.get("implementation") or "eager",
            "path": str(d),
        }
        for k, v in (meta.get("metrics") or {}).items():
            if np.isscalar(v) or v is None:
                row[k] = v
        rows.append(row)
    return pd.DataFrame(rows)


def load_curves(results_root: Path, profile: str, chapter: str, experiment: str | None = None,
                complete_only: bool = False) -> pd.DataFrame:
    """Long table of evaluation curves: one row per (record, evaluation point)."""
    frames = []
    for d in record_dirs(results_root, profile, chapter, experiment):
        rec = Record(d)
        if rec.state() == "corrupt" or (complete_only and rec.state() != "complete"):
            continue
        rows = read_csv(rec.curve_path)
        if not rows:
            continue
        meta = _identity(rec)
        df = pd.DataFrame(rows)
        for key in ("experiment", "algorithm", "env", "seed"):
            df[key] = meta[key]
        df["state"] = rec.state()
        frames.append(df)
    if not frames:
        return pd.DataFrame()
    # A column that is empty in one curve (a metric that record never logged) is left out of that
    # frame before concatenating, as pandas asks, and every column comes back in its first-seen order.
    columns = list(dict.fromkeys(c for f in frames for c in f.columns))
    return pd.concat([f.dropna(axis=1, how="all") for f in frames], ignore_index=True).reindex(columns=columns)


def mean_std_table(df: pd.DataFrame, metric: str, rows: str = "env", cols: str = "algorithm",
                   fmt: str = "{:.0f}") -> pd.DataFrame:
    """``mean ± std (n)`` per (rows, cols) over seeds, like the thesis's tables."""
    if df.empty or metric not in df:
        return pd.DataFrame()
    g = df.dropna(subset=[metric]).groupby([rows, cols])[metric]
    stats = g.agg(["mean", "std", "count"]).reset_index()

    def cell(r):
        std = 0.0 if pd.isna(r["std"]) else r["std"]
        return f"{fmt.format(r['mean'])} ± {fmt.format(std)} ({int(r['count'])})"

    stats["cell"] = stats.apply(cell, axis=1)
    return stats.pivot(index=rows, columns=cols, values="cell")


def normalise(score: float | np.ndarray, low: float, high: float) -> float | np.ndarray:
    """(score − low) / (high − low): 0 at the lower reference, 1 at the upper one."""
    if high == low:
        raise ValueError(f"normalisation references are equal ({low}); cannot normalise")
    return (np.asarray(score, dtype=float) - low) / (high - low)


def score_matrices(df: pd.DataFrame, metric: str, algorithms: Iterable[str], envs: list[str],
                   low: dict[str, float], high: dict[str, float]) -> dict[str, np.ndarray]:
    """algorithm → normalised scores of shape (runs, tasks), runs being the seeds every task has.

    Algorithms without a score on every task are left out (rliable needs a full matrix).
    """
    out: dict[str, np.ndarray] = {}
    if df.empty:
        return out
    for algo in algorithms:
        sub = df[(df["algorithm"] == algo) & df[metric].notna()] if metric in df else df.iloc[0:0]
        seeds_per_env = [set(sub[sub["env"] == e]["seed"]) for e in envs]
        if not seeds_per_env or not all(seeds_per_env):
            continue
        seeds = sorted(set.intersection(*seeds_per_env))
        if not seeds:
            continue
        mat = np.empty((len(seeds), len(envs)))
        for j, env in enumerate(envs):
            by_seed = sub[sub["env"] == env].groupby("seed")[metric].mean()
            mat[:, j] = normalise(by_seed.loc[seeds].to_numpy(), low[env], high[env])
        out[algo] = mat
    return out


def _rs(seed: int) -> np.random.RandomState:
    return np.random.RandomState(seed)


@contextlib.contextmanager
def _bootstrap_rng(seed: int):
    """Seed NumPy's global RNG for the duration of an rliable call, then restore it.

    rliable 1.2.0's ``StratifiedBootstrap.update_indices`` draws from ``np.random.choice`` (the
    global RNG) and so ignores the ``random_state`` it is given; seeding the global RNG is what
    makes its intervals reproducible. Its ``FutureWarning`` from arch is silenced here too.
    """
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            yield
    finally:
        np.random.set_state(state)


def iqm(x: np.ndarray, axis: int | None = None) -> np.ndarray:
    """Interquartile mean: the 25 %-trimmed mean, as ``scipy.stats.trim_mean(x, 0.25)`` (which rliable
    uses), written with a sort so that it is cheap inside a bootstrap."""
    x = np.asarray(x, dtype=float)
    if axis is None:
        x, axis = x.reshape(-1), 0
    x = np.sort(x, axis=axis)
    n = x.shape[axis]
    cut = int(0.25 * n)
    return np.take(x, np.arange(cut, n - cut), axis=axis).mean(axis=axis)


def _aggregates(x: np.ndarray) -> np.ndarray:
    """Median, IQM, mean and optimality gap (γ = 1) of a (runs × tasks) score matrix, as rliable defines them."""
    median = np.median(np.mean(x, axis=0))  # rliable: median of per-task mean scores
    return np.array([median, iqm(x), np.mean(x), 1.0 - np.mean(np.minimum(x, 1.0))])


def aggregate_intervals(scores: dict[str, np.ndarray], reps: int = DEFAULT_REPS, seed: int = DEFAULT_SEED):
    """IQM, mean, median and optimality gap with stratified-bootstrap 95 % intervals.

    Returns (point estimates, intervals, metric names): ``point[algo]`` has one value per metric,
    ``intervals[algo]`` shape (2, n_metrics).
    """
    from rliable import library as rly

    names = ["Median", "IQM", "Mean", "Optimality Gap"]
    with _bootstrap_rng(seed):
        point, ci = rly.get_interval_estimates(scores, _aggregates, reps=reps, random_state=_rs(seed))
    return point, ci, names


def probability_of_improvement_score(scores_x: np.ndarray, scores_y: np.ndarray) -> float:
    """P(X > Y) + ½ P(X = Y) per task, averaged over tasks (runs × tasks inputs).

    The same quantity as rliable's ``metrics.probability_of_improvement`` (the Mann–Whitney U
    statistic over n_x·n_y), vectorised so that thousands of bootstrap repetitions stay cheap.
    """
    x = np.asarray(scores_x, dtype=float)[:, None, :]
    y = np.asarray(scores_y, dtype=float)[None, :, :]
    return float(np.mean((x > y).mean(axis=(0, 1)) + 0.5 * (x == y).mean(axis=(0, 1))))


def probability_of_improvement(scores: dict[str, np.ndarray], pairs: list[tuple[str, str]],
                               reps: int = DEFAULT_REPS, seed: int = DEFAULT_SEED):
    """P(X > Y) averaged over tasks, with a 95 % interval, for each (X, Y) in ``pairs``.

    Returns (point[key], interval[key]) with ``key = "X,Y"``, point a float, interval (lo, hi).
    """
    from rliable import library as rly

    data = {f"{x},{y}": (scores[x], scores[y]) for x, y in pairs if x in scores and y in scores}
    if not data:
        return {}, {}
    with _bootstrap_rng(seed):
        point, ci = rly.get_interval_estimates(data, probability_of_improvement_score, reps=reps, random_state=_rs(seed))
    return ({k: float(np.ravel(v)[0]) for k, v in point.items()},
            {k: tuple(float(b) for b in np.ravel(v)[:2]) for k, v in ci.items()})


def performance_profiles(scores: dict[str, np.ndarray], taus: np.ndarray, reps: int = DEFAULT_REPS,
                         seed: int = DEFAULT_SEED):
    """Fraction of runs with normalised score > τ, for each τ, with 95 % intervals."""
    from rliable import library as rly

    taus = np.asarray(taus, dtype=float)

    def profile(x):
        return (np.asarray(x)[..., None] > taus).reshape(-1, taus.size).mean(axis=0)

    with _bootstrap_rng(seed):
        return rly.get_interval_estimates(scores, profile, reps=reps, random_state=_rs(seed))


def sample_efficiency(curves: pd.DataFrame, algorithms: Iterable[str], envs: list[str], low: dict[str, float],
                      high: dict[str, float], metric: str = "eval_return_mean", n_points: int = 20,
                      reps: int = DEFAULT_REPS, seed: int = DEFAULT_SEED):
    """IQM of normalised scores across runs and tasks at common steps, with 95 % intervals.

    Curves are interpolated onto a shared grid of steps up to the shortest run.
    Returns (steps, point[algo] of shape (n_points,), intervals[algo] of shape (2, n_points)).
    """
    from rliable import library as rly

    if curves.empty:
        return np.array([]), {}, {}
    sub = curves[curves["env"].isin(envs) & curves["algorithm"].isin(list(algorithms))]
    if sub.empty:
        return np.array([]), {}, {}
    max_step = sub.groupby(["algorithm", "env", "seed"])["step"].max().min()
    min_step = sub["step"].min()
    steps = np.linspace(min_step, max_step, n_points) if max_step > min_step else np.array([max_step])
    data: dict[str, np.ndarray] = {}
    for algo in algorithms:
        a = sub[sub["algorithm"] == algo]
        seeds_per_env = [set(a[a["env"] == e]["seed"]) for e in envs]
        if not all(seeds_per_env):
            continue
        seeds = sorted(set.intersection(*seeds_per_env))
        if not seeds:
            continue
        arr = np.empty((len(seeds), len(envs), len(steps)))
        for i, s in enumerate(seeds):
            for j, e in enumerate(envs):
                c = a[(a["env"] == e) & (a["seed"] == s)].sort_values("step")
                arr[i, j] = normalise(np.interp(steps, c["step"], c[metric]), low[e], high[e])
        data[algo] = arr

    def iqm_over_steps(x):  # IQM over runs × tasks at every step at once
        return iqm(x.reshape(-1, x.shape[-1]), axis=0)

    if not data:
        return steps, {}, {}
    with _bootstrap_rng(seed):
        point, ci = rly.get_interval_estimates(data, iqm_over_steps, reps=reps, random_state=_rs(seed))
    return steps, point, ci
