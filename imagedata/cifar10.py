"""CIFAR-10 (thesis section 6.4): the original python-pickle batches or the shared JPEG copy.

Looked up under the data directory (``data_dir`` argument or ``$AZIZ_DATA_DIR``), first match wins:

1. ``cifar-10-batches-py/`` -- the extracted official archive (data_batch_1..5, test_batch);
2. ``cifar-10-python.tar.gz`` -- the official archive, read without extracting;
3. ``cifar10-jpeg.tar.gz`` -- the JPEG copy (``train/<class>/NNNN.jpg``, ``test/<class>/NNNN.jpg``);
4. ``cifar10-jpeg/`` -- the same copy extracted.

The JPEG copy is lossy, so everything computed from it carries ``source == "CIFAR-10 (JPEG copy)"``.
"""

from __future__ import annotations

import os
import pickle
import tarfile
import urllib.request
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from imagedata.common import (
    DatasetNotFoundError,
    ImageDataset,
    no_data_dir_hint,
    resolve_data_dir,
    to_float_images,
    verify_checksum,
)
from imagedata.image_folder import read_image_folder

CIFAR10_CLASSES = ("airplane", "automobile", "bird", "cat", "deer",
                   "dog", "frog", "horse", "ship", "truck")

CIFAR10_URL = "https://www.cs.toronto.edu/~kriz/cifar-10-python.tar.gz"
CIFAR10_ARCHIVE = "cifar-10-python.tar.gz"
CIFAR10_MD5 = "c58f30108f718f92721af3b95e74349a"
CIFAR10_SHA256 = "6d958be074577803d12ecdefd02955f39262c83c16fe9348329d7fe0b5c001ce"
CIFAR10_BATCH_DIR = "cifar-10-batches-py"
TRAIN_BATCHES = tuple(f"data_batch_{i}" for i in range(1, 6))
TEST_BATCH = "test_batch"

# The shared JPEG copy (see the data folder's README).
CIFAR10_JPEG_ARCHIVE = "cifar10-jpeg.tar.gz"
CIFAR10_JPEG_SHA256 = "d877bdec11f54282b92da36e9f045bd305d663b1223e3822baff39ca9ff6690a"
CIFAR10_JPEG_DIR = "cifar10-jpeg"

SOURCE_BATCHES = "CIFAR-10 (python batches)"
SOURCE_JPEG = "CIFAR-10 (JPEG copy)"


def _unpickle_batch(raw: bytes, where: str) -> tuple[np.ndarray, np.ndarray]:
    # The official format is a pickled dict; only read archives whose checksum you trust.
    d = pickle.loads(raw, encoding="bytes")
    data = d.get(b"data", d.get("data"))
    labels = d.get(b"labels", d.get("labels"))
    if data is None or labels is None:
        raise ValueError(f"{where} is not a CIFAR-10 batch (keys {sorted(map(str, d))[:6]})")
    data = np.asarray(data, dtype=np.uint8)
    if data.ndim != 2 or data.shape[1] != 3 * 32 * 32 or len(labels) != len(data):
        raise ValueError(f"{where}: data {data.shape} and {len(labels)} labels are not a CIFAR-10 batch")
    # rows are 1024 red, 1024 green, 1024 blue values in row-major order: already CHW
    return data.reshape(-1, 3, 32, 32), np.asarray(labels, dtype=np.int64)


def read_cifar10_batches(source: os.PathLike | str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Read the python-pickle batches from their folder or from ``cifar-10-python.tar.gz``.

    Returns uint8 NCHW train images, int64 train labels, test images, test labels.
    """
    source = Path(source)
    names = TRAIN_BATCHES + (TEST_BATCH,)
    raws: dict[str, bytes] = {}
    if source.is_dir():
        for n in names:
            p = source / n
            if not p.is_file():
                raise FileNotFoundError(f"{source} lacks {n} (expected {', '.join(names)})")
            raws[n] = p.read_bytes()
    else:
        with tarfile.open(source, "r:*") as tf:
            for member in tf:
                base = member.name.rsplit("/", 1)[-1]
                if member.isfile() and base in names:
                    raws[base] = tf.extractfile(member).read()
        missing = [n for n in names if n not in raws]
        if missing:
            raise FileNotFoundError(f"{source} lacks {', '.join(missing)}")
    train = [_unpickle_batch(raws[n], f"{source}/{n}") for n in TRAIN_BATCHES]
    x_test, y_test = _unpickle_batch(raws[TEST_BATCH], f"{source}/{TEST_BATCH}")
    return (np.concatenate([t[0] for t in train]), np.concatenate([t[1] for t in train]), x_test, y_test)


def cifar10_locations(root: Path) -> list[Path]:
    return [root / CIFAR10_BATCH_DIR, root / CIFAR10_ARCHIVE, root / CIFAR10_JPEG_ARCHIVE, root / CIFAR10_JPEG_DIR]


def _how_to_get(root: Path | None) -> list[str]:
    hints = [no_data_dir_hint()] if root is None else []
    hints += [
        f"online: imagedata.download_cifar10(data_dir) fetches {CIFAR10_URL} "
        f"(md5 {CIFAR10_MD5}) and extracts {CIFAR10_BATCH_DIR}/",
        f"offline: point data_dir / AZIZ_DATA_DIR at the folder holding the shared "
        f"{CIFAR10_JPEG_ARCHIVE} (../shared/data from the repository root); results are then "
        f"labelled {SOURCE_JPEG!r}",
    ]
    return hints


def load_cifar10(
    data_dir: os.PathLike | str | None = None,
    classes: Sequence[int | str] | None = None,
    *,
    cache_dir: os.PathLike | str | bool | None = None,
    verify: bool = False,
) -> ImageDataset:
    """Load CIFAR-10 (all 10 classes or ``classes``, given as indices or names).

    Args:
        data_dir: folder searched for the copies listed in the module docstring; default
            ``$AZIZ_DATA_DIR``.
        classes: restrict to these classes (labels stay the official 0..9); decoding the JPEG
            copy only touches these classes.
        cache_dir: where decoded JPEG arrays are cached (see ``resolve_cache_dir``).
        verify: check the archive's checksum first (official archive or shared JPEG copy).

    Raises:
        DatasetNotFoundError: if no copy is found.
    """
    root = resolve_data_dir(data_dir)
    if root is None:
        raise DatasetNotFoundError("CIFAR-10", [], _how_to_get(None))
    wanted = None
    if classes is not None:
        wanted = []
        for c in classes:
            if isinstance(c, str):
                if c not in CIFAR10_CLASSES:
                    raise ValueError(f"unknown CIFAR-10 class {c!r}; accepted: 0..9 or {list(CIFAR10_CLASSES)}")
                wanted.append(CIFAR10_CLASSES.index(c))
            elif 0 <= int(c) < 10:
                wanted.append(int(c))
            else:
                raise ValueError(f"CIFAR-10 class index {c} out of range; accepted: 0..9 or {list(CIFAR10_CLASSES)}")

    batch_dir, archive, jpeg_tar, jpeg_dir = cifar10_locations(root)
    if (batch_dir / TRAIN_BATCHES[0]).is_file() or archive.is_file():
        src = batch_dir if (batch_dir / TRAIN_BATCHES[0]).is_file() else archive
        if verify and src == archive:
            verify_checksum(archive, md5=CIFAR10_MD5, sha256=CIFAR10_SHA256)
        x_tr, y_tr, x_te, y_te = read_cifar10_batches(src)
        if wanted is not None:
            keep_tr, keep_te = np.isin(y_tr, wanted), np.isin(y_te, wanted)
            x_tr, y_tr, x_te, y_te = x_tr[keep_tr], y_tr[keep_tr], x_te[keep_te], y_te[keep_te]
        return ImageDataset("cifar10", to_float_images(x_tr), y_tr, to_float_images(x_te), y_te,
                            CIFAR10_CLASSES, SOURCE_BATCHES, str(src))
    for src in (jpeg_tar, jpeg_dir):
        if src.exists():
            if verify and src == jpeg_tar:
                verify_checksum(jpeg_tar, sha256=CIFAR10_JPEG_SHA256)
            return read_image_folder(
                src,
                CIFAR10_CLASSES,
                load_classes=None if wanted is None else [CIFAR10_CLASSES[i] for i in wanted],
                cache_dir=cache_dir,
                name="cifar10",
                source_label=SOURCE_JPEG,
            )
    raise DatasetNotFoundError("CIFAR-10", cifar10_locations(root), _how_to_get(root))


def download_cifar10(data_dir: os.PathLike | str | None = None, *, extract: bool = True,
                     timeout: float = 60.0) -> Path:
    """Fetch the official ``cifar-10-python.tar.gz`` into the data directory (needs internet).

    The archive is written under a temporary name, checked against the published md5 and sha256
    and only then renamed; with ``extract`` the batches are unpacked to ``cifar-10-batches-py/``.
    Returns the archive path. Nothing in the test-suite calls this.
    """
    root = resolve_data_dir(data_dir)
    if root is None:
        raise ValueError(f"download_cifar10 needs a target folder: {no_data_dir_hint()}")
    root.mkdir(parents=True, exist_ok=True)
    target = root / CIFAR10_ARCHIVE
    if not target.is_file():
        part = target.with_name(target.name + ".part")
        with urllib.request.urlopen(CIFAR10_URL, timeout=timeout) as resp, open(part, "wb") as f:
            for block in iter(lambda: resp.read(1 << 20), b""):
                f.write(block)
        try:
            verify_checksum(part, md5=CIFAR10_MD5, sha256=CIFAR10_SHA256)
        except ValueError:
            part.unlink(missing_ok=True)
            raise
        os.replace(part, target)
    else:
        verify_checksum(target, md5=CIFAR10_MD5, sha256=CIFAR10_SHA256)
    if extract and not (root / CIFAR10_BATCH_DIR / TEST_BATCH).is_file():
        with tarfile.open(target, "r:gz") as tf:
            # the "data" filter refuses absolute paths and links out of the target folder
            if hasattr(tarfile, "data_filter"):
                tf.extractall(root, filter="data")
            else:  # pragma: no cover - Python without extraction filters
                tf.extractall(root)
    return target


def write_cifar10_batch(path: os.PathLike | str, images_uint8: np.ndarray, labels: Sequence[int]) -> Path:
    """Write images (N x 3 x 32 x 32 uint8) as one batch in the official pickle format."""
    images_uint8 = np.asarray(images_uint8, dtype=np.uint8)
    if images_uint8.shape[1:] != (3, 32, 32):
        raise ValueError(f"CIFAR-10 batches hold N x 3 x 32 x 32 images; got {images_uint8.shape}")
    d = {b"batch_label": b"written by imagedata", b"labels": [int(v) for v in labels],
         b"data": images_uint8.reshape(len(images_uint8), -1),
         b"filenames": [f"{i:05d}.png".encode() for i in range(len(images_uint8))]}
    path = Path(path)
    with open(path, "wb") as f:
        pickle.dump(d, f, protocol=2)
    return path

