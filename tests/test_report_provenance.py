"""What a report says about where it came from, and the claims page drawn from the reports."""

import json

import pandas as pd

from harness import report


def test_provenance_names_the_records_commits_and_a_dirty_checkout_in_bold(monkeypatch, tmp_path):
    records = pd.DataFrame({"git_commit": ["abc", "def+dirty", "abc", None]})
    monkeypatch.setattr(report, "dirty_files", lambda ignore=None: [])
    clean = "\n".join(report.provenance(records, "ch9", "quick", tmp_path))
    assert "run at commits `abc`, `def+dirty`." in clean and "**" not in clean
    monkeypatch.setattr(report, "dirty_files", lambda ignore=None: ["harness/report.py"])
    dirty = "\n".join(report.provenance(records, "ch9", "quick", tmp_path))
    assert "**Drawn from a checkout that differs from commit" in dirty and "`harness/report.py`" in dirty


def test_dirty_files_leave_out_the_results_folder(tmp_path):
    # this checkout: whatever is modified, nothing under results/ is reported
    assert all(not f.startswith("results/") for f in report.dirty_files(ignore=report.REPO_ROOT / "results"))


def test_claims_page_has_one_row_per_claim_and_a_column_per_profile(tmp_path, monkeypatch):
    monkeypatch.setattr("harness.config.chapters", lambda: ["ch9"])
    row = {"chapter": "ch9", "id": "Fig 9.1", "section": "Fig 9.1: A figure (with ν)", "claim": "a beats b",
           "quote": "A beats B (line 7).", "label": "supported"}
    for profile, cell in (("quick", "supported at this budget (x +1.0, 95 % CI [+0.5, +1.5] (n = 3/3 paired))"),
                          ("full", "contradicted (x -1.0, 95 % CI [-1.5, -0.5] (n = 5/5 paired))")):
        d = tmp_path / profile / "ch9"
        d.mkdir(parents=True)
        (d / "claims.json").write_text(json.dumps([{**row, "profile": profile, "cell": cell}]))
    text = report.write_claims_page(tmp_path).read_text()
    table = [ln for ln in text.splitlines() if ln.startswith("| ch9 |")]
    assert len(table) == 1
    assert "| verdict: full | verdict: quick |" in text
    assert "[contradicted (x -1.0" in table[0] and "[supported at this budget (x +1.0" in table[0]
    assert "(quick/ch9/REPORT.md#fig-91-a-figure-with-ν)" in table[0] and "A beats B (line 7)." in table[0]


def test_provenance_says_how_fast_the_machines_were_and_warns_when_they_differ(monkeypatch, tmp_path):
    monkeypatch.setattr(report, "dirty_files", lambda ignore=None: [])
    older = pd.DataFrame({"git_commit": ["abc", "abc"]})  # records from before the probe: no line at all
    assert not any("cpu_probe_s" in ln for ln in report.provenance(older, "ch9", "quick", tmp_path))
    alike = pd.DataFrame({"git_commit": ["abc"] * 4, "cpu_probe_s": [0.010, 0.012, 0.011, None]})
    text = "\n".join(report.provenance(alike, "ch9", "quick", tmp_path))
    assert "median 0.011 s, from 0.010 to 0.012 s over 3 records (1 older record without the probe)." in text
    assert "**" not in text
    mixed = pd.DataFrame({"git_commit": ["abc"] * 3, "cpu_probe_s": [0.010, 0.011, 0.040]})
    text = "\n".join(report.provenance(mixed, "ch9", "quick", tmp_path))
    assert "**The slowest machine took 4.0× the fastest's time" in text
