"""What a smoke test checks of a drawn report: each table or figure's status in the chapter table, and of a
drawn figure that the report shows it, its PDF twin is there, and the PNG holds drawn data, not an empty
frame (axes, grid and text are black or grey; data are coloured)."""

from pathlib import Path

# Share of the pixels that are coloured (not grey): lines, bands, markers, renders. An empty frame has 0 and a
# 2x2 figure whose four legends name lines with no data 0.08 %; the smoke run's sparsest figure (Fig 4.3: two
# evaluations per run, short lines on the wall-clock axes) has 0.2-0.3 %, its others more.
MIN_COLOURED = 0.001


def coloured_share(png: Path) -> float:
    import matplotlib.image as mpimg

    rgb = mpimg.imread(png)[..., :3].astype(float)
    return float(((rgb.max(axis=-1) - rgb.min(axis=-1)) > 0.2).mean())


def assert_figure(out: Path, stem: str, report: str | None = None) -> None:
    png = out / "figures" / f"{stem}.png"
    assert png.exists() and png.with_suffix(".pdf").exists(), stem
    if report is not None:
        assert f"figures/{stem}.png" in report, f"{stem} is not shown in REPORT.md"
    share = coloured_share(png)
    assert share > MIN_COLOURED, f"{stem}: {share:.4%} coloured pixels, no data drawn"


def report_rows(report: str) -> dict[str, list[str]]:
    """The rows of REPORT.md's chapter table (id, content, script, status, thesis, ...), keyed by id."""
    table = report.split("## Tables and figures of the chapter")[1].split("###")[0]
    rows = [[c.strip() for c in line.strip().strip("|").split(" | ")] for line in table.splitlines() if line.startswith("| ")]
    return {cells[0]: cells for cells in rows[1:]}  # rows[0] is the header; the |---| line does not start with "| "


def assert_generated(report: str, ids, accepted=("generated",)) -> None:
    """Every id in ``ids`` has a row in the chapter table with a status in ``accepted``."""
    rows = report_rows(report)
    for fid in ids:
        assert fid in rows, f"{fid} missing from the report's table"
        assert rows[fid][3] in accepted, (fid, rows[fid])
