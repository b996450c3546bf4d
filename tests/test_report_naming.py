"""The committed reports: every thesis id names a script whose file name contains it, and the
reports hold no time of drawing."""

import re

import pytest

from tests.conftest import ROOT

REPORTS = sorted((ROOT / "results").glob("*/ch*/REPORT.md"))


def _id_rows(text: str) -> list[list[str]]:
    table = text.split("## Tables and figures of the chapter", 1)[1].split("\n\n", 2)[1]
    rows = [[c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]] for line in table.splitlines()]
    assert rows[0][:3] == ["id", "content", "script"], rows[0]
    return rows[2:]


@pytest.mark.parametrize("report", REPORTS, ids=[f"{p.parent.parent.name}/{p.parent.name}" for p in REPORTS])
def test_every_thesis_id_is_drawn_by_a_script_named_after_it(report):
    text = report.read_text()
    assert "Generated " not in text  # no time of drawing: a redraw is byte-stable
    for row in _id_rows(text):
        fid, script = row[0], row[2].strip("`")
        assert script.endswith(".py") and (ROOT / "reproductions" / report.parent.name / script).exists(), row
        m = re.match(r"(Fig|Tab|Alg|Sec) (\d+)\.(\d+)", fid)
        if m:
            kind, chapter, number = m.group(1).lower(), m.group(2), m.group(3)
            tokens = script.removesuffix(".py").split("_")
            pairs = {(tokens[i], tokens[i + 1]) for i in range(len(tokens) - 1)}
            assert kind in tokens and (chapter, number) in pairs, f"{fid} drawn by {script}"


@pytest.mark.parametrize("report", REPORTS, ids=[f"{p.parent.parent.name}/{p.parent.name}" for p in REPORTS])
def test_every_figure_is_shown_once(report):
    shown = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report.read_text())
    twice = sorted({f for f in shown if shown.count(f) > 1})
    assert not twice, f"shown more than once: {twice}"


@pytest.mark.parametrize("report", REPORTS, ids=[f"{p.parent.parent.name}/{p.parent.name}" for p in REPORTS])
def test_every_report_opens_with_its_answers(report):
    """The budget line and the verdict table come first; commits and machines are at the foot (and in
    provenance.json beside the report)."""
    lines = report.read_text().splitlines()
    assert lines[2].startswith("**Profile: `"), lines[2]
    assert not [ln for ln in lines[:40] if re.search(r"\b[0-9a-f]{40}\b", ln)], "a commit hash in the first 40 lines"
    head = "\n".join(lines[:60])
    assert "| id | claim | verdict | effect [95 % CI] | n |" in head or "No claim of the thesis is tested" in head
    assert "## Provenance" in lines and (report.parent / "provenance.json").exists()
