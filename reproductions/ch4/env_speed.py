"""How fast the chapter 4 envs execute a move, and where a move's time goes (not in the thesis).

The record is ``env_speed.json`` in the report's folder (else another profile's chapter 4 folder: the envs' speed
does not depend on the profile; the section names the file it read), written by ``python bench/bench_panda.py --record
results/<profile>/ch4/env_speed.json`` (the same measurement as ``make bench``'s, on one machine at one commit;
the record names both). It holds:

* the rates of today's execution against the execution it replaced (``bench/panda_reference.py``) on the
  same moves, measured in alternating rounds, and of the IK env at ``joint_speed`` 2 rad/s;
* how far each variant's moves end from the reference's (0 for the same physics);
* the breakdown: the seconds per step spent in each PyBullet call, the IK iterates and the rest, and in the IK
  env the physics steps of each phase of a move.

stepSimulation's share of a move bounds what any execution of the same physics can gain (the time left if
everything else cost nothing). The figure stacks the breakdown's parts per kind of step.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from harness import plotting
from harness.aggregate import machine_name
from harness.report import Artefact, ReportContext

ID = "Env speed"
TITLE = "Move execution of the chapter 4 envs: today's against the execution it replaced, and where a move's time goes"
RECORD = "env_speed.json"
PHYSICS = "physics (stepSimulation)"
# the breakdown's parts in the order they are drawn (the record's JSON keys are sorted); any other part goes last
PARTS = [PHYSICS, "contact queries", "joint-state reads", "motor commands", "IK iterates (LM)"]
# the variants in the order they are tabled: each env's reference first
VARIANTS = ["IK env, reference", "IK env, current", "IK env, current, joint_speed 2.0", "joint env, reference",
            "joint env, current"]


def _ordered(keys, first: list[str]) -> list[str]:
    keys = list(keys)
    return [k for k in first if k in keys] + sorted(k for k in keys if k not in first)


def _ms(x: float) -> str:
    return f"{1000 * x:.2f} ms"


def _fmt_ratio(x: float) -> str:
    return f"×{x:.2f}"


PROFILES = ("medium", "quick", "full", "smoke")  # where else a report looks for the record, in this order


def record_path(ctx: ReportContext) -> Path | None:
    """The report's own ``env_speed.json``, else another profile's: the envs' speed does not depend on the profile."""
    for profile in (ctx.profile, *(p for p in PROFILES if p != ctx.profile)):
        path = ctx.out_dir / RECORD if profile == ctx.profile else Path(ctx.results_root) / profile / "ch4" / RECORD
        if path.exists():
            return path
    return None


def read_record(ctx: ReportContext) -> dict | None:
    path = record_path(ctx)
    if path is None:
        return None
    try:
        rec = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc}); rerun bench/bench_panda.py --record {path}") from None
    missing = [k for k in ("rates", "ratio", "breakdown", "goal") if k not in rec]
    if missing:
        raise ValueError(f"{path}: lacks {', '.join(missing)}; rerun bench/bench_panda.py --record {path}")
    return rec


def ceiling(part_s: dict[str, float], total_s: float) -> float | None:
    """The largest speed-up any execution of the same physics can give: total time over stepSimulation's."""
    physics = part_s.get(PHYSICS)
    return total_s / physics if physics and physics > 0 else None


def _figure(ctx: ReportContext, rec: dict):
    import matplotlib.pyplot as plt

    names = list(rec["breakdown"])
    parts = _ordered({p for b in rec["breakdown"].values() for p in b["parts_s"]}, PARTS)
    fig, ax = plt.subplots(figsize=(8.4, 1.6 + 0.55 * len(names)))
    left = [0.0] * len(names)
    colours = plt.get_cmap("tab10")
    for j, part in enumerate(parts):
        share = [100 * rec["breakdown"][n]["parts_s"].get(part, 0.0) / rec["breakdown"][n]["seconds_per_step"] for n in names]
        ax.barh(range(len(names)), share, left=left, color=colours(j % 10), label=part)
        left = [a + b for a, b in zip(left, share)]
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels([f"{n}\n({_ms(rec['breakdown'][n]['seconds_per_step'])} a step)" for n in names], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlim(0, 100)
    ax.set_xlabel("share of a step's time [%]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    ax.set_title(f"Where an env step's time goes (bench_panda, {rec.get('date', '?')}, {machine_name(rec) or 'machine unknown'})",
                 fontsize=9)
    return plotting.save(fig, ctx.figures_dir / "env_speed")


def build(ctx: ReportContext) -> Artefact:
    rec = read_record(ctx)
    thesis = "(not in the thesis) the envs made faster without changing the physics: goal ≥ 3× today's moves per second"
    if rec is None:
        return Artefact(ID, TITLE, "not run", thesis=thesis,
                        markdown=f"No `{RECORD}` here: `python bench/bench_panda.py --record "
                                 f"results/{ctx.profile}/ch4/{RECORD}` measures it (about 3 minutes on an idle machine).")
    r, ratio, goal = rec["rates"], rec["ratio"], rec["goal"]
    ends = rec.get("end_difference", {})
    where = ctx.rel(record_path(ctx))
    md = [f"From `{where}`, measured by `bench/bench_panda.py` on {rec.get('date', '?')} at commit `{rec.get('commit') or '?'}`, on "
          f"{machine_name(rec) or 'an unrecorded machine'} (load average {rec.get('load_average', float('nan')):.2f} on "
          f"{(rec.get('host') or {}).get('logical_cpus', '?')} CPUs), {rec.get('rounds', '?')} alternating round(s) of the same "
          f"moves ({rec.get('episodes', '?')} random single moves and 2 scripted episodes a round in the IK env; "
          f"{rec.get('joint_steps', '?')} random control steps in the joint env). `make bench` measures it again on any machine.", "",
          "| variant | rate | × reference | moves end differ from the reference's by at most |", "|---|---|---|---|"]
    for k in _ordered(r, VARIANTS):
        v, d = r[k], ends.get(k)
        diff = (f"{d['max_joint_rad']:.3g} rad, {1000 * d['max_tcp_m']:.3g} mm (TCP)" if d else
                ("— (the reference)" if "reference" in k else "0 (the same physics: `tests/test_panda_speed.py`)"))
        md.append(f"| {k} | {v:.2f} {rec.get('unit', {}).get(k, '')} | {_fmt_ratio(ratio[k])} | {diff} |")
    same = goal.get("same_physics_ratio", ratio.get("IK env, current"))
    md += ["", f"**Goal ≥ {goal['goal_ratio']:g}× the reference's moves per second: {'met' if goal.get('met') else 'not met'}** "
               f"(same physics {_fmt_ratio(same)}; `joint_speed` 2.0, different physics, "
               f"{_fmt_ratio(ratio.get('IK env, current, joint_speed 2.0', float('nan')))}).", ""]
    header = ["stepSimulation" if p == PHYSICS else p for p in PARTS] + ["other Python"]
    rows = ["| step | time a step | " + " | ".join(header) + " | physics steps a step | the same physics at best |",
            "|---" * (len(header) + 4) + "|"]
    bounds = {}
    for name, b in rec["breakdown"].items():
        total, parts = b["seconds_per_step"], b["parts_s"]

        def share(v, total=total):
            return f"{100 * v / total:.0f} %" if v else "—"

        cells = [share(parts.get(p, 0.0)) for p in PARTS] + [share(sum(v for p, v in parts.items() if p not in PARTS))]

        phases = b.get("physics_steps_per_step") or {}
        n = sum(phases.values())
        ph = (f"{n:.0f}: " + ", ".join(f"{k} {100 * v / n:.0f} %" for k, v in phases.items())) if n else "12 (one action)"
        bounds[name] = c = ceiling(parts, total)
        rows.append(f"| {name} | {_ms(total)} | " + " | ".join(cells) + f" | {ph} | {_fmt_ratio(c) if c else '—'} |")
    md += ["Where a step's time goes (the same moves again, every PyBullet call and IK iterate timed apart from the rates; "
           "\"the same physics at best\" is a step's time over its stepSimulation time, what an execution that cost "
           "nothing besides the physics would gain):", ""] + rows
    joint = next((k for k, c in bounds.items() if k.startswith("joint") and c), None) if "joint env, current" in ratio else None
    ik_bound = min((c for k, c in bounds.items() if k.startswith("IK") and c), default=None)
    drive = [b.get("physics_steps_per_step", {}) for k, b in rec["breakdown"].items() if k.startswith("IK")]
    drive_share = [v.get("drive to the IK iterates", 0) / sum(v.values()) for v in drive if v and sum(v.values())]
    md += ["", "How to read it: in the IK env the physics itself takes most of a move"
           + (f", so no execution of the same physics can be more than {_fmt_ratio(ik_bound)} faster than today's "
              f"({_fmt_ratio(ik_bound * same)} the reference's)" if ik_bound else "")
           + (f"; driving the arm along the IK iterates at `joint_speed` makes {100 * min(drive_share):.0f}-{100 * max(drive_share):.0f} % "
              "of a move's physics steps, settling and the gripper the rest" if drive_share else "")
           + f". A ≥ {goal['goal_ratio']:g}× faster move therefore needs fewer physics steps, i.e. other physics: faster joints (`joint_speed`, up to "
           "Franka's 2.175 rad/s, an env option that no profile sets) or a longer time step. Those end moves elsewhere "
           "(the first table's last column), beyond the 1 mm / 1e-3 rad within which a faster execution was to match "
           "today's, so every profile runs the same physics as before."
           + (f" The joint env gained {_fmt_ratio(ratio['joint env, current'])}; its stepSimulation is "
              f"{100 / bounds[joint]:.0f} % of a control step, the rest the Python work around it." if joint else ""), ""]
    files = _figure(ctx, rec)  # the report shows it under the text
    ours = (f"IK env {_fmt_ratio(same)} (same physics; at best {_fmt_ratio(ik_bound) if ik_bound else '—'}), joint env "
            f"{_fmt_ratio(ratio.get('joint env, current', math.nan))}")
    verdict = f"goal ≥ {goal['goal_ratio']:g}×: {'met' if goal.get('met') else 'not met'} at the same physics ({_fmt_ratio(same)})"
    return Artefact(ID, TITLE, "generated", files=files, thesis=thesis, ours=ours, budget="no training",
                    markdown="\n".join(md), verdict=verdict)
