"""A reproduction's verdicts set beside the committed reference's (harness.compare)."""

import json

from harness import compare


def _write(root, rows, profile="quick", chapter="ch3"):
    d = root / profile / chapter
    d.mkdir(parents=True)
    (d / "claims.json").write_text(json.dumps(rows))


def _row(cid, claim, label, cell=None):
    return {"id": cid, "claim": claim, "label": label, "cell": cell or f"{label} (effect)"}


def test_agreeing_differing_and_one_sided_claims_are_named(tmp_path):
    runs, ref = tmp_path / "runs", tmp_path / "results"
    _write(runs, [_row("Claims", "Hopper faster", "supported", "supported (+416 [+284, +551])"),
                  _row("Claims", "HalfCheetah behind", "not resolved"), _row("Fig 3.5", "new claim", "not resolved")])
    _write(ref, [_row("Claims", "Hopper faster", "supported"),
                 _row("Claims", "HalfCheetah behind", "contradicted", "contradicted (+1732 [+1078, +2318])"),
                 _row("Claims", "Walker", "not testable at this budget")])
    lines, counts = compare.compare("ch3", "quick", runs, ref)
    assert counts == {"agree": 1, "differ": 1, "only here": 1, "only in the reference": 1}
    text = "\n".join(lines)
    assert "agrees         Claims: Hopper faster: supported" in text
    assert "DIFFERS        Claims: HalfCheetah behind" in text and "reference: contradicted (+1732" in text
    assert "only here      Fig 3.5: new claim" in text and "reference only Claims: Walker" in text
    assert "reference: 3 verdicts" in compare.plan("ch3", "quick", ref)[0]


def test_a_profile_without_reference_says_so(tmp_path, capsys):
    runs = tmp_path / "runs"
    _write(runs, [_row("Claims", "Hopper faster", "not testable at this budget")], profile="smoke")
    lines, counts = compare.compare("ch3", "smoke", runs, tmp_path / "results")
    assert "no reference for this profile" in lines[0] and counts["only here"] == 1
    assert compare.plan("ch3", "smoke", tmp_path / "results")[0].startswith("reference: none for ch3 at profile smoke")
    assert compare.main(["ch9", "--profile", "smoke"]) == 2 and "unknown chapter 'ch9'" in capsys.readouterr().err
    assert compare.main(["ch3", "--profile", "huge"]) == 2 and "unknown profile 'huge'" in capsys.readouterr().err
