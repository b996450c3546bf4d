"""Tests of the image data readers on tiny files written here (and the shared JPEG copy if present)."""

import gzip
import io
import tarfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from imagedata import (
    CIFAR10_CLASSES,
    CIFAR10_MD5,
    CIFAR10_PAIRS,
    CIFAR10_SHA256,
    CIFAR10_URL,
    DATA_DIR_ENV,
    SOURCE_BATCHES,
    SOURCE_JPEG,
    DatasetNotFoundError,
    ImageDataset,
    binary_pair,
    class_counts,
    load_cifar10,
    load_digits_dataset,
    load_fashion_mnist,
    load_mnist,
    read_cifar10_batches,
    read_idx,
    read_image_folder,
    resolve_data_dir,
    stratified_indices,
    verify_checksum,
    write_cifar10_batch,
    write_idx,
)
from imagedata.idx import IDX_FILES

REPO = Path(__file__).resolve().parents[1]
SHARED_JPEG = REPO.parent / "shared" / "data" / "cifar10-jpeg.tar.gz"


@pytest.fixture(autouse=True)
def _no_env_data_dir(monkeypatch, tmp_path):
    # tests must not depend on (or fill) a data directory or cache of the machine
    monkeypatch.delenv(DATA_DIR_ENV, raising=False)
    monkeypatch.setenv("AZIZ_CACHE_DIR", str(tmp_path / "cache"))


# ---------------------------------------------------------------------------------- IDX


@pytest.mark.parametrize("suffix", ["", ".gz"])
@pytest.mark.parametrize("dtype", [np.uint8, np.int8, np.int16, np.int32, np.float32, np.float64])
def test_idx_round_trip(tmp_path, suffix, dtype):
    rng = np.random.default_rng(0)
    a = (rng.normal(size=(5, 4, 3)) * 50).astype(dtype)
    p = write_idx(tmp_path / f"a-idx3{suffix}", a)
    if suffix:
        assert p.read_bytes()[:2] == b"\x1f\x8b"
    b = read_idx(p)
    assert b.dtype == a.dtype and b.shape == a.shape
    np.testing.assert_array_equal(a, b)


def test_idx_header_is_standard(tmp_path):
    p = write_idx(tmp_path / "labels-idx1-ubyte", np.array([3, 1, 4], dtype=np.uint8))
    assert p.read_bytes() == bytes([0, 0, 8, 1, 0, 0, 0, 3, 3, 1, 4])


def test_idx_rejects_bad_files(tmp_path):
    (tmp_path / "junk").write_bytes(b"hello world")
    with pytest.raises(ValueError, match="not an IDX file"):
        read_idx(tmp_path / "junk")
    (tmp_path / "short").write_bytes(bytes([0, 0, 8, 1, 0, 0, 0, 9, 1, 2]))
    with pytest.raises(ValueError, match=r"shape \(9,\)"):
        read_idx(tmp_path / "short")
    with pytest.raises(ValueError, match="cannot store dtype"):
        write_idx(tmp_path / "x", np.zeros(3, dtype=np.complex64))


def _write_mnist_like(folder: Path, n_train=12, n_test=6, gz=True):
    folder.mkdir(parents=True)
    rng = np.random.default_rng(1)
    data = {
        "train_images": rng.integers(0, 256, (n_train, 28, 28), dtype=np.uint8),
        "train_labels": (np.arange(n_train) % 10).astype(np.uint8),
        "test_images": rng.integers(0, 256, (n_test, 28, 28), dtype=np.uint8),
        "test_labels": (np.arange(n_test) % 10).astype(np.uint8),
    }
    for key, stem in IDX_FILES.items():
        write_idx(folder / (stem + (".gz" if gz else "")), data[key])
    return data


@pytest.mark.parametrize("gz", [True, False])
def test_fashion_mnist_from_idx_files(tmp_path, gz):
    data = _write_mnist_like(tmp_path / "fashion-mnist", gz=gz)
    ds = load_fashion_mnist(tmp_path)
    assert ds.x_train.shape == (12, 1, 28, 28) and ds.x_train.dtype == np.float32
    assert ds.x_test.shape == (6, 1, 28, 28)
    np.testing.assert_allclose(ds.x_train[:, 0] * 255, data["train_images"], atol=1e-3)
    np.testing.assert_array_equal(ds.y_test, data["test_labels"])
    assert ds.y_train.dtype == np.int64 and ds.classes[9] == "Ankle boot"
    assert ds.source == "Fashion-MNIST (IDX files)"


def test_mnist_from_env_data_dir(tmp_path, monkeypatch):
    _write_mnist_like(tmp_path / "mnist")
    monkeypatch.setenv(DATA_DIR_ENV, str(tmp_path))
    assert resolve_data_dir() == tmp_path
    ds = load_mnist()
    assert ds.source == "MNIST (IDX files)" and len(ds.y_train) == 12


def test_missing_fashion_mnist_says_where_and_how(tmp_path, monkeypatch):
    import imagedata.idx as idx

    # the Debian copy may be installed on this machine: point its location somewhere empty
    monkeypatch.setattr(idx, "DEBIAN_FASHION_MNIST_DIR", tmp_path / "no-debian-copy")
    with pytest.raises(DatasetNotFoundError) as err:
        load_fashion_mnist(tmp_path / "nowhere")
    assert isinstance(err.value, FileNotFoundError)
    msg = str(err.value)
    assert str(tmp_path / "nowhere" / "fashion-mnist") in msg
    assert str(tmp_path / "no-debian-copy") in msg
    assert "apt-get install dataset-fashion-mnist" in msg


def test_debian_fashion_mnist_loads_when_installed(tmp_path):
    import imagedata.idx as idx

    if not (idx.DEBIAN_FASHION_MNIST_DIR / "train-images-idx3-ubyte.gz").exists():
        pytest.skip("Debian's dataset-fashion-mnist is not installed")
    ds = load_fashion_mnist(tmp_path / "nowhere")
    assert ds.x_train.shape == (60000, 1, 28, 28) and len(ds.y_test) == 10000


# --------------------------------------------------------------------- CIFAR-10 pickle batches


def _fake_batches(folder: Path, per_batch=4):
    folder.mkdir(parents=True)
    rng = np.random.default_rng(2)
    xs, ys = [], []
    for name in [f"data_batch_{i}" for i in range(1, 6)] + ["test_batch"]:
        x = rng.integers(0, 256, (per_batch, 3, 32, 32), dtype=np.uint8)
        y = rng.integers(0, 10, per_batch)
        write_cifar10_batch(folder / name, x, y)
        xs.append(x)
        ys.append(y)
    return xs, ys


def test_pickle_batches_from_folder_and_archive(tmp_path):
    xs, ys = _fake_batches(tmp_path / "cifar-10-batches-py")
    x_tr, y_tr, x_te, y_te = read_cifar10_batches(tmp_path / "cifar-10-batches-py")
    np.testing.assert_array_equal(x_tr, np.concatenate(xs[:5]))
    np.testing.assert_array_equal(y_te, ys[5])
    # channel order: the first 1024 values of a row are the red plane
    raw = np.concatenate(xs[:5]).reshape(20, -1)
    np.testing.assert_array_equal(x_tr[:, 0].reshape(20, -1), raw[:, :1024])

    ds = load_cifar10(tmp_path)
    assert ds.source == SOURCE_BATCHES and ds.x_train.shape == (20, 3, 32, 32)
    assert ds.x_train.dtype == np.float32 and 0.0 <= ds.x_train.min() and ds.x_train.max() <= 1.0

    archive_dir = tmp_path / "archive"
    archive_dir.mkdir()
    with tarfile.open(archive_dir / "cifar-10-python.tar.gz", "w:gz") as tf:
        tf.add(tmp_path / "cifar-10-batches-py", arcname="cifar-10-batches-py")
    ds2 = load_cifar10(archive_dir, classes=[int(ys[0][0])])
    assert set(ds2.y_train.tolist()) == {int(ys[0][0])}
    assert ds2.source == SOURCE_BATCHES


def test_pickle_batch_missing_file(tmp_path):
    _fake_batches(tmp_path / "b")
    (tmp_path / "b" / "test_batch").unlink()
    with pytest.raises(FileNotFoundError, match="lacks test_batch"):
        read_cifar10_batches(tmp_path / "b")


def test_download_constants_and_checksum_helper(tmp_path):
    assert CIFAR10_URL == "https://www.cs.toronto.edu/~kriz/cifar-10-python.tar.gz"
    assert len(CIFAR10_MD5) == 32 and len(CIFAR10_SHA256) == 64
    p = tmp_path / "f"
    p.write_bytes(b"abc")
    verify_checksum(p, md5="900150983cd24fb0d6963f7d28e17f72",
                    sha256="ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad")
    with pytest.raises(ValueError, match="md5 of .* expected 0+"):
        verify_checksum(p, md5="0" * 32)


# -------------------------------------------------------------- image folder / JPEG tarball


def _jpeg_bytes(rgb):
    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="JPEG", quality=95)
    return buf.getvalue()


def _tiny_jpeg_tarball(path: Path, counts=None, prefix=""):
    """Same layout as the shared copy: <split>/<class>/NNNN.jpg, flat-colour 32x32 images."""
    counts = counts or {"train": 3, "test": 2}
    with tarfile.open(path, "w:gz") as tf:
        for split, n in counts.items():
            for ci, cls in enumerate(CIFAR10_CLASSES[:4]):
                for k in range(n):
                    rgb = np.full((32, 32, 3), (20 * ci + k, 100, 200), dtype=np.uint8)
                    data = _jpeg_bytes(rgb)
                    info = tarfile.TarInfo(f"{prefix}{split}/{cls}/{k:04d}.jpg")
                    info.size = len(data)
                    tf.addfile(info, io.BytesIO(data))
    return path


def test_jpeg_tarball_reader_and_cache(tmp_path):
    tar = _tiny_jpeg_tarball(tmp_path / "cifar10-jpeg.tar.gz")
    cache = tmp_path / "mycache"
    ds = load_cifar10(tmp_path, classes=["bird", 3], cache_dir=cache)
    assert ds.source == SOURCE_JPEG == "CIFAR-10 (JPEG copy)"
    assert ds.x_train.shape == (6, 3, 32, 32) and ds.x_test.shape == (4, 3, 32, 32)
    assert ds.x_train.dtype == np.float32
    assert sorted(set(ds.y_train.tolist())) == [2, 3]  # official CIFAR-10 label indices
    bird0 = ds.x_train[ds.y_train == 2][0]
    np.testing.assert_allclose(bird0[:, 5, 5] * 255, (40, 100, 200), atol=4)  # JPEG is lossy
    cached = sorted(p.relative_to(cache).as_posix() for p in cache.rglob("*.npy"))
    assert len(cached) == 4 and all(p.endswith(("bird.npy", "cat.npy")) for p in cached)

    # the second load reads the cache only: a tarball that cannot be decoded any more proves it
    stamp = tar.stat()
    tar.write_bytes(tar.read_bytes()[:100] + b"\0" * (stamp.st_size - 100))
    import os
    os.utime(tar, ns=(stamp.st_atime_ns, stamp.st_mtime_ns))
    again = load_cifar10(tmp_path, classes=["bird", "cat"], cache_dir=cache)
    np.testing.assert_array_equal(again.x_train, ds.x_train)


def test_image_folder_directory_and_prefixed_tarball(tmp_path):
    tar = _tiny_jpeg_tarball(tmp_path / "x.tar.gz", prefix="copy/")
    ds_tar = read_image_folder(tar, cache_dir=False)
    assert ds_tar.classes == tuple(sorted(CIFAR10_CLASSES[:4]))
    assert len(ds_tar.y_train) == 12 and len(ds_tar.y_test) == 8
    root = tmp_path / "folder"
    with tarfile.open(tar) as tf:
        tf.extractall(root, filter="data")
    ds_dir = read_image_folder(root / "copy", cache_dir=False)
    np.testing.assert_array_equal(ds_dir.x_train, ds_tar.x_train)
    np.testing.assert_array_equal(ds_dir.y_test, ds_tar.y_test)
    with pytest.raises(ValueError, match="unknown class 'dog'"):
        read_image_folder(tar, load_classes=["dog"], cache_dir=False)


@pytest.mark.skipif(not SHARED_JPEG.is_file(), reason=f"shared JPEG copy {SHARED_JPEG} absent")
def test_shared_jpeg_copy_loads_classes(tmp_path):
    ds = load_cifar10(SHARED_JPEG.parent, classes=["cat", "ship"], cache_dir=tmp_path / "c")
    assert ds.source == "CIFAR-10 (JPEG copy)"
    assert ds.x_train.shape == (10_000, 3, 32, 32) and ds.x_test.shape == (2_000, 3, 32, 32)
    for label in (3, 8):
        assert np.count_nonzero(ds.y_train == label) == 5_000
        assert np.count_nonzero(ds.y_test == label) == 1_000
    assert 0.0 <= ds.x_train.min() and ds.x_train.max() <= 1.0 and ds.x_train.std() > 0.1
    pair = binary_pair(ds, *CIFAR10_PAIRS["easy"])
    assert (pair.n_train, pair.n_val) == (10_000, 2_000) and pair.source == "CIFAR-10 (JPEG copy)"


def test_missing_cifar10_says_where_and_how(tmp_path):
    with pytest.raises(DatasetNotFoundError) as err:
        load_cifar10(tmp_path)
    msg = str(err.value)
    for name in ("cifar-10-batches-py", "cifar-10-python.tar.gz", "cifar10-jpeg.tar.gz"):
        assert str(tmp_path / name) in msg
    assert "download_cifar10" in msg and "../shared/data" in msg
    with pytest.raises(FileNotFoundError, match="AZIZ_DATA_DIR"):
        load_cifar10()  # no argument and no environment variable


# ------------------------------------------------------------------------- binary problems


def test_binary_pair_shapes_labels_determinism():
    ds = load_digits_dataset()
    a = binary_pair(ds, 3, 8, n_train=100, n_val=40, seed=7)
    b = binary_pair(ds, "3", "8", n_train=100, n_val=40, seed=7)
    c = binary_pair(ds, 3, 8, n_train=100, n_val=40, seed=8)
    assert a.x_train.shape == (100, 1, 8, 8) and a.x_val.shape == (40, 1, 8, 8)
    assert set(a.y_train.tolist()) == {-1, 1} and a.y_train.dtype == np.int64
    np.testing.assert_array_equal(a.x_train, b.x_train)
    np.testing.assert_array_equal(a.y_val, b.y_val)
    assert not np.array_equal(a.train_index, c.train_index)
    # labels follow the classes, class ratio is kept
    np.testing.assert_array_equal(a.y_train == 1, ds.y_train[a.train_index] == 3)
    n3 = np.count_nonzero(ds.y_train == 3)
    n8 = np.count_nonzero(ds.y_train == 8)
    assert abs(np.count_nonzero(a.y_train == 1) - 100 * n3 / (n3 + n8)) <= 1
    full = binary_pair(ds, 3, 8)
    assert full.n_train == n3 + n8 and len(np.unique(full.train_index)) == full.n_train
    assert full.source == "scikit-learn digits" and full.class_names == ("3", "8")


def test_binary_pair_bad_requests():
    ds = load_digits_dataset()
    with pytest.raises(ValueError, match="n_train must lie in 1.."):
        binary_pair(ds, 3, 8, n_train=10_000)
    with pytest.raises(ValueError, match="must differ"):
        binary_pair(ds, 3, "3")
    with pytest.raises(ValueError, match="unknown class 'cat'"):
        binary_pair(ds, "cat", 8)


def test_binary_pair_from_tiny_cifar_by_name(tmp_path):
    _tiny_jpeg_tarball(tmp_path / "cifar10-jpeg.tar.gz", counts={"train": 5, "test": 3})
    pair = binary_pair("cifar10", 3, 2, n_train=6, n_val=4, seed=0, data_dir=tmp_path)
    assert pair.x_train.shape == (6, 3, 32, 32) and pair.source == "CIFAR-10 (JPEG copy)"
    assert np.count_nonzero(pair.y_train == 1) == 3 and pair.class_names == ("cat", "bird")


def test_digits_dataset():
    ds = load_digits_dataset()
    assert ds.x_train.shape[1:] == (1, 8, 8) and ds.x_train.dtype == np.float32
    assert len(ds.y_train) + len(ds.y_test) == 1797
    assert 0.0 <= ds.x_train.min() and ds.x_train.max() <= 1.0


def test_gzip_detection_does_not_depend_on_name(tmp_path):
    p = tmp_path / "plainname"
    with gzip.open(p, "wb") as f:
        f.write(bytes([0, 0, 8, 1, 0, 0, 0, 2, 7, 9]))
    np.testing.assert_array_equal(read_idx(p), [7, 9])


# ------------------------------------------------------------------ stratified draws kept as they were
# The two samplers the committed chapter 6 and 7 records were drawn with, as they stood before they
# became imagedata.sampling.stratified_indices (copied unchanged, so that the test compares the
# shared function with the old behaviour rather than with itself).
def _old_binary_pick(labels01, n, rng, what):
    idx = np.arange(len(labels01))
    if n is None or n == len(idx):
        return rng.permutation(idx)
    if not 0 < n <= len(idx):
        raise ValueError(f"{what} must lie in 1..{len(idx)} (images of the two classes); got {n}")
    pos = idx[labels01 == 1]
    n_pos = int(round(n * len(pos) / len(idx)))
    n_pos = min(max(n_pos, n - (len(idx) - len(pos))), len(pos))
    chosen = np.concatenate([rng.choice(pos, n_pos, replace=False),
                             rng.choice(idx[labels01 == 0], n - n_pos, replace=False)])
    return rng.permutation(chosen)


def _old_lsb_indices(y, n, rng, what):
    idx = np.arange(len(y))
    if n is None or n == len(idx):
        return rng.permutation(idx)
    classes, counts = np.unique(y, return_counts=True)
    exact = counts * n / len(idx)
    take = np.floor(exact).astype(int)
    for j in np.argsort(-(exact - take), kind="stable")[: n - take.sum()]:
        take[j] += 1
    chosen = np.concatenate([rng.choice(idx[y == c], k, replace=False) for c, k in zip(classes, take)])
    return rng.permutation(chosen)


def _labels(counts, seed=0):
    """Labels with the given class counts, in a shuffled order (as a data set's split is)."""
    return np.random.default_rng(seed).permutation(np.repeat(np.arange(len(counts)), counts))


# (training counts, test counts, the (n_train, n_val) of chapter 6's profiles): CIFAR-10 pairs have
# 5,000 / 1,000 images a class, Fashion-MNIST 6,000 / 1,000, MNIST 4 vs 9 5,842 + 5,949 / 982 + 1,009
CH6_PAIRS = [((5000, 5000), (1000, 1000)), ((6000, 6000), (1000, 1000)), ((5842, 5949), (982, 1009))]
CH6_SIZES = [(2000, 1000), (240, 120), (480, 240), (10000, 2000), (None, None)]


@pytest.mark.parametrize("train_counts, test_counts", CH6_PAIRS)
def test_binary_pair_draws_the_images_it_drew_before(train_counts, test_counts):
    pos, neg = 3, 8  # class_pos is label 3: drawn first, as before
    y_train = np.where(_labels(train_counts, 1) == 0, pos, neg)
    y_test = np.where(_labels(test_counts, 2) == 0, pos, neg)
    ds = ImageDataset("toy", np.zeros((len(y_train), 1, 1, 1), np.float32), y_train,
                      np.zeros((len(y_test), 1, 1, 1), np.float32), y_test, tuple(f"c{i}" for i in range(10)), "toy")
    for n_train, n_val in CH6_SIZES:
        n_val = None if n_val is not None and n_val > len(y_test) else n_val
        for seed in range(3):
            pair = binary_pair(ds, pos, neg, n_train, n_val, seed)
            rng = np.random.default_rng(seed)
            rows_tr, rows_va = np.flatnonzero(np.isin(y_train, (pos, neg))), np.flatnonzero(np.isin(y_test, (pos, neg)))
            old_tr = rows_tr[_old_binary_pick((y_train[rows_tr] == pos).astype(np.int8), n_train, rng, "n_train")]
            old_va = rows_va[_old_binary_pick((y_test[rows_va] == pos).astype(np.int8), n_val, rng, "n_val")]
            np.testing.assert_array_equal(pair.train_index, old_tr)
            np.testing.assert_array_equal(pair.val_index, old_va)


# chapter 7's problems: CIFAR-10 (10 classes, 5,000 / 1,000 a class), Fashion-MNIST (6,000 / 1,000)
# and the CIFAR-10 3 vs 2 pair, at the (n_train, n_val, n_test) of its profiles
CH7_PROBLEMS = [((5000,) * 10, (1000,) * 10, [(4000, 1000, 2000), (200, 100, 100), (45000, 5000, 10000)]),
                ((6000,) * 10, (1000,) * 10, [(4000, 1000, 2000), (200, 100, 100), (55000, 5000, 10000)]),
                ((5000, 5000), (1000, 1000), [(4000, 1000, 2000), (200, 100, 100), (8000, 2000, 2000)])]


@pytest.mark.parametrize("train_counts, test_counts, sizes", CH7_PROBLEMS)
def test_lsb_problem_draws_the_images_it_drew_before(train_counts, test_counts, sizes):
    y_tr, y_te = _labels(train_counts, 3), _labels(test_counts, 4)
    for n_train, n_val, n_test in sizes:
        for seed in range(2):
            picks = []
            for draw in (stratified_indices, _old_lsb_indices):  # the sequence of reproductions.ch7.task.load_problem
                rng = np.random.default_rng(seed)
                val = draw(y_tr, n_val, rng, "n_val")
                rest = np.setdiff1d(np.arange(len(y_tr)), val)
                train = rest[draw(y_tr[rest], n_train, rng, "n_train")]
                picks.append((val, train, draw(y_te, n_test, rng, "n_test")))
            for new, old in zip(*picks):
                np.testing.assert_array_equal(new, old)


def test_stratified_roundings_differ_only_on_even_half_shares():
    """Every n of small two-class sets: each rounding reproduces its old sampler, and the two agree
    except where the first class's exact share is k + 1/2 with k even."""
    for counts in [(3, 5), (5, 5), (7, 2), (4, 4), (1, 9)]:
        y01 = _labels(counts, 5)
        for n in range(1, sum(counts) + 1):
            for seed in range(2):
                new = stratified_indices(y01, n, np.random.default_rng(seed), "n", rounding="largest_remainder")
                np.testing.assert_array_equal(new, _old_lsb_indices(y01, n, np.random.default_rng(seed), "n"))
                # half_even draws class 0 first as the binary sampler drew class_pos (label 1) first
                new = stratified_indices(1 - y01, n, np.random.default_rng(seed), "n", rounding="half_even")
                np.testing.assert_array_equal(new, _old_binary_pick(y01, n, np.random.default_rng(seed), "n"))
            share = n * counts[0] / sum(counts)
            tie = share - np.floor(share) == 0.5 and np.floor(share) % 2 == 0
            differ = not np.array_equal(class_counts(np.array(counts), n, "largest_remainder"),
                                        class_counts(np.array(counts), n, "half_even"))
            assert differ == tie, (counts, n)


def test_stratified_indices_bad_input():
    y = np.array([0, 0, 1, 1, 2])
    with pytest.raises(ValueError, match=r"n_test must lie in 1..5 \(the images available\); got 6"):
        stratified_indices(y, 6, np.random.default_rng(0), "n_test")
    with pytest.raises(ValueError, match="unknown rounding 'up'; accepted: largest_remainder, half_even"):
        stratified_indices(y, 3, np.random.default_rng(0), "n", rounding="up")
    with pytest.raises(ValueError, match="two classes"):
        stratified_indices(y, 3, np.random.default_rng(0), "n", rounding="half_even")
