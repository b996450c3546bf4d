"""Artefacts computed while a report is drawn are stored with their inputs' fingerprint and reused."""

import json

import pytest

from harness.report import Artefact, ReportContext, computed_once


def _ctx(tmp_path):
    out = tmp_path / "results" / "quick" / "chX"
    (out / "figures").mkdir(parents=True)
    return ReportContext("chX", "quick", tmp_path / "results", {}, {}, out)


def test_a_computed_artefact_is_reused_until_its_inputs_change(tmp_path, monkeypatch):
    ctx = _ctx(tmp_path)
    source = tmp_path / "source.py"
    source.write_text("A = 1\n")
    calls = []

    def build():
        calls.append(1)
        f = ctx.figures_dir / "fig.png"
        f.write_bytes(b"png %d" % len(calls))  # another "CPU": other bytes on every build
        return [Artefact("Fig 1", "a figure", "generated", files=[f], ours=f"build {len(calls)}", verdict="text")]

    first = computed_once(ctx, "k", [source], build)
    again = computed_once(ctx, "k", [source], build)
    assert len(calls) == 1 and again[0].ours == "build 1" and again[0].files == first[0].files
    assert (ctx.figures_dir / "fig.png").read_bytes() == b"png 1"
    stored = json.loads((ctx.figures_dir / "k.computed.json").read_text())
    assert stored["artefacts"][0]["files"] == ["figures/fig.png"]
    source.write_text("A = 2\n")  # a changed input is computed again
    assert computed_once(ctx, "k", [source], build)[0].ours == "build 2"
    (ctx.figures_dir / "fig.png").unlink()  # a missing file too
    assert computed_once(ctx, "k", [source], build)[0].ours == "build 3"
    monkeypatch.setenv("AZIZ_RECOMPUTE", "1")  # and on request
    assert computed_once(ctx, "k", [source], build)[0].ours == "build 4"
    monkeypatch.delenv("AZIZ_RECOMPUTE")
    (ctx.figures_dir / "k.computed.json").write_text("{not json")  # a damaged store is recomputed
    assert computed_once(ctx, "k", [source], build)[0].ours == "build 5"
    # another profile is another input
    other = ReportContext("chX", "medium", ctx.results_root, {}, {}, ctx.out_dir)
    assert computed_once(other, "k", [source], build)[0].ours == "build 6"


def test_artefacts_with_claims_are_refused(tmp_path):
    from harness import verdicts as V

    ctx = _ctx(tmp_path)
    art = Artefact("Fig 1", "a figure", "generated", claims=[V.Verdict(V.SUPPORTED, "x")])
    with pytest.raises(ValueError, match="claims"):
        computed_once(ctx, "k", [], lambda: [art])
