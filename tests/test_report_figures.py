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


def test_budget_note_below_lies_under_the_x_label_and_outside_the_data(tmp_path):
    """``below=True`` keeps the note off a line at the panel's lower edge (a success rate that stays at 0)."""
    plotting.style()
    fig, axes = plt.subplots(1, 2, figsize=(8, 3))
    for ax in axes:
        ax.plot([0, 1, 2], [0, 0, 0])
        ax.set_xlabel("env steps (RL-IK: moves), log scale")
    plotting.budget_note(axes[0], "inside: a long budget label")
    plotting.budget_note(axes[1], "below: a long budget label", below=True)
    fig.tight_layout()
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    inside, below = axes[0].texts[-1], axes[1].texts[-1]
    box_in = inside.get_window_extent(renderer)
    assert box_in.overlaps(axes[0].get_window_extent(renderer))  # the corner note sits on the data area
    box = below.get_window_extent(renderer)
    assert not box.overlaps(axes[1].get_window_extent(renderer))
    assert not box.overlaps(axes[1].xaxis.label.get_window_extent(renderer))
    assert box.y1 <= axes[1].xaxis.label.get_window_extent(renderer).y0 + 1e-6
    assert abs(box.x1 - axes[1].get_window_extent(renderer).x1) < 1.0  # right-aligned with the axes
    plt.close(fig)
