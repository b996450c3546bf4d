"""A module move is not a change of method: the committed records of a task whose entry moved keep their
config hashes, so that the configs naming the new place find them (harness.config.MOVED_NAMES)."""

import json

import pytest

from harness.algorithms import import_object
from harness.config import jobs_for, load_chapter
from harness.identity import MOVED_NAMES, NAME_KEYS, config_hash
from harness.records import Record, folder_hash
from tests.conftest import ROOT

RESULTS = ROOT / "results"
OLD_NAMES = {old: new for new, old in MOVED_NAMES.items()}


def _records_made_with_old_names() -> list:
    found = []
    for job_file in sorted(RESULTS.glob("*/*/*/*/job.json")):
        config = json.loads(job_file.read_text()).get("config") or {}
        if any(config.get(key) in OLD_NAMES for key in NAME_KEYS if isinstance(config.get(key), str)):
            found.append((job_file.parent, config))
    return found


RECORDS = _records_made_with_old_names()


def test_committed_records_made_under_the_old_names_exist():
    # the checks below read something: chapters 4, 6 and 7 have records made under the old entries
    chapters = {folder.parents[1].name for folder, _ in RECORDS}
    assert {"ch4", "ch6", "ch7"} <= chapters, chapters


def test_a_record_made_under_an_old_name_has_the_hash_of_its_config_under_the_new_one():
    wrong = []
    for folder, config in RECORDS:
        moved = {k: OLD_NAMES.get(v, v) if k in NAME_KEYS and isinstance(v, str) else v for k, v in config.items()}
        assert moved != config
        if config_hash(moved) != folder_hash(folder) or config_hash(config) != folder_hash(folder):
            wrong.append(str(folder.relative_to(ROOT)))
    assert not wrong, f"records whose folder hash the moved names no longer give: {wrong[:5]} ({len(wrong)} in all)"


# (profile, chapter) of every record made under an old name
PROFILE_CHAPTERS = sorted({(folder.parents[2].name, folder.parents[1].name) for folder, _ in RECORDS})


@pytest.mark.parametrize("profile,chapter", PROFILE_CHAPTERS)
def test_the_current_config_finds_every_complete_record_made_under_an_old_name(profile, chapter):
    """Every complete record made under an old name, as committed, is one of the jobs the config resolves
    now (none left stale by the move)."""
    _, jobs = jobs_for(chapter, profile)
    current = {job.record_dir(RESULTS) for job in jobs}
    complete = {folder for folder, _ in RECORDS
                if (folder.parents[2].name, folder.parents[1].name) == (profile, chapter)
                and Record(folder).state() == "complete"}
    assert complete, f"no complete {profile} record of {chapter} made under an old name"
    assert complete <= current, sorted(str(p.relative_to(RESULTS)) for p in complete - current)[:5]


def test_every_new_name_imports_and_names_what_a_config_uses():
    used = {spec["entry"] for ch in ("ch6", "ch7") for spec in load_chapter(ch)["algorithms"].values()}
    for new, old in MOVED_NAMES.items():
        assert callable(import_object(new)), new
        assert new != old and new not in OLD_NAMES, new  # no chains: a name moves once, from where records knew it
    assert used <= set(MOVED_NAMES), used - set(MOVED_NAMES)


def test_config_hash_substitutes_moved_names_in_every_key_that_names_an_object():
    new, old = next(iter(MOVED_NAMES.items()))
    assert config_hash({"entry": new, "x": 1}) == config_hash({"entry": old, "x": 1})
    assert config_hash({"env_entry_point": new}) == config_hash({"env_entry_point": old})
    assert config_hash({"eval_hooks": [new, "m:f"]}) == config_hash({"eval_hooks": [old, "m:f"]})
    # only those keys, and only whole names: a parameter that happens to hold the string is data
    assert config_hash({"params": {"entry": new}}) != config_hash({"params": {"entry": old}})
    assert config_hash({"entry": new + "x"}) != config_hash({"entry": old + "x"})
