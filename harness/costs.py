"""What each profile costs, per chapter: its jobs and their CPU-hours, from the configs and the records.

The README's profile table is drawn here (between its ``profile-costs`` markers), so that the numbers live
in one place: a config's jobs, and the rates :mod:`harness.estimate` reads from the committed records (each
rate as its record measured it on its own machine, not rescaled to the machine drawing the table, so that the
table does not change with the machine that draws it), or the config's or the estimate table's rates where a
profile has no records yet. ``python -m harness.costs`` redraws it; ``make figures`` too.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from harness.config import PROFILES, chapters, jobs_for
from harness.errors import ConfigError
from harness.estimate import job_seconds, measured_steps_per_s

REPO_ROOT = Path(__file__).resolve().parent.parent
COSTS_START = "<!-- profile-costs:"
COSTS_END = "<!-- /profile-costs -->"
# an inline figure in running text: <!-- cost ch3 quick -->15 CPU-h<!-- /cost -->
INLINE = re.compile(r"(<!-- cost (\w+) (\w+) -->)(.*?)(<!-- /cost -->)")


def profile_costs(results_root: Path) -> dict[tuple[str, str], tuple[int, float]]:
    """``{(chapter, profile): (jobs, CPU seconds)}`` for every thesis chapter (``chN``; not the extra
    chapter roots of tests or plug-ins) and each profile it has."""
    out = {}
    for chapter in (c for c in chapters() if c.startswith("ch")):
        for profile in PROFILES:
            try:
                _, jobs = jobs_for(chapter, profile)
            except ConfigError:  # the chapter has no such profile
                continue
            measured = measured_steps_per_s(jobs, results_root, rescale=False)
            out[chapter, profile] = (len(jobs), sum(job_seconds(j, measured) for j in jobs))
    return out


def cpu_hours(seconds: float) -> str:
    """CPU time in words a table cell can hold: minutes below an hour, hours below 48, days beyond."""
    if seconds < 3600:
        return f"{max(1, round(seconds / 60))} CPU-min"
    if seconds < 48 * 3600:
        return f"{seconds / 3600:.1f} CPU-h" if seconds < 10 * 3600 else f"{seconds / 3600:.0f} CPU-h"
    return f"{seconds / 86400:.0f} CPU-days"


def costs_table(costs: dict[tuple[str, str], tuple[int, float]]) -> str:
    """The markdown table: a row per profile, a column per chapter, ``N jobs, T`` in each cell."""
    chs = list(dict.fromkeys(c for c, _ in costs))
    rows = ["| profile | " + " | ".join(chs) + " |", "|---|" + "---|" * len(chs)]
    for profile in PROFILES:
        if not any((c, profile) in costs for c in chs):
            continue
        cells = []
        for c in chs:
            n, s = costs.get((c, profile), (0, 0.0))
            cells.append(f"{n} jobs, {cpu_hours(s)}" if n else "—")
        rows.append(f"| `{profile}` | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def write_costs(path: Path, table: str, costs: dict[tuple[str, str], tuple[int, float]]) -> bool:
    """Put ``table`` between ``path``'s profile-costs markers and each inline ``cost CHAPTER PROFILE``
    figure; False (nothing written) without the table's markers. An inline figure of a chapter and profile
    that does not exist is an error naming it."""
    text = path.read_text()
    i, j = text.find(COSTS_START), text.find(COSTS_END)
    if i < 0 or j < i:
        return False
    head_end = text.index("-->", i) + 3
    new = text[:head_end] + "\n" + table + "\n" + text[j:]

    def inline(m: re.Match) -> str:
        key = (m.group(2), m.group(3))
        if key not in costs:
            raise ValueError(f"{path}: inline cost of {key[0]} {key[1]}: no such chapter and profile; "
                             f"accepted: {', '.join(' '.join(k) for k in sorted(costs))}")
        return m.group(1) + cpu_hours(costs[key][1]) + m.group(5)

    new = INLINE.sub(inline, new)
    if new != text:
        path.write_text(new)
    return True


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m harness.costs", description=__doc__.splitlines()[0])
    p.add_argument("--results", type=Path, default=REPO_ROOT / "results", help="records root (default: results/)")
    p.add_argument("--readme", type=Path, default=REPO_ROOT / "README.md", help="file with the markers (default: README.md)")
    p.add_argument("--print", action="store_true", help="print the table, write nothing")
    args = p.parse_args(argv)
    costs = profile_costs(args.results)
    table = costs_table(costs)
    if args.print:
        print(table)
        return 0
    if not write_costs(args.readme, table, costs):
        raise SystemExit(f"error: {args.readme} has no {COSTS_START} ... {COSTS_END} markers")
    print(f"profile costs written to {args.readme}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
