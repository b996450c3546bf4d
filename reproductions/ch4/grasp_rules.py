"""The rules of chapter 4's no-learner grasp and release experiments (issue 37's H8, H9 and H10: ``why_grasp_tilt``,
``why_closed_descent``, ``why_release``), each as written in ``config.yaml`` before its run, read from the
records by :mod:`reproductions.ch4.why_no_learning`'s root-cause section.
"""

from __future__ import annotations

import pandas as pd

from harness.report import md_table


def pct(x: float) -> str:
    return "—" if x is None or x != x else f"{100 * x:.0f} %"


def num(x: float, d: int = 2) -> str:
    return "—" if x is None or x != x else f"{x:.{d}f}"


def flags(cur: pd.DataFrame, cols: tuple[str, ...]) -> pd.DataFrame:
    """``cur`` with boolean columns read as 0/1 (records store them as True/False)."""
    out = cur.copy()
    for c in cols:
        out[c] = out[c].astype(str).str.lower().eq("true").astype(float)
    return out


def tilt_outcome(cur: pd.DataFrame) -> tuple[str, str]:
    """H8's rule (config.yaml, before the run) on ``why_grasp_tilt``'s episodes: (outcome, rates)."""
    if cur.empty:
        return "**not run yet**", ""
    g = flags(cur, ("gripped", "held")).groupby(["axis", "tilt_deg"])[["gripped", "held"]].mean()
    level = [g.loc[(ax, 0.0), "held"] for ax in g.index.get_level_values(0).unique() if (ax, 0.0) in g.index]
    gripped = g[g["gripped"] >= 0.8]
    if level and min(level) >= 0.8 and (gripped["held"] <= 0.2).any():
        outcome = "**confirmed**"
    elif (gripped["held"] >= 0.5).all():
        outcome = "**ruled out**"
    else:
        outcome = "**not resolved**"
    rates = "; ".join(f"{ax}: gripped in {pct(sub['gripped'].min())}–{pct(sub['gripped'].max())}, held after the lift "
                      f"in {pct(sub['held'].min())}–{pct(sub['held'].max())} of the episodes over "
                      f"{sub.index.get_level_values(1).min():+g}° to {sub.index.get_level_values(1).max():+g}°"
                      for ax, sub in g.groupby(level=0))
    return outcome, rates


def descent_outcome(cur: pd.DataFrame) -> tuple[str, list[str]]:
    """H9's rule (config.yaml, before the run) on ``why_closed_descent``'s episodes: (outcome, table lines)."""
    if cur.empty:
        return "**not run yet**", []
    g = flags(cur, ("gripped", "held", "closed_descent")).groupby(["closed_descent", "dz_cm"])[["gripped", "held"]].mean()
    closed = g.loc[1.0] if 1.0 in g.index.get_level_values(0) else g.iloc[0:0]
    open_ok = (0.0, 0.0) in g.index and g.loc[(0.0, 0.0), "held"] >= 0.8
    if open_ok and ((closed["gripped"] >= 0.8) & (closed["held"] <= 0.2)).any():
        outcome = "**confirmed**"
    elif not closed.empty and (closed["gripped"] <= 0.2).all():
        outcome = "**ruled out**"
    else:
        outcome = "**not resolved**"
    heights = sorted(g.index.get_level_values(1).unique())
    rows = [[f"{'closed' if c else 'open'} descent, {what}"] + [pct(g.loc[(c, h), col]) if (c, h) in g.index else "—"
                                                                  for h in heights]
            for c in (1.0, 0.0) for what, col in (("grip stage reached", "gripped"), ("held after the lift", "held"))]
    table = md_table(["H9: gripper before the descent"] + [f"+{h:g} cm" for h in heights], rows)
    return outcome, ["", "H9's cases, share of the episodes (heights above the scripted grasp's TCP position):", "",
                     table]


#: H10's rule: a release move paying less than this takes back most of the carry stage's value (7)
RELEASE_CLIFF = -3.0


def placed_envs(cfg: dict) -> set[str]:
    """The env ids of a chapter config whose staged reward has a placed stage (``staged.place`` set)."""
    return {e for e, d in cfg["envs"].items() if ((d.get("kwargs") or {}).get("staged") or {}).get("place") is not None}


def release_outcome(cur: pd.DataFrame, placed: set[str]) -> tuple[str, list[str]]:
    """H10's rule (config.yaml, before the run) on ``why_release``'s episodes, the claim arms' env against the same
    env with a placed stage (the env ids in ``placed``): (outcome, table lines)."""
    if cur.empty:
        return "**not run yet**", []
    cur = flags(cur, ("inside", "release_success", "up_success"))
    place = cur["env"].isin(placed)
    keys = ["pitch_deg", "dz_cm"]
    agg = {"inside": "mean", "release_success": "mean", "release_reward": "mean", "up_success": "mean"}
    base = cur[~place].groupby(keys).agg(agg)
    with_place = cur[place].groupby(keys)["release_reward"].mean()
    if base.empty or with_place.empty:
        return "**not resolved** (needs both envs' episodes)", []
    inside = base[base["inside"] >= 0.8]
    cliff = inside[(inside["release_success"] <= 0.2) & (inside["release_reward"] < RELEASE_CLIFF)]
    if any(k in with_place.index and with_place[k] > 0 for k in cliff.index):
        outcome = "**confirmed**"
    elif not inside.empty and (inside["release_success"] >= 0.8).all():
        outcome = "**ruled out**"
    else:
        outcome = "**not resolved**"
    rows = [[f"pitch {t:+g}°, +{h:g} cm", pct(r["inside"]), pct(r["release_success"]), num(r["release_reward"]),
             num(with_place.get((t, h), float("nan"))), pct(r["up_success"])] for (t, h), r in base.iterrows()]
    table = md_table(["H10: release case", "cube inside the tray after the release", "success in the release move",
                      "release move's reward, claim arms' env", "release move's reward, placed stage (8.5)",
                      "success only in the move up after it"], rows)
    return outcome, ["", "H10's cases (heights above the scripted release position), mean over the episodes:", "",
                     table]
