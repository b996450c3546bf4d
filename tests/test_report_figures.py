"""The smoke tests' figure check tells an empty frame from a drawn figure."""

import matplotlib.pyplot as plt
import pytest

from harness import plotting
from tests.figure_checks import assert_figure


def _draw(out, with_data: bool, legend_only: bool = False):
    plotting.style()
    fig, axes = plt.subplots(2, 2, figsize=(8, 6))
    nan = float("nan")
    for ax in axes.ravel():
        ax.set_title("panel")
        if with_data:
            ax.plot([0, 1, 2], [0, 1, 0], color="#d62728", label="data")
            ax.legend()
        elif legend_only:  # coloured legend handles of lines that have no finite point
            ax.plot([nan, nan], [nan, nan], color="#d62728", label="PPO (1)")
            ax.plot([nan, nan], [nan, nan], color="#ff7f0e", label="PPO-IK (1)")
            ax.legend()
    plotting.budget_note(axes[1, 1], "quick: 50k steps")
    plotting.save(fig, out / "figures" / "f")


def test_an_empty_frame_fails_and_a_drawn_figure_passes(tmp_path):
    _draw(tmp_path, with_data=False)
    with pytest.raises(AssertionError, match="no data drawn"):
        assert_figure(tmp_path, "f")
    _draw(tmp_path, with_data=False, legend_only=True)
    with pytest.raises(AssertionError, match="no data drawn"):
        assert_figure(tmp_path, "f")
    _draw(tmp_path, with_data=True)
    assert_figure(tmp_path, "f", report="![f](figures/f.png)")
    with pytest.raises(AssertionError, match="not shown"):
        assert_figure(tmp_path, "f", report="no image here")
