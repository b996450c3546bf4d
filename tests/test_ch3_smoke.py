"""Chapter 3's whole pipeline at the smoke budget, as `make reproduce-ch3 PROFILE=smoke` runs it."""

import subprocess

import pytest

from tests.conftest import ROOT, harness_cmd, slack
from tests.figure_checks import assert_figure

pytestmark = pytest.mark.slow


def test_reproduce_ch3_smoke(tmp_path):
    p = subprocess.run(harness_cmd("run", "ch3", "--profile", "smoke", "--results", str(tmp_path), "--no-progress"),
                       capture_output=True, text=True, cwd=ROOT, timeout=slack(1800))  # 48 jobs: ~5 min idle, 14.5 min seen beside two sweeps
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "failed 0" in p.stdout
    out = tmp_path / "smoke" / "ch3"
    report = (out / "REPORT.md").read_text()
    assert "SMOKE budget" in report
    for env in ("Hopper-v4", "Ant-v4", "HalfCheetah-v4", "Walker2d-v4", "Humanoid-v4"):
        assert_figure(out, f"fig_3_4_{env}", report)
    assert (out / "figures" / "rliable_aggregates.png").exists() and (out / "figures" / "rliable_profiles.png").exists()
    for fig in ("fig_3_1", "fig_3_2", "fig_2_2", "fig_2_3", "fig_3_3", "fig_3_5", "ablations", "overestimation", "psi_vs_sigma"):
        assert_figure(out, fig, report)
    for fid in ("Tab 2.1", "Tab 2.2", "Fig 2.2", "Fig 2.3", "Fig 3.1", "Fig 3.2", "Tab 3.1", "Tab 3.2", "Fig 3.3", "Fig 3.4",
                "Tab 3.3", "Fig 3.5", "rliable", "ablations", "overestimation", "Ψ vs σ"):
        assert f"| {fid} |" in report, fid
    assert "Lemma 3.8 contradicted" in report  # the finding is computed, not copied: see fig_3_1_3_2
    # the rerun skips every complete record
    p2 = subprocess.run(harness_cmd("run", "ch3", "--profile", "smoke", "--results", str(tmp_path), "--no-report"),
                        capture_output=True, text=True, cwd=ROOT, timeout=slack(300))
    assert p2.returncode == 0 and "done 0," in p2.stdout and "failed 0" in p2.stdout
