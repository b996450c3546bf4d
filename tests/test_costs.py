"""The README's profile table and inline costs (harness/costs.py): drawn from the configs and the committed
records, so a config or a record that changes them without a redraw fails here."""

import pytest

from harness import costs as C
from tests.conftest import ROOT


def test_cpu_hours_words():
    assert C.cpu_hours(20) == "1 CPU-min"
    assert C.cpu_hours(8 * 60) == "8 CPU-min"
    assert C.cpu_hours(2.34 * 3600) == "2.3 CPU-h"
    assert C.cpu_hours(41.4 * 3600) == "41 CPU-h"
    assert C.cpu_hours(3 * 86400) == "3 CPU-days"


def test_table_and_inline_figures(tmp_path):
    costs = {("ch3", "smoke"): (48, 480.0), ("ch3", "quick"): (61, 15 * 3600.0), ("ch6", "quick"): (176, 2.9 * 3600)}
    table = C.costs_table(costs)
    assert table.splitlines()[0] == "| profile | ch3 | ch6 |"
    assert "| `smoke` | 48 jobs, 8 CPU-min | — |" in table
    assert "| `quick` | 61 jobs, 15 CPU-h | 176 jobs, 2.9 CPU-h |" in table
    assert "medium" not in table  # no chapter has it
    page = tmp_path / "README.md"
    page.write_text(f"a\n{C.COSTS_START} x -->\nold\n{C.COSTS_END}\nit takes <!-- cost ch3 quick -->2 h<!-- /cost -->.\n")
    assert C.write_costs(page, table, costs)
    text = page.read_text()
    assert "old" not in text and table in text and "<!-- cost ch3 quick -->15 CPU-h<!-- /cost -->." in text
    page.write_text(f"{C.COSTS_START} -->\n{C.COSTS_END}\n<!-- cost ch9 quick --><!-- /cost -->\n")
    with pytest.raises(ValueError, match="ch9 quick: no such chapter and profile; accepted: ch3 quick"):
        C.write_costs(page, table, costs)
    page.write_text("no markers\n")
    assert not C.write_costs(page, table, costs)


def test_readme_costs_are_the_committed_records():
    readme = (ROOT / "README.md").read_text()
    costs = C.profile_costs(ROOT / "results")
    table = C.costs_table(costs)
    assert table in readme, "README.md's profile table is out of date: run python -m harness.costs (or make figures)"
    for m in C.INLINE.finditer(readme):
        assert m.group(4) == C.cpu_hours(costs[m.group(2), m.group(3)][1]), m.group(0)
    assert len(list(C.INLINE.finditer(readme))) >= 2
