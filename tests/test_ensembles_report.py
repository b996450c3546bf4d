"""The notes that chapters 6 and 7 write on the data behind their records."""

import pandas as pd

from imagedata.binary import DATASETS
from reproductions.ensembles import DATA_SET_NAMES, data_notes


def _records(**cols):
    return pd.DataFrame(cols)


def test_every_data_set_has_a_name():
    assert set(DATA_SET_NAMES) == set(DATASETS)


def test_a_stand_in_is_named_with_what_it_replaces_and_where():
    df = _records(data_source=["CIFAR-10 (JPEG copy)", "Fashion-MNIST (IDX files)"], data_stand_in=[False, True],
                  data_wanted=["cifar10", "mnist"], data_set=["cifar10", "fashion-mnist"])
    notes = data_notes(df, stand_in_where="in Figure 6.2")
    assert notes[0] == "- **Data used by these records:** CIFAR-10 (JPEG copy), Fashion-MNIST (IDX files)."
    assert notes[1].startswith("  The CIFAR-10 images come from a copy re-encoded as JPEG")
    assert notes[2] == "- **Stand-in:** MNIST was not found; Fashion-MNIST is used instead in Figure 6.2."


def test_original_data_gets_neither_the_jpeg_caveat_nor_a_stand_in_line():
    df = _records(data_source=["CIFAR-10 (python batches)"], data_stand_in=[False], data_wanted=["cifar10"], data_set=["cifar10"])
    assert data_notes(df) == ["- **Data used by these records:** CIFAR-10 (python batches)."]
    assert data_notes(pd.DataFrame()) == []
