"""Tables 3.1 and 3.2 printed from the configs the runs actually used (their saved ``job.json``)."""

from __future__ import annotations

import json
from pathlib import Path

from harness.report import Artefact, ReportContext
from reproductions.ch3 import common


def thesis_column(ref: dict) -> dict[str, str]:
    """Table 3.1's values (``reference.yaml``) under the names of the configs' hyperparameters."""
    v = ref.get("values") or {}
    shared, sac, cdsac = v.get("shared") or {}, v.get("sac") or {}, v.get("cdsac") or {}
    arch = lambda layers: "(" + ", ".join(str(x) for x in layers) + ")" if layers else "?"  # noqa: E731
    out = {k: str(shared[k]) for k in ("learning_rate", "gamma", "buffer_size", "batch_size", "tau",
                                       "target_update_interval", "gradient_steps") if k in shared}
    out["policy_kwargs"] = (f"actor {arch(shared.get('actor'))}; critic: SAC {arch(sac.get('critic'))}, C-DSAC "
                            f"{arch(cdsac.get('critic'))}; {shared.get('activation', '?')}")
    out["sigma_min"], out["sigma_max"] = str(cdsac.get("sigma_min", "")), str(cdsac.get("sigma_max", ""))
    out["cramer"] = "Gauss grid (our default is the closed form; the grid is the ablation)"
    out["grid_points"] = str(cdsac.get("grid_points", ""))
    out["grid_bound"] = f"±{cdsac.get('grid_bounds', '?')}".replace(" sigma", "σ")
    out["ent_coef"] = "Table 3.2"
    out["optimizer"] = str(shared.get("optimizer", ""))
    return out


def _used_configs(ctx: ReportContext) -> dict[tuple[str, str], dict]:
    out = {}
    recs = common.records(ctx, experiment=None)
    for _, r in recs.iterrows() if not recs.empty else []:
        p = Path(r["path"]) / "job.json"
        if p.exists():
            out[(r["algorithm"], r["env"])] = json.loads(p.read_text())["config"]
    return out


def build(ctx: ReportContext) -> list[Artefact]:
    used = _used_configs(ctx)
    if not used:
        return [Artefact("Tab 3.1", "Hyperparameters (from the configs used)", "not run"),
                Artefact("Tab 3.2", "Entropy coefficient α per task (from the configs used)", "not run")]
    algos = [a for a in common.algo_order(ctx) if any(k[0] == a for k in used)]
    thesis = thesis_column(ctx.reference.get("Tab 3.1") or {})
    keys: list[str] = []
    for cfg in used.values():
        for k in cfg["hyperparams"]:
            if k not in keys:
                keys.append(k)
    lines = ["| parameter | thesis (Table 3.1) | " + " | ".join(common.label(ctx, a) for a in algos) + " |",
             "|" + "---|" * (len(algos) + 2)]
    for k in keys:
        vals = []
        for a in algos:
            seen = sorted({json.dumps(c["hyperparams"].get(k), sort_keys=True) for (aa, _), c in used.items() if aa == a and k in c["hyperparams"]})
            vals.append(" / ".join(seen) if seen else "—")
        lines.append(f"| {k} | {thesis.get(k, '')} | " + " | ".join(vals) + " |")
    lines.append(f"| optimizer | {thesis['optimizer']} | " + " | ".join("Adam (SB3's default)" for _ in algos) + " |")
    md31 = ("Values as resolved in the records' `job.json` (profile overrides included; several values are shown "
            "where tasks differ). Under reduced profiles `learning_starts` and the budget differ from the thesis.\n\n" + "\n".join(lines))
    envs = [e for e in common.env_order(ctx) if any(k[1] == e for k in used)]
    # α is the SAC family's entropy temperature; PPO's ent_coef is a different quantity.
    ent_algos = [a for a in algos if any(used[k]["algo"] in ("sac", "cdsac", "tqc") for k in used if k[0] == a)]
    t32 = {"Humanoid-v4": 0.05}
    rows = ["| env | thesis α | " + " | ".join(common.label(ctx, a) for a in ent_algos) + " |", "|" + "---|" * (len(ent_algos) + 2)]
    for e in envs:
        rows.append(f"| {e} | {t32.get(e, 0.2)} | " + " | ".join(
            str(used[(a, e)]["hyperparams"].get("ent_coef", "—")) if (a, e) in used else "—" for a in ent_algos) + " |")
    return [Artefact("Tab 3.1", "Hyperparameters (from the configs used)", "generated", markdown=md31,
                     thesis="lr 3·10⁻⁴, γ 0.99, buffer 10⁶, batch 256, τ 0.005; critic (256, 255), σ in [0.01, 1000], 31 grid points, ±15σ",
                     ours="printed from job.json"),
            Artefact("Tab 3.2", "Entropy coefficient α per task (from the configs used)", "generated",
                     markdown="\n".join(rows), thesis="0.2; Humanoid 0.05", ours="printed from job.json")]
