"""Report of the harness test chapter: its learning curves and a records table."""

from harness import plotting
from harness.aggregate import load_curves, load_records, mean_std_table
from harness.report import Artefact, df_to_markdown


def build(ctx):
    import matplotlib.pyplot as plt

    recs = load_records(ctx.results_root, ctx.profile, ctx.chapter)
    cur = load_curves(ctx.results_root, ctx.profile, ctx.chapter)
    if not cur.empty and "eval_return_mean" in cur:
        cur = cur[cur["eval_return_mean"].notna()]
    if cur.empty or "eval_return_mean" not in cur:
        return [Artefact("curves", "learning curves", "not run")]
    fig, ax = plt.subplots()
    for (exp, algo), c in cur.groupby(["experiment", "algorithm"]):
        m = c.groupby("step")["eval_return_mean"].mean()
        ax.plot(m.index, m.values, color=plotting.color(algo), label=f"{exp}/{algo}")
    ax.legend()
    files = plotting.save(fig, ctx.figures_dir / "curves")
    table = mean_std_table(recs[recs["state"] == "complete"], "final_eval_return")
    return [Artefact("curves", "learning curves", "generated", files=files, markdown=df_to_markdown(table))]
