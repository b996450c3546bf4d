"""Chapter reports: ``results/<profile>/<chapter>/REPORT.md`` with its figures and tables.

A chapter's ``reproductions/<chapter>/report.py`` defines ``build(ctx) -> list[Artefact]``; it
reads records only (never trains), so a report can be rebuilt at any time, also from a sweep that
is half done. ``build`` returns the artefacts, or ``(artefacts, notes)`` when the chapter's
closing notes depend on the records. This module writes the parts every report shares: the budget
banner, the commit the records came from, the record counts and failures, the table of every
table/figure id with its status and the script that drew it, and ``claims.json`` (every verdict of
the report, read by :func:`write_claims_page` to draw ``results/CLAIMS.md``).

A report is a function of the records and the code: it holds no time of drawing, so a redraw from
the same records and a clean checkout gives the same bytes. A report drawn from a checkout whose
tracked files differ from its commit says so in bold and names the files.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import os
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from harness.config import PROFILES, load_chapter
from harness.records import Record, stale_line, write_bytes_atomic
from harness.verdicts import Verdict
from harness.versions import REPO_ROOT, git_commit

BUDGET_LABEL = {
    "smoke": "SMOKE budget: a pipeline check only. The numbers below say nothing about the algorithms.",
    "quick": "REDUCED budget (quick profile): far fewer steps, tasks and seeds than the thesis; read the numbers as early-training snapshots.",
    "medium": "REDUCED budget (medium profile): sized to decide one claim on a small machine, with fewer tasks and steps than the thesis.",
    "full": "Full budget: the thesis's own protocol.",
}
# "generated": drawn from this run's records in full (at the report's budget, which may be reduced);
# "partial": some of its parts are missing; "not run": no records for it at this profile.
STATUSES = ("generated", "partial", "not run", "missing", "failed")


@dataclass
class Artefact:
    """One table or figure id of the thesis, and what this run made of it."""

    id: str
    title: str
    status: str
    files: list[Path] = field(default_factory=list)
    thesis: str = ""
    ours: str = ""
    budget: str = ""
    markdown: str = ""
    verdict: str = ""  # the id table's verdict cell; drawn from ``claims`` when left empty
    script: str = ""  # the file that drew it (its ``__file__``): the id table names it
    claims: list[Verdict] = field(default_factory=list)  # the thesis's claims this id tests

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"artefact status {self.status!r} not in {STATUSES}")

    def verdict_cell(self) -> str:
        if self.verdict or not self.claims:
            return self.verdict
        if len(self.claims) == 1:
            return self.claims[0].cell()
        return "; ".join(f"{v.claim}: {v.cell()}" for v in self.claims)


COMPUTED_VERSIONS = ("numpy", "scipy", "torch", "matplotlib", "pybullet")


def _fingerprint(key: str, profile: str, sources) -> str:
    import hashlib
    from importlib import metadata

    h = hashlib.sha256(f"{key}\0{profile}".encode())
    paths: set[Path] = set()
    for src in sources:
        p = Path(src.__file__) if hasattr(src, "__file__") else Path(src)
        paths |= set(p.rglob("*.py")) if p.is_dir() else {p}
    def name(q: Path) -> str:  # the same on every checkout
        q = q.resolve()
        return q.relative_to(REPO_ROOT).as_posix() if q.is_relative_to(REPO_ROOT) else q.name

    for p in sorted(paths, key=name):
        h.update(name(p).encode() + b"\0" + p.read_bytes())
    for name in COMPUTED_VERSIONS:
        with __import__("contextlib").suppress(metadata.PackageNotFoundError):
            h.update(f"{name}=={metadata.version(name)}".encode())
    return h.hexdigest()


def computed_once(ctx: ReportContext, key: str, sources, build) -> list[Artefact]:
    """Artefacts that no record lies behind (exact curves, renders, small fits computed while the report
    is drawn), reused while their inputs are unchanged.

    ``build()`` runs when ``figures/<key>.computed.json`` is missing, names other inputs or lists a file
    that is gone, or ``AZIZ_RECOMPUTE=1``; otherwise the stored artefacts are returned as they were. The
    fingerprint covers ``sources`` (modules, files or folders: their bytes), the profile and the
    versions of :data:`COMPUTED_VERSIONS`, never the machine: another CPU's last-bit float differences
    (libm's FMA paths, BLAS, the software rasteriser) would otherwise move a few pixels and printed
    digits, and a redraw of unchanged code and records would not be byte-identical. These artefacts
    carry no :class:`Verdict` claims (their ``verdict`` cell is text)."""
    store = ctx.figures_dir / f"{key}.computed.json"
    fp = _fingerprint(key, ctx.profile, sources)
    if store.exists() and os.environ.get("AZIZ_RECOMPUTE") != "1":
        try:
            saved = json.loads(store.read_text())
            arts = [Artefact(**{**a, "files": [ctx.out_dir / f for f in a["files"]]}) for a in saved["artefacts"]]
            if saved.get("fingerprint") == fp and all(f.exists() for a in arts for f in a.files):
                return arts
        except (ValueError, TypeError, KeyError):
            pass  # unreadable: computed again below
    arts = build()
    if any(a.claims for a in arts):
        raise ValueError(f"computed_once({key!r}): artefacts with claims are drawn from records, not stored")
    rows = [{**{k: getattr(a, k) for k in ("id", "title", "status", "thesis", "ours", "budget", "markdown", "verdict", "script")},
             "files": [Path(f).resolve().relative_to(ctx.out_dir.resolve()).as_posix() for f in a.files]} for a in arts]
    write_bytes_atomic(store, (json.dumps({"fingerprint": fp, "artefacts": rows}, indent=1, ensure_ascii=False) + "\n").encode())
    return arts


def drawn_by(module, built: Artefact | list[Artefact]) -> list[Artefact]:
    """The artefacts a script's ``build`` returned, each naming that script (the id table's column)
    unless it names another already."""
    arts = built if isinstance(built, list) else [built]
    for a in arts:
        a.script = a.script or module.__file__
    return arts


def steps_label(x: int, k_from: int = 1000) -> str:
    """``1000000`` → ``1M``, ``50000`` → ``50k`` (from ``k_from`` on, whole thousands only), else the number."""
    if x >= 1_000_000 and x % 1_000_000 == 0:
        return f"{x // 1_000_000}M"
    if x >= k_from and x % 1000 == 0:
        return f"{x // 1000}k"
    return str(x)


@dataclass
class ReportContext:
    chapter: str
    profile: str
    results_root: Path
    cfg: dict[str, Any]
    reference: dict[str, Any]
    out_dir: Path

    @property
    def figures_dir(self) -> Path:
        return self.out_dir / "figures"

    @property
    def tables_dir(self) -> Path:
        return self.out_dir / "tables"

    def rel(self, path: Path) -> str:
        return os.path.relpath(Path(path), self.out_dir)

    def image(self, path: Path, alt: str = "") -> str:
        """Markdown for a PNG, linking its PDF twin when there is one."""
        path = Path(path)
        pdf = path.with_suffix(".pdf")
        link = f" ([PDF]({self.rel(pdf)}))" if pdf.exists() else ""
        return f"![{alt}]({self.rel(path)}){link}"


def load_reference(chapter: str) -> dict[str, Any]:
    from harness.config import chapter_dir

    path = chapter_dir(chapter) / "reference.yaml"
    if not path.exists():
        return {}
    with open(path) as fh:
        return yaml.safe_load(fh) or {}


def md_table(header: list[str], rows: list[list[Any]]) -> str:
    """A Markdown table; ``|`` and line breaks inside cells are escaped."""
    def esc(s: Any) -> str:
        return str(s).replace("|", "\\|").replace("\n", " ")

    out = ["| " + " | ".join(esc(h) for h in header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(esc(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def _report_module(chapter: str):
    """``reproductions.<chapter>.report``, or ``report.py`` of a chapter found on ``AZIZ_CHAPTERS``."""
    from harness.config import REPRODUCTIONS, chapter_dir

    d = chapter_dir(chapter)
    if d.parent == REPRODUCTIONS:
        return importlib.import_module(f"reproductions.{chapter}.report")
    spec = importlib.util.spec_from_file_location(f"_chapter_report_{chapter}", d / "report.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def df_to_markdown(df) -> str:
    """A pandas DataFrame as a Markdown table (index included), without the tabulate dependency."""
    if df is None or df.empty:
        return ""
    header = [str(df.index.name or "")] + [str(c) for c in df.columns]
    rows = [[str(i)] + ["" if v is None or (isinstance(v, float) and v != v) else str(v) for v in r] for i, r in zip(df.index, df.itertuples(index=False))]
    return md_table(header, rows)


def dirty_files(root: Path = REPO_ROOT, ignore: Path | None = None) -> list[str]:
    """Tracked files that differ from the checkout's commit (none outside a git checkout); files
    under ``ignore`` (the results folder: generated output, not code) are left out."""
    try:
        out = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                             capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return []
    files = sorted(line[3:].strip() for line in out.splitlines() if line.strip())
    if ignore is not None:
        try:
            skip = Path(ignore).resolve().relative_to(Path(root).resolve()).as_posix().rstrip("/") + "/"
        except ValueError:
            skip = None
        if skip and skip != "./":
            files = [f for f in files if not f.startswith(skip)]
    return files


def provenance(records, chapter: str, profile: str, results_root: Path) -> list[str]:
    """The lines under the banner: the command, the commit(s) of the records (their ``git_commit``)
    and, in bold, a checkout that differs from its commit. No time: a redraw gives the same bytes."""
    commits = sorted({str(c) for c in records.get("git_commit", []) if isinstance(c, str) and c}) if not records.empty else []
    shown = ", ".join(f"`{c}`" for c in commits) if commits else "none recorded"
    lines = [f"Drawn by `python -m harness report {chapter} --profile {profile}` from records only; the records were "
             f"run at commit{'s' if len(commits) > 1 else ''} {shown}.", ""]
    lines += machine_speed(records)
    dirty = dirty_files(ignore=results_root)
    if dirty:
        lines += [f"**Drawn from a checkout that differs from commit `{(git_commit() or '?').split('+')[0]}`:** "
                  + ", ".join(f"`{f}`" for f in dirty) + ". Commit these and redraw before committing the report.", ""]
    return lines


def provenance_data(records, chapter: str, profile: str, results_root: Path) -> dict[str, Any]:
    """What :func:`provenance` says, as data (``provenance.json`` beside the report): the command, the
    records' commits, per machine its records and speed probes, and the tracked files that differ."""
    import pandas as pd

    commits = sorted({str(c) for c in records.get("git_commit", []) if isinstance(c, str) and c}) if not records.empty else []
    machines = []
    if not records.empty and "machine" in records:
        probes = pd.to_numeric(records["cpu_probe_s"], errors="coerce") if "cpu_probe_s" in records else None
        for name, idx in records.groupby(records["machine"].fillna("not named")).groups.items():
            p = probes.loc[idx].dropna() if probes is not None else pd.Series(dtype=float)
            machines.append({"machine": str(name), "records": len(idx),
                             "cpu_probe_s": {"median": round(float(p.median()), 4), "min": round(float(p.min()), 4),
                                             "max": round(float(p.max()), 4)} if len(p) else None})
    return {"command": f"python -m harness report {chapter} --profile {profile}", "records_commits": commits,
            "machines": machines, "dirty_files": dirty_files(ignore=results_root)}


def _effect_cells(v: Verdict) -> tuple[str, str]:
    """A verdict's effects as "effect [95 % CI]" and "n" cells (one entry per effect)."""
    eff, ns = [], []
    for e in v.effects:
        d = e.digits
        ci = f" [{e.low:+.{d}f}, {e.high:+.{d}f}]" if np.isfinite(e.low) else f" ({e.no_interval or 'no interval'})"
        eff.append(f"{e.name} {e.estimate:+.{d}f}{ci}")
        ns.append(str(e.n_a) if e.n_b is None else f"{e.n_a}/{e.n_b}{' paired' if e.paired else ''}")
    return "; ".join(eff) or "—", "; ".join(ns) or "—"


def answers(artefacts: list[Artefact], ctx: ReportContext, headline: str = "") -> list[str]:
    """The report's first section: every claim the chapter tests with its verdict, effect, interval and
    n, and the chapter's headline figure (``headline``: an artefact id; its first PNG)."""
    rows = []
    for a in artefacts:
        for v in a.claims:
            effect, n = _effect_cells(v)
            link = f"[{a.id}](#{_anchor(f'{a.id}: {a.title}')})"
            rows.append([link, v.claim, f"**{v.shown_label}**", effect, n])
    out = ["## Answers: the thesis's claims and their verdicts", ""]
    if rows:
        out += [md_table(["id", "claim", "verdict", "effect [95 % CI]", "n"], rows), "",
                "Each verdict's notes, caveats and the thesis's words are in its section below; the rules are in "
                "\"How to read this report\".", ""]
    else:
        out += ["No claim of the thesis is tested by this chapter's records at this profile.", ""]
    fig = next((a for a in artefacts if a.id == headline), None)
    png = next((Path(f) for f in (fig.files if fig else []) if Path(f).suffix == ".png"), None)
    if png is not None:
        out += [f"**{fig.id}**, {fig.title}:", "", ctx.image(png, fig.id), ""]
    return out


# Machines whose median probes are further apart than this ratio ran at different speeds, and wall-clock
# axes mix them (one machine here has run Hopper SAC at 56 steps/s and, a later session, at 15).
SPEED_SPREAD = 1.5


def machine_speed(records) -> list[str]:
    """A line on how fast the records' machines were (``cpu_probe_s``, see
    :func:`harness.versions.speed_probe`), per machine (``machine``: CPU model and clock, see
    :func:`harness.aggregate.load_records`), in bold when two machines' median probes are more than
    :data:`SPEED_SPREAD` apart; nothing when no record holds a probe.

    Machines are compared by their medians, not by the fastest and slowest single probe: on one machine
    here the probe ranges over 2x (0.009 to 0.019 s) with the load on the other hardware thread of its
    core when a job starts, while the jobs' own speed does not follow it. A machine that slowed down
    between sessions but reports the same CPU model and clock is one group here; its range shows it.
    """
    import numpy as np
    import pandas as pd

    if records.empty or "cpu_probe_s" not in records:
        return []
    probes = pd.to_numeric(records["cpu_probe_s"], errors="coerce")
    ok = (probes > 0) & np.isfinite(probes)
    if not ok.any():
        return []
    machines = (records["machine"] if "machine" in records else pd.Series([None] * len(records), index=records.index))
    machines = machines.where(machines.notna(), "a machine not named in the records")
    older = int((~ok).sum())
    groups = []  # (median, machine, n, lo, hi), fastest first
    for name, p in probes[ok].groupby(machines[ok]):
        groups.append((float(p.median()), str(name), len(p), float(p.min()), float(p.max())))
    groups.sort()

    def plural(n: int, word: str) -> str:
        return f"{n} {word}{'s' if n != 1 else ''}"

    def one(g) -> str:
        med, _, n, lo, hi = g
        return f"median {med:.3f} s, from {lo:.3f} to {hi:.3f} s over {plural(n, 'record')}"

    head = "Machine speed when each attempt started (`cpu_probe_s`, a fixed Python workload's CPU seconds; lower is faster): "
    tail = f" ({plural(older, 'older record')} without the probe)" if older else ""
    if len(groups) == 1:
        text = head + f"one machine ({groups[0][1]}), {one(groups[0])}{tail}."
    else:
        text = (head + f"{len(groups)} machines{tail}: "
                + "; ".join(f"{g[1]}: {one(g)}" for g in groups) + ".")
        ratio = groups[-1][0] / groups[0][0]
        if ratio > SPEED_SPREAD:
            text += (f" **The slowest machine's median probe is {ratio:.1f}× the fastest's: wall-clock times and axes mix "
                     "machines of different speed; compare them in env steps, or between records of one machine.**")
        else:
            text += f" Their medians are within {SPEED_SPREAD}× of each other: alike in speed by this probe."
    return [text, ""]


def _script_cell(a: Artefact) -> str:
    return f"`{Path(a.script).name}`" if a.script else "—"


def _claim_rows(chapter: str, profile: str, artefacts: list[Artefact], glance: tuple[str, ...] = ()) -> list[dict]:
    """``claims.json``'s rows; ``headline`` marks the claims whose text starts with one of ``glance``
    (a chapter report's ``GLANCE``), which the README's "Results at a glance" shows."""
    rows = []
    for a in artefacts:
        for v in a.claims:
            rows.append({"chapter": chapter, "profile": profile, "id": a.id, "section": f"{a.id}: {a.title}",
                         "claim": v.claim, "quote": v.quote, "label": v.label, "cell": v.cell(),
                         "caveat": v.caveat, "headline": v.claim.startswith(tuple(glance)) if glance else False})
    return rows


def build_chapter_report(chapter: str, profile: str, results_root: Path) -> Path:
    from harness.aggregate import load_records, stale_record_dirs

    if profile not in PROFILES:
        from harness.errors import unknown

        raise unknown("profile", profile, PROFILES)
    cfg = load_chapter(chapter)
    out_dir = Path(results_root) / profile / chapter
    out_dir.mkdir(parents=True, exist_ok=True)
    ctx = ReportContext(chapter, profile, Path(results_root), cfg, load_reference(chapter), out_dir)
    module = _report_module(chapter)
    built = module.build(ctx)
    artefacts, notes = built if isinstance(built, tuple) else (built, getattr(module, "NOTES", ""))

    records = load_records(results_root, profile, chapter)
    lines = [f"# {cfg.get('title', chapter)}", ""]
    lines += [f"**Profile: `{profile}`.** {BUDGET_LABEL[profile]}", ""]
    foot = provenance(records, chapter, profile, Path(results_root))
    if any(line.startswith("**Drawn from a checkout that differs") for line in foot):
        lines += ["**Drawn from uncommitted code**: see Provenance at the end.", ""]
    lines += answers(artefacts, ctx, getattr(module, "HEADLINE", ""))

    lines += ["## Records", ""]
    stale = stale_record_dirs(results_root, profile, chapter)
    if stale:
        lines += [f"**Stale records:** {stale_line(stale)}. They are left out of every count, figure, "
                  "table and verdict below:", ""]
        lines += [f"- {d.parent.name} {d.name.split('__')[0]} ({ctx.rel(d)})" for d in stale] + [""]
    if records.empty:
        lines += ["No records yet: run `python -m harness run " + chapter + f" --profile {profile}`.", ""]
    else:
        counts = records.groupby(["experiment", "state"]).size().unstack(fill_value=0)
        states = ["complete", "incomplete", "failed"] + (["corrupt"] if "corrupt" in counts.columns else [])
        rows = [[exp] + [str(counts.loc[exp].get(s, 0)) for s in states] for exp in counts.index]
        lines += [md_table(["experiment", *states], rows), ""]
        for state, heading in (("corrupt", "**Corrupt records** (left out of every figure; `run` sets their files aside and reruns them):"),
                               ("incomplete", "**Incomplete records** (running, interrupted or killed; `run` resumes them):")):
            if (records["state"] == state).any():
                lines += [heading, ""] + [
                    f"- {r['experiment']} {r['algorithm']} {r['env']} seed {r['seed']}"
                    + (f": {Record(r['path']).check()}" if state == "corrupt" else "") + f" ({ctx.rel(Path(r['path']))})"
                    for _, r in records[records["state"] == state].iterrows()] + [""]
        failed = records[records["state"] == "failed"]
        if not failed.empty:
            lines += ["**Failed jobs** (each is a finding, not a gap; the traceback is in the record's `summary.json`):", ""]
            for _, r in failed.iterrows():
                lines += [f"- {r['experiment']} {r['algorithm']} {r['env']} seed {r['seed']}: `{r['error']}` ({ctx.rel(Path(r['path']))})"]
            lines += [""]

    lines += ["## Tables and figures of the chapter", ""]
    rows = [[a.id, a.title, _script_cell(a), a.status, a.thesis or "—", a.ours or "—", a.budget or "—",
             a.verdict_cell() or "—"] for a in artefacts]
    lines += [md_table(["id", "content", "script", "status", "thesis", "this run", "budget", "verdict"], rows), ""]
    for a in artefacts:
        if not a.markdown and not a.files:
            continue
        lines += [f"### {a.id}: {a.title}", ""]
        if a.markdown:
            lines += [a.markdown.rstrip(), ""]
        for f in a.files:
            if Path(f).suffix == ".png" and ctx.image(Path(f), a.id) in lines:  # the headline figure, under Answers
                lines += [f"The figure is shown under [Answers](#answers-the-thesiss-claims-and-their-verdicts) "
                          f"([PNG]({ctx.rel(Path(f))})).", ""]
            elif Path(f).suffix == ".png":
                lines += [ctx.image(Path(f), a.id), ""]
            elif Path(f).suffix in (".csv", ".md"):
                lines += [f"Data: [{Path(f).name}]({ctx.rel(Path(f))})", ""]
    if notes:
        lines += ["## How to read this report", "", notes.strip(), ""]
    lines += ["## Provenance", "", *foot, "Also in [provenance.json](provenance.json).", ""]
    write_bytes_atomic(out_dir / "provenance.json",
                       (json.dumps(provenance_data(records, chapter, profile, Path(results_root)), indent=1) + "\n").encode())
    path = out_dir / "REPORT.md"
    write_bytes_atomic(path, ("\n".join(lines) + "\n").encode())
    claims = _claim_rows(chapter, profile, artefacts, tuple(getattr(module, "GLANCE", ())))
    write_bytes_atomic(out_dir / "claims.json", (json.dumps(claims, indent=1, ensure_ascii=False) + "\n").encode())
    return path


# ------------------------------------------------------------------------------ results/CLAIMS.md


def _anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces to hyphens."""
    keep = "".join(ch for ch in heading.lower() if ch.isalnum() or ch in " -_")
    return keep.replace(" ", "-")


def collect_claims(results_root: Path) -> tuple[dict, dict, list[str]]:
    """Every report's ``claims.json`` under ``results_root``: {(chapter, id, claim): {profile: row}},
    the thesis's words per claim, and the profiles that have any, largest first."""
    from harness.config import chapters

    order = [p for p in ("full", "medium", "quick", "smoke") if p in PROFILES]
    by_claim: dict[tuple[str, str, str], dict[str, dict]] = {}
    quotes: dict[tuple[str, str, str], str] = {}
    for chapter in chapters():
        for profile in order:
            path = Path(results_root) / profile / chapter / "claims.json"
            if not path.exists():
                continue
            for row in json.loads(path.read_text()):
                key = (chapter, row["id"], row["claim"])
                by_claim.setdefault(key, {})[profile] = row
                quotes.setdefault(key, row["quote"])
    return by_claim, quotes, [p for p in order if any(p in v for v in by_claim.values())]


def write_claims_page(results_root: Path) -> Path:
    """``results/CLAIMS.md``: every thesis claim a chapter tests, one row each, with its verdict in
    every profile that has a report (read from each report's ``claims.json``)."""

    results_root = Path(results_root)
    by_claim, quotes, present = collect_claims(results_root)
    lines = ["# The thesis's claims and what the records say", "",
             "Every claim of the thesis that a chapter's report tests, one row each, with its verdict in every profile "
             "that has records (drawn by `make figures` from each report's `claims.json`; the rules are "
             "`harness/verdicts.py`'s, see [docs/reports.md](../docs/reports.md)). A verdict of a profile other than "
             "`full` holds at that budget only.", ""]
    rows = []
    for (chapter, art_id, claim), per in by_claim.items():
        quote = quotes[(chapter, art_id, claim)]
        cells = []
        for p in present:
            row = per.get(p)
            if row is None:
                cells.append("—")
                continue
            link = f"{p}/{chapter}/REPORT.md#{_anchor(row['section'])}"
            caveat = f" *Caveat:* {row['caveat']}" if row.get("caveat") else ""
            cells.append(f"[{row['cell']}]({link}){caveat}")
        rows.append([chapter, art_id, claim, quote or "(not a sentence of the thesis: see the report)"] + cells)
    lines += [md_table(["chapter", "id", "claim", "the thesis says"] + [f"verdict: {p}" for p in present], rows), ""]
    path = results_root / "CLAIMS.md"
    write_bytes_atomic(path, ("\n".join(lines) + "\n").encode())
    if results_root.resolve() == (REPO_ROOT / "results").resolve():
        _write_glance(REPO_ROOT / "README.md", by_claim, present)
    return path


GLANCE_START = "<!-- results-at-a-glance:"
GLANCE_END = "<!-- /results-at-a-glance -->"


def glance_table(by_claim: dict[tuple[str, str, str], dict[str, dict]], present: list[str]) -> str:
    """The headline claims (``headline`` rows of the reports' ``claims.json``), each with its verdict in
    the largest profile that has one, linked to CLAIMS.md's row source (the report section)."""
    rows = []
    for (chapter, _art_id, claim), per in by_claim.items():
        profile = next((p for p in present if p in per), None)
        if profile is None or not per[profile].get("headline"):
            continue
        row = per[profile]
        rows.append([chapter, claim, f"[{row['cell']}](results/{profile}/{chapter}/REPORT.md#{_anchor(row['section'])})",
                     f"`{profile}`"])
    return md_table(["chapter", "claim", "verdict (largest profile with records)", "profile"], rows) if rows else ""


def _write_glance(readme: Path, by_claim, present) -> None:
    """Put :func:`glance_table` between the README's glance markers (nothing when it has none)."""
    if not readme.exists():
        return
    text = readme.read_text()
    if GLANCE_START not in text or GLANCE_END not in text:
        return
    head, rest = text.split(GLANCE_START, 1)
    marker, _ = rest.split("\n", 1)
    _, tail = rest.split(GLANCE_END, 1)
    body = glance_table(by_claim, present)
    new = f"{head}{GLANCE_START}{marker}\n{body + chr(10) if body else ''}{GLANCE_END}{tail}"
    if new != text:
        write_bytes_atomic(readme, new.encode())


if __name__ == "__main__":  # python -m harness.report claims [RESULTS]: redraw results/CLAIMS.md from the reports
    import sys

    if len(sys.argv) < 2 or sys.argv[1] != "claims":
        sys.exit("usage: python -m harness.report claims [RESULTS]")
    print(write_claims_page(Path(sys.argv[2] if len(sys.argv) > 2 else "results")))
