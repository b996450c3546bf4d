"""IDX files (the MNIST / Fashion-MNIST format), plain or gzipped.

Layout: two zero bytes, a type code, the number of dimensions d, then d big-endian uint32 sizes
and the data in big-endian C order.
"""

from __future__ import annotations

import gzip
import os
from pathlib import Path

import numpy as np

from imagedata.common import (
    DatasetNotFoundError,
    ImageDataset,
    no_data_dir_hint,
    resolve_data_dir,
    to_float_images,
)

_IDX_TYPES = {
    0x08: np.dtype(np.uint8),
    0x09: np.dtype(np.int8),
    0x0B: np.dtype(">i2"),
    0x0C: np.dtype(">i4"),
    0x0D: np.dtype(">f4"),
    0x0E: np.dtype(">f8"),
}
_IDX_CODES = {(v.kind, v.itemsize): k for k, v in _IDX_TYPES.items()}

# Where Debian's `dataset-fashion-mnist` package installs the files; a system location, searched
# after the data directory.
DEBIAN_FASHION_MNIST_DIR = Path("/usr/share/datasets/fashion-mnist")

IDX_FILES = {
    "train_images": "train-images-idx3-ubyte",
    "train_labels": "train-labels-idx1-ubyte",
    "test_images": "t10k-images-idx3-ubyte",
    "test_labels": "t10k-labels-idx1-ubyte",
}

MNIST_CLASSES = tuple(str(i) for i in range(10))
FASHION_MNIST_CLASSES = ("T-shirt/top", "Trouser", "Pullover", "Dress", "Coat",
                         "Sandal", "Shirt", "Sneaker", "Bag", "Ankle boot")


def _open(path: Path):
    with open(path, "rb") as f:
        gz = f.read(2) == b"\x1f\x8b"
    return gzip.open(path, "rb") if gz else open(path, "rb")


def read_idx(path: os.PathLike | str) -> np.ndarray:
    """Read an IDX file (gzip detected from the content) into a native-endian array."""
    path = Path(path)
    with _open(path) as f:
        raw = f.read()
    if len(raw) < 4 or raw[0] != 0 or raw[1] != 0 or raw[2] not in _IDX_TYPES:
        raise ValueError(f"{path} is not an IDX file (magic bytes {raw[:4]!r})")
    dtype = _IDX_TYPES[raw[2]]
    ndim = raw[3]
    header = 4 + 4 * ndim
    shape = tuple(int(s) for s in np.frombuffer(raw, dtype=">u4", count=ndim, offset=4))
    expected = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if len(raw) - header != expected:
        raise ValueError(f"{path}: header says shape {shape} ({expected} bytes of data) but "
                         f"{len(raw) - header} bytes follow")
    data = np.frombuffer(raw, dtype=dtype, offset=header).reshape(shape)
    return data.astype(dtype.newbyteorder("="), copy=True)


def write_idx(path: os.PathLike | str, array: np.ndarray, compress: bool | None = None) -> Path:
    """Write ``array`` as IDX; gzip if ``compress`` or (by default) if the name ends in .gz."""
    path = Path(path)
    array = np.ascontiguousarray(array)
    key = (array.dtype.kind, array.dtype.itemsize)
    if key not in _IDX_CODES:
        raise ValueError(f"IDX cannot store dtype {array.dtype}; accepted: uint8, int8, int16, "
                         f"int32, float32, float64")
    code = _IDX_CODES[key]
    body = (bytes([0, 0, code, array.ndim]) + np.asarray(array.shape, dtype=">u4").tobytes()
            + array.astype(_IDX_TYPES[code], copy=False).tobytes())
    if compress is None:
        compress = path.suffix == ".gz"
    with (gzip.open(path, "wb") if compress else open(path, "wb")) as f:
        f.write(body)
    return path


def _find_idx_file(folder: Path, stem: str) -> Path | None:
    for name in (stem, stem + ".gz", stem.replace("-idx", ".idx"), stem.replace("-idx", ".idx") + ".gz"):
        p = folder / name
        if p.is_file():
            return p
    return None


def read_idx_folder(folder: os.PathLike | str, name: str, classes: tuple[str, ...], source: str) -> ImageDataset:
    """Read the four standard IDX files of ``folder`` into an ImageDataset (N x 1 x H x W)."""
    folder = Path(folder)
    arrays = {}
    for key, stem in IDX_FILES.items():
        p = _find_idx_file(folder, stem)
        if p is None:
            raise FileNotFoundError(f"{folder} lacks {stem}[.gz]")
        arrays[key] = read_idx(p)
    for split in ("train", "test"):
        x, y = arrays[f"{split}_images"], arrays[f"{split}_labels"]
        if x.ndim != 3 or x.dtype != np.uint8 or y.ndim != 1 or len(x) != len(y):
            raise ValueError(f"{folder}: {split} images {x.shape} {x.dtype} and labels {y.shape} "
                             f"do not form an IDX image data set")
    return ImageDataset(
        name=name,
        x_train=to_float_images(arrays["train_images"][:, None]),
        y_train=arrays["train_labels"].astype(np.int64),
        x_test=to_float_images(arrays["test_images"][:, None]),
        y_test=arrays["test_labels"].astype(np.int64),
        classes=classes,
        source=source,
        path=str(folder),
    )


def load_mnist(data_dir: os.PathLike | str | None = None) -> ImageDataset:
    """MNIST from ``<data_dir>/mnist`` (IDX files, gzipped or not)."""
    root = resolve_data_dir(data_dir)
    candidates = [] if root is None else [root / "mnist", root / "MNIST", root]
    for folder in candidates:
        if folder.is_dir() and _find_idx_file(folder, IDX_FILES["train_images"]):
            return read_idx_folder(folder, "mnist", MNIST_CLASSES, "MNIST (IDX files)")
    raise DatasetNotFoundError(
        "MNIST",
        candidates,
        ([no_data_dir_hint()] if root is None else [])
        + ["put train-images-idx3-ubyte.gz, train-labels-idx1-ubyte.gz, t10k-images-idx3-ubyte.gz "
           "and t10k-labels-idx1-ubyte.gz into <data_dir>/mnist"],
    )


def load_fashion_mnist(data_dir: os.PathLike | str | None = None) -> ImageDataset:
    """Fashion-MNIST from ``<data_dir>/fashion-mnist`` or Debian's /usr/share/datasets/fashion-mnist."""
    root = resolve_data_dir(data_dir)
    candidates = [] if root is None else [root / "fashion-mnist", root / "fashion_mnist", root]
    candidates.append(DEBIAN_FASHION_MNIST_DIR)
    for folder in candidates:
        if folder.is_dir() and _find_idx_file(folder, IDX_FILES["train_images"]):
            return read_idx_folder(folder, "fashion-mnist", FASHION_MNIST_CLASSES,
                                   "Fashion-MNIST (IDX files)")
    raise DatasetNotFoundError(
        "Fashion-MNIST",
        candidates,
        ([no_data_dir_hint()] if root is None else [])
        + ["apt-get install dataset-fashion-mnist (installs the IDX files into "
           f"{DEBIAN_FASHION_MNIST_DIR})",
           "or put the four IDX files (train-images-idx3-ubyte.gz ...) into <data_dir>/fashion-mnist"],
    )
