"""One plot style for every chapter: fixed colours per algorithm, PNG and PDF side by side."""

from __future__ import annotations

import os
import zlib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Colours follow the thesis's Figure 3.4 where it names them (C-DSAC/SAC orange, DDPG green,
# PPO brown, SQL pink, TD3 violet); the others are distinct.
COLORS = {
    "cdsac": "#ff7f0e",
    "sac": "#1f77b4",
    "ddpg": "#2ca02c",
    "ppo": "#8c564b",
    "td3": "#9467bd",
    "tqc": "#d62728",
    "cdsac_grid": "#e377c2",
    "cdsac_auto": "#bcbd22",
    "sac_cdsac_code": "#17becf",
    "sql": "#f781bf",  # pink in Fig 3.4
    "dsact": "#393b79",
    "crossq": "#637939",
}
_FALLBACK = ["#7f7f7f", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896", "#c5b0d5"]


def color(name: str) -> str:
    if name in COLORS:
        return COLORS[name]
    return _FALLBACK[zlib.crc32(name.encode()) % len(_FALLBACK)]  # not hash(): salted per process


def style() -> None:
    plt.rcParams.update({
        "figure.dpi": 110, "savefig.dpi": 150, "axes.grid": True, "grid.alpha": 0.3,
        "axes.spines.top": False, "axes.spines.right": False, "font.size": 9, "legend.fontsize": 8,
        "legend.frameon": False,
    })


def save(fig, stem: Path) -> list[Path]:
    """Write ``stem.png`` and ``stem.pdf``; returns both paths."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = [stem.with_suffix(".png"), stem.with_suffix(".pdf")]
    fig.tight_layout()
    # no creation date in the files, so a redrawn figure with unchanged data is byte-identical
    metadata = {".png": {"Software": None}, ".pdf": {"CreationDate": None}}
    try:
        for p in paths:  # through a temporary file and a rename: a full disk leaves the old figure, not a 0-byte one
            tmp = p.with_name(f".{p.name}.tmp")
            try:
                fig.savefig(tmp, format=p.suffix[1:], bbox_inches="tight", metadata=metadata[p.suffix])
                os.replace(tmp, p)
            finally:
                tmp.unlink(missing_ok=True)
    finally:
        plt.close(fig)
    return paths


def budget_note(ax, text: str, below: bool = False) -> None:
    """A small grey label with the budget a figure was made with.

    By default it sits in the axes' lower-right corner. ``below=True`` puts it under the x-axis label instead,
    right-aligned with the axes, where no data can lie (for panels whose lines run along their lower edge, such
    as a success rate that stays at 0).
    """
    if below:
        ax.annotate(text, xy=(1.0, 0.0), xycoords=("axes fraction", ax.xaxis.label), xytext=(0, -2),
                    textcoords="offset points", ha="right", va="top", fontsize=6, color="0.45")
        return
    ax.text(0.99, 0.01, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=6, color="0.45")
