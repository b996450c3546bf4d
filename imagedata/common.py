"""Shared pieces of the image-data readers: data-directory lookup, the missing-data error, the
returned container and the on-disk cache of decoded arrays."""

from __future__ import annotations

import hashlib
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

DATA_DIR_ENV = "AZIZ_DATA_DIR"
CACHE_DIR_ENV = "AZIZ_CACHE_DIR"


class DatasetNotFoundError(FileNotFoundError):
    """A data set is not where the readers looked.

    The message names every location that was tried and the ways to obtain the data.
    """

    def __init__(self, dataset: str, looked_in: Sequence[os.PathLike | str], how_to_get: Sequence[str]):
        self.dataset = dataset
        self.looked_in = [str(p) for p in looked_in]
        self.how_to_get = list(how_to_get)
        where = "\n".join(f"  - {p}" for p in self.looked_in) or "  (nowhere: no data directory given)"
        how = "\n".join(f"  - {h}" for h in self.how_to_get)
        super().__init__(f"{dataset} not found. Looked in:\n{where}\nTo get it:\n{how}")


def resolve_data_dir(data_dir: os.PathLike | str | None = None) -> Path | None:
    """The data directory: the ``data_dir`` argument, else ``$AZIZ_DATA_DIR``, else None."""
    if data_dir is not None:
        return Path(data_dir).expanduser()
    env = os.environ.get(DATA_DIR_ENV, "").strip()
    return Path(env).expanduser() if env else None


def no_data_dir_hint() -> str:
    return (f"pass data_dir=... or set the environment variable {DATA_DIR_ENV} to the folder "
            f"holding the data (the project's shared copy is ../shared/data from the repository root)")


def resolve_cache_dir(cache_dir: os.PathLike | str | bool | None) -> Path | None:
    """Cache root: the argument, else ``$AZIZ_CACHE_DIR``, else ``~/.cache/aziz-repro/datasets``.

    ``cache_dir=False`` disables caching. The data directory itself is never written to: it may
    be a shared, read-only copy.
    """
    if cache_dir is False:
        return None
    if cache_dir is not None and cache_dir is not True:
        return Path(cache_dir).expanduser()
    env = os.environ.get(CACHE_DIR_ENV, "").strip()
    if env:
        return Path(env).expanduser()
    base = os.environ.get("XDG_CACHE_HOME", "").strip() or str(Path.home() / ".cache")
    return Path(base) / "aziz-repro" / "datasets"


def source_fingerprint(path: Path) -> str:
    """Short key that changes when the source file or folder changes (path, size, mtime)."""
    st = path.stat()
    h = hashlib.sha256(f"{path.resolve()}|{st.st_size}|{st.st_mtime_ns}".encode())
    if path.is_dir():
        # a folder's own mtime misses files added two levels down (<split>/<class>/<file>)
        for sub in sorted(p for p in path.glob("*/*") if p.is_dir()):
            h.update(f"|{sub.relative_to(path)}|{sub.stat().st_mtime_ns}".encode())
    return f"{path.name.split('.')[0]}-{h.hexdigest()[:12]}"


def save_npy_atomic(path: Path, array: np.ndarray) -> None:
    # Several processes may fill the same cache; write to a private file and rename so readers
    # never see a half-written array.
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        np.save(f, array)
    os.replace(tmp, path)


def to_float_images(images_uint8: np.ndarray) -> np.ndarray:
    """uint8 NCHW -> float32 NCHW in [0, 1]."""
    out = images_uint8.astype(np.float32)
    out *= np.float32(1.0 / 255.0)
    return out


def file_digest(path: os.PathLike | str, algorithm: str) -> str:
    h = hashlib.new(algorithm)
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def verify_checksum(path: os.PathLike | str, *, md5: str | None = None, sha256: str | None = None) -> None:
    """Raise ValueError if the file's md5 or sha256 differs from the expected value."""
    for algo, expected in (("md5", md5), ("sha256", sha256)):
        if expected is None:
            continue
        got = file_digest(path, algo)
        if got != expected.lower():
            raise ValueError(f"{algo} of {path} is {got}; expected {expected}")


@dataclass(frozen=True)
class ImageDataset:
    """A labelled image data set split into train and test.

    Images are float32 NCHW in [0, 1]; labels are int64 indices into ``classes`` (the data set's
    official label order, also when only some classes were loaded).
    """

    name: str
    x_train: np.ndarray
    y_train: np.ndarray
    x_test: np.ndarray
    y_test: np.ndarray
    classes: tuple[str, ...]
    source: str
    path: str = ""

    def class_index(self, c: int | str) -> int:
        """Label of class ``c`` given as index or name."""
        if isinstance(c, (int, np.integer)) and not isinstance(c, bool):
            if not 0 <= int(c) < len(self.classes):
                raise ValueError(f"class index {c} out of range 0..{len(self.classes) - 1} for {self.name}")
            return int(c)
        if isinstance(c, str) and c in self.classes:
            return self.classes.index(c)
        raise ValueError(f"unknown class {c!r} for {self.name}; accepted: 0..{len(self.classes) - 1} "
                         f"or one of {list(self.classes)}")


def spec_candidates(spec, what: str) -> list:
    """The data sets a problem spec names, in the order to try them: its ``candidates`` list, or the
    spec itself (``{dataset, classes}``) as the only one. ``what`` names the spec in the errors."""
    if not isinstance(spec, dict):
        raise ValueError(f"a {what} spec must be a mapping; got {type(spec).__name__}")
    candidates = spec.get("candidates")
    if candidates is None:
        candidates = [{k: spec[k] for k in ("dataset", "classes") if k in spec}]
    if not isinstance(candidates, list) or not candidates:
        raise ValueError(f"candidates must be a non-empty list of {{dataset, classes}}; got {candidates!r}")
    return candidates
