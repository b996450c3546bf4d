"""Published results of peer implementations (rl-zoo, CleanRL, Tianshou), as context beside ours.

The numbers live in ``peers.yaml`` with their source (repository, file, commit) and protocol; they are
not runs of this project, differ from the thesis's protocol (env versions, budgets, seeds, statistic)
and are shown in a section of their own, never mixed into our tables or verdicts.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from harness.report import Artefact, ReportContext

FILE = Path(__file__).with_name("peers.yaml")
ID = "Peers"
TASKS = ("Hopper", "Ant", "HalfCheetah", "Walker2d", "Humanoid")


def load(path: Path = FILE) -> dict:
    if not path.exists():
        return {}
    data = yaml.safe_load(path.read_text()) or {}
    return data.get("sources") or {}


def _task(env: str) -> str | None:
    return next((t for t in TASKS if str(env).startswith(t)), None)


def build(ctx: ReportContext) -> Artefact:
    sources = load()
    title = "Published results of peer implementations (context, not our runs)"
    if not sources:
        return Artefact(ID, title, "missing", thesis="(not in the thesis)", markdown="No `peers.yaml` next to this module.")
    parts = ["These numbers were **not** produced by this project. Each comes with its source and protocol; env "
             "versions, budgets, seeds and statistics differ from the thesis's and from ours, so they place our curves "
             "and the thesis's in context and enter no verdict.", ""]
    n = 0
    for key, src in sources.items():
        results = [r for r in (src.get("results") or []) if _task(r.get("env", ""))]
        if not results:
            continue
        where = f"{src.get('repository', '?')}, `{src.get('path', '?')}`"
        if src.get("commit") and src["commit"] != "unknown":
            where += f" at `{str(src['commit'])[:10]}`"
        parts += [f"**{src.get('title', key)}** ({where}). Protocol: {src.get('protocol', 'not stated')}", ""]
        parts += ["| algorithm | env | mean | std | steps | notes |", "|---|---|---|---|---|---|"]
        for r in sorted(results, key=lambda r: (TASKS.index(_task(r["env"])), str(r.get("algo")))):
            std = r.get("std")
            notes = ", ".join(f"{k} {v}" for k, v in r.items() if k not in ("algo", "env", "mean", "std", "n_timesteps"))
            parts.append(f"| {r.get('algo')} | {r.get('env')} | {r.get('mean')} | {'' if std is None else std} | "
                         f"{r.get('n_timesteps', '')} | {notes} |")
            n += 1
        parts.append("")
    return Artefact(ID, title, "generated" if n else "missing", thesis="(not in the thesis)",
                    ours=f"{n} published entries from {len(sources)} source(s)", budget="their own", markdown="\n".join(parts))
