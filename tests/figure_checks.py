"""What a smoke test checks of a drawn figure: the report shows it, its PDF twin is there, and the PNG
holds drawn data, not an empty frame (axes, grid and text are black or grey; data are coloured)."""

from pathlib import Path

MIN_COLOURED = 0.002  # share of the pixels that are coloured (not grey): lines, bands, markers, renders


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
