"""Set a reproduction's verdicts beside the committed reference records of the same profile.

``make reproduce-chN`` trains into a results folder of its own (``runs/`` by default, not committed),
draws its report there, and ends with this comparison: for every claim the chapter tests, whether
this machine's verdict agrees with the reference's (``results/<profile>/<chapter>/claims.json``,
drawn from the committed records), and both verdicts with their effects and intervals where they
differ. A claim only one side has is listed as such; a profile without reference records says so::

    python -m harness.compare ch3 --profile quick --results runs --reference results
    python -m harness.compare ch3 --profile quick --reference results --plan   # before training: what it will compare with

Agreement is of the verdict's words (the label); the effects are printed beside it, because two
machines' runs of the same seeds differ in their last bits and so in their numbers (the verdict is
the statement that has to hold). The exit status is 0 whatever the comparison says (a difference is a
finding, not an error); 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from harness.config import PROFILES, chapters


def _claims(root: Path, profile: str, chapter: str) -> list[dict] | None:
    path = Path(root) / profile / chapter / "claims.json"
    if not path.exists():
        return None
    try:
        rows = json.loads(path.read_text())
    except ValueError as exc:
        raise SystemExit(f"error: {path} is not valid JSON ({exc}); redraw it with "
                         f"`python -m harness report {chapter} --profile {profile} --results {root}`") from None
    return rows if isinstance(rows, list) else None


def _reference_records(root: Path, profile: str, chapter: str) -> int:
    base = Path(root) / profile / chapter
    return sum(1 for _ in base.glob("*/*/summary.json")) if base.is_dir() else 0


def plan(chapter: str, profile: str, reference: Path) -> list[str]:
    """What the comparison after the run will compare with (printed before training starts)."""
    ref = _claims(reference, profile, chapter)
    if ref is None:
        return [f"reference: none for {chapter} at profile {profile} (no {Path(reference) / profile / chapter / 'claims.json'}); "
                "the run's verdicts will be printed without a comparison"]
    n = _reference_records(reference, profile, chapter)
    return [f"reference: {len(ref)} verdicts of {Path(reference) / profile / chapter} ({n} records); "
            "this run's verdicts are compared with them when it ends"]


def compare(chapter: str, profile: str, results: Path, reference: Path) -> tuple[list[str], dict[str, int]]:
    """Lines of the comparison and counts (agree, differ, only here, only in the reference)."""
    ours = _claims(results, profile, chapter)
    if ours is None:
        raise SystemExit(f"error: no verdicts at {Path(results) / profile / chapter / 'claims.json'}: "
                         f"run `python -m harness report {chapter} --profile {profile} --results {results}` first")
    ref = _claims(reference, profile, chapter)
    counts = {"agree": 0, "differ": 0, "only here": 0, "only in the reference": 0}
    head = f"{chapter} at profile {profile}: this run ({Path(results) / profile / chapter}) against "
    if ref is None:
        lines = [head + "no reference for this profile", ""]
        lines += [f"  {r['id']}: {r['claim']}: {r['cell']}" for r in ours]
        counts["only here"] = len(ours)
        return lines, counts
    lines = [head + f"the reference ({Path(reference) / profile / chapter})", ""]
    key = lambda r: (r["id"], r["claim"])  # noqa: E731
    theirs = {key(r): r for r in ref}
    for r in ours:
        other = theirs.pop(key(r), None)
        if other is None:
            counts["only here"] += 1
            lines.append(f"  only here      {r['id']}: {r['claim']}: {r['cell']}")
        elif other["label"] == r["label"]:
            counts["agree"] += 1
            lines.append(f"  agrees         {r['id']}: {r['claim']}: {r['label']}")
        else:
            counts["differ"] += 1
            lines += [f"  DIFFERS        {r['id']}: {r['claim']}", f"      this run:  {r['cell']}",
                      f"      reference: {other['cell']}"]
    for other in theirs.values():
        counts["only in the reference"] += 1
        lines.append(f"  reference only {other['id']}: {other['claim']}: {other['cell']}")
    lines += ["", ", ".join(f"{v} {k}" for k, v in counts.items() if v) or "no claims on either side"]
    return lines, counts


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m harness.compare", description=__doc__.split("\n\n")[0])
    p.add_argument("chapter")
    p.add_argument("--profile", required=True)
    p.add_argument("--results", default="runs", help="this machine's results folder (default: runs)")
    p.add_argument("--reference", default="results", help="the committed reference records (default: results)")
    p.add_argument("--plan", action="store_true", help="say what the comparison will use, before the run")
    a = p.parse_args(argv)
    if a.chapter not in chapters():
        print(f"error: unknown chapter {a.chapter!r}; accepted: {', '.join(chapters())}", file=sys.stderr)
        return 2
    if a.profile not in PROFILES:
        print(f"error: unknown profile {a.profile!r}; accepted: {', '.join(PROFILES)}", file=sys.stderr)
        return 2
    if a.plan:
        print("\n".join(plan(a.chapter, a.profile, Path(a.reference))))
        return 0
    lines, _ = compare(a.chapter, a.profile, Path(a.results), Path(a.reference))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
