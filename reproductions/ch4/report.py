"""Chapter 4 report: every figure id of the chapter (and Fig 2.1, which chapter 4 uses), the termination
causes of Section 2.1.4.2 and the smoothness of Section 4.3, from records only (the renders need no records)."""

from __future__ import annotations

from pathlib import Path

from harness import plotting
from harness.report import Artefact, ReportContext, computed_once, drawn_by
from reproductions.ch4 import (
    env_speed,
    fig_2_1_4_1_4_2,
    fig_4_3_4_4,
    narrowness,
    search,
    smoothness,
    termination,
    why_no_learning,
)

GLANCE = ("PPO-IK solves the task sooner", "PPO-IK moves more smoothly")  # shown in the README
HEADLINE = "Fig 4.3"  # drawn under the report's Answers: PPO-IK against PPO over wall-clock time

NOTES = """
- **What is reduced or missing.** (1) The thesis gives no numbers for chapter 4: Figures 4.3 and 4.4 are graphs
  taken from its reference [93] (a master's thesis not available here), so every "thesis" entry above is the
  text's qualitative claim, and no value of ours can be set beside a thesis value. (2) The thesis's environment,
  reward weights, hyperparameters and budgets are not published: the scene (`envs/panda/pick_place.py`), the
  shaped reward's weights and every hyperparameter are ours (`config.yaml` names the source of each). (3) Budget:
  the thesis plots hours per run; `quick` gives each run minutes (the budget column gives the hours each run
  actually took) and 3 seeds (the thesis: 5 runs), so "converges" and "solves the task" cannot be expected at
  `quick`; `smoke` runs a few steps and one seed and
  decides nothing. (4) Figure 4.2 is a generic illustration in the thesis; ours is a stand-in (the Panda's own DH
  frames). (5) The smoothness and termination analyses have no thesis figure; the thesis states them in words
  only, and "smoothness" has no measure there, so the measures are ours.
- **Profiles.** `smoke` checks the pipeline (a few steps per job; its numbers say nothing); `quick` sizes every
  job for about 12-13 minutes of wall-clock time on a 2-core machine at the throughputs measured in
  `config.yaml` (3 seeds, ~1.6-2 h for the chapter; a job's time depends on the machine's load and on how many
  unreachable targets the IK policies ask for, and the committed quick runs took 5-11 minutes each); `full` gives each job 10× the quick steps,
  5 seeds as in the thesis.
- **Equal wall-clock time.** One RL-IK step is a whole planned move (about 1000 physics steps), a joint-control
  step 12 physics steps; each variant is its own experiment so that its step budget fills about the same time.
  Wall-clock time includes the periodic evaluations (the harness records no split); both variants evaluate
  about 10 times per run.
- **Rewards.** Figures 4.3/4.4 and the smoothness use the shaped reward of Section 4.4 (our weights,
  `envs/panda/reward.py: ShapedReward`, which says how each factor of the section's list is read). Two
  readings of "successfully gripping the target object" are offered: a bonus once the cube is held off the
  table (`grasp_bonus`, the quick profile's only one) and a bonus when the gripper first closes on it
  (`grip_bonus`); "alignment" is the progress of the gripper's orientation towards a top-down grasp
  (`align_gain`). The last two are 0 unless a profile or a search trial sets them; in the joint env the per-action time cost is scaled by 8/400 so
  that an episode costs the same as in RL-IK (with the RL-IK value a crash would be cheaper than living, which
  would teach the joint agent suicide). A third option, `violation_forfeit`, takes the episode's progress terms
  back when a move ends in a collision or time-out (1: all of it, potential-based shaping with a zero potential
  at a crash): without it a crash beside the cube keeps the approach it paid for, and where a setting's
  collision penalty is smaller than that, crashing pays (the envs labelled "progress forfeited on a crash" set
  it to 1). "Moving it towards the target location" is read two ways: by default the transport term pays for
  the decrease of the cube's straight-line distance to the tray, but that line runs through the wall, so
  lifting the cube over the wall first costs reward and carrying it low towards the wall pays until it hits
  the wall; `transport_path: over_wall` (the envs labelled "transport measured over the wall") measures the
  shortest way over the wall's crest instead, and pays for every move of the scripted solution's carry. The
  naive reward is the formula of Section 2.1.4.2 with c = 10.
- **The cube's start.** The thesis does not say whether its object starts in the same place every episode
  (Figure 2.1 shows one scene). Both readings are offered: by default the cube's position and heading are drawn
  at every reset from a region (x 0.40-0.60 m, y -0.30 to -0.15 m, yaw ±45°), so the policy has to read the
  cube's pose from the observation and place the gripper within about a centimetre of it; with
  `start_region: 0` (the envs labelled "fixed start") it starts at the region's centre every time, and a fixed
  sequence of eight poses solves the task. With a fixed start the deterministic evaluation episodes are all
  alike, so a fixed-start success rate is 0 or 1 per evaluation.
- **Verdicts** are computed from the records by `reproductions/ch4/common.py` with the harness's rules
  (`harness/verdicts.py`): a run's value at a horizon is the mean of its last 3 evaluations; the effect is the
  difference of the variants' means over seeds with Welch's 95 % interval. The arms are compared unpaired
  although they share seed numbers: a seed's network initialisation, exploration noise and cube starts are
  consumed differently by each variant, so seed k of one has no partner in the other, and the TD3 arms have 3
  seeds where the PPO arms have 5. "Supported" or "contradicted" only when the interval excludes 0, "not
  resolved" otherwise (identical runs give no interval); "task-solving" is a success rate of at least 0.5, and
  a claim about it (Fig 4.3's "sooner", Fig 4.4's "neither solves") is "not testable at this budget" when no run
  of Figures 4.3/4.4 reaches it: then "does not solve" cannot be told from "does not solve yet". Every verdict of a reduced profile says "at this budget": the thesis's runs took hours per run, ours
  minutes, with our reward weights.
- **Terminations.** The thesis's "suicide" is a crash into the wall; our IK env also ends an episode when a
  planned move times out (a rule of ours, not the thesis's), and under the naive reward episodes end early
  from the first evaluation on. The verdict therefore reads the crash rate alone, and asks that it rises over
  training (it is learnt) and ends above the shaped reward's.
- **Termination causes and smoothness** are `info` values the environments report at the end of every
  evaluation episode (`episode_info` in the profiles).
"""


def build(ctx: ReportContext) -> tuple[list[Artefact], str]:
    arts: list[Artefact] = []
    # the renders are computed, not read from records: stored with their inputs' fingerprint (the scene's code),
    # so that a redraw on another CPU keeps them byte-identical
    renders = Path(fig_2_1_4_1_4_2.__file__).parents[2] / "envs" / "panda"
    arts += drawn_by(fig_2_1_4_1_4_2, computed_once(ctx, "renders", [fig_2_1_4_1_4_2, plotting, renders],
                                                    lambda: fig_2_1_4_1_4_2.build(ctx)))
    for script in (fig_4_3_4_4, termination, smoothness, narrowness, search, env_speed):
        arts += drawn_by(script, script.build(ctx))
    order = ["Fig 2.1", "Fig 4.1", "Fig 4.2", "Fig 4.3", "Fig 4.4", termination.ID, smoothness.ID, narrowness.ID, search.ID,
             env_speed.ID]
    arts = sorted(arts, key=lambda a: order.index(a.id) if a.id in order else len(order))
    return arts, NOTES.rstrip() + "\n" + why_no_learning.section(ctx)
