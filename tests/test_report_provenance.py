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
    assert ("one machine (a machine not named in the records), median 0.011 s, from 0.010 to 0.012 s over 3 records "
            "(1 older record without the probe).") in text
    assert "**" not in text
    # one machine whose single probes spread with the load: its median speaks for it, no warning
    noisy = pd.DataFrame({"git_commit": ["abc"] * 3, "cpu_probe_s": [0.010, 0.011, 0.040], "machine": ["EPYC at 2596 MHz"] * 3})
    text = "\n".join(report.provenance(noisy, "ch9", "quick", tmp_path))
    assert "one machine (EPYC at 2596 MHz), median 0.011 s, from 0.010 to 0.040 s over 3 records." in text
    assert "**" not in text
    # two machines: each has its line, and medians 2.5x apart are flagged
    mixed = pd.DataFrame({"git_commit": ["abc"] * 5, "cpu_probe_s": [0.010, 0.011, 0.012, 0.030, 0.025],
                          "machine": ["EPYC at 2596 MHz"] * 3 + ["EPYC at 1996 MHz"] * 2})
    text = "\n".join(report.provenance(mixed, "ch9", "quick", tmp_path))
    assert ("2 machines: EPYC at 2596 MHz: median 0.011 s, from 0.010 to 0.012 s over 3 records; "
            "EPYC at 1996 MHz: median 0.028 s, from 0.025 to 0.030 s over 2 records.") in text
    assert "**The slowest machine's median probe is 2.5× the fastest's" in text
    # two machines of like speed: named, not flagged
    like = mixed.assign(cpu_probe_s=[0.010, 0.011, 0.012, 0.013, 0.012])
    text = "\n".join(report.provenance(like, "ch9", "quick", tmp_path))
    assert "2 machines" in text and "alike in speed by this probe" in text and "**" not in text
