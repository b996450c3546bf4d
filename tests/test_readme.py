"""The README: short, its links resolve, and its "Results at a glance" is the reports' headline claims."""

import re

from harness import report
from tests.conftest import ROOT

README = ROOT / "README.md"


def test_the_readme_is_short_and_its_links_resolve():
    text = README.read_text()
    assert len(text.splitlines()) <= 200
    for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text):
        if not target.startswith("http"):
            assert (ROOT / target).exists(), target
    for doc in ("cli", "records", "cluster", "reports", "profiles", "library", "development"):
        assert f"docs/{doc}.md" in text and (ROOT / "docs" / f"{doc}.md").exists()


def test_the_glance_is_drawn_from_the_committed_claims():
    by_claim, _, present = report.collect_claims(ROOT / "results")
    table = report.glance_table(by_claim, present)
    text = README.read_text()
    block = text.split(report.GLANCE_START, 1)[1].split(report.GLANCE_END, 1)[0].split("\n", 1)[1]
    assert table and block == table + "\n", "README's glance is stale: run `make figures`"
    assert "Humanoid" in table and "PPO-IK solves the task sooner" in table


def test_the_glance_block_is_replaced_in_place(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n\n{report.GLANCE_START} note -->\nold\n{report.GLANCE_END}\n\nrest\n")
    row = {"cell": "supported (n = 5/5)", "section": "Claims: the claims", "headline": True}
    by_claim = {("ch3", "Claims", "Hopper: faster"): {"medium": row, "quick": {**row, "cell": "not resolved"}}}
    report._write_glance(readme, by_claim, ["medium", "quick"])
    text = readme.read_text()
    assert "old" not in text and "[supported (n = 5/5)](results/medium/ch3/REPORT.md#claims-the-claims)" in text
    assert text.endswith(f"{report.GLANCE_END}\n\nrest\n") and text.startswith(f"# x\n\n{report.GLANCE_START} note -->\n")
    report._write_glance(readme, by_claim, ["medium", "quick"])
    assert readme.read_text() == text  # idempotent
