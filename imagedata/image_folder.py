"""Image-folder data sets, as a directory or read straight from a tarball.

Layout (any leading folders inside a tarball are ignored)::

    <split>/<class>/<name>.jpg      e.g. train/cat/0001.jpg, test/ship/0999.jpg

Images are decoded with pillow. Decoding tens of thousands of JPEG files takes a while, so the
decoded uint8 arrays are cached per (split, class) as .npy files under a cache directory, keyed
by the source's path, size and modification time; later loads read only the .npy files.
"""

from __future__ import annotations

import io
import os
import tarfile
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
from PIL import Image

from imagedata.common import (
    ImageDataset,
    resolve_cache_dir,
    save_npy_atomic,
    source_fingerprint,
    to_float_images,
)

IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".bmp", ".gif", ".ppm")
SPLITS = ("train", "test")


def _decode(data: bytes | Path, mode: str, where: str) -> np.ndarray:
    try:
        with Image.open(io.BytesIO(data) if isinstance(data, bytes) else data) as im:
            arr = np.asarray(im.convert(mode), dtype=np.uint8)
    except Exception as exc:  # pillow raises several unrelated types for broken files
        raise ValueError(f"cannot decode image {where}: {exc}") from exc
    return arr[None] if arr.ndim == 2 else arr.transpose(2, 0, 1)  # CHW


def _stack(images: list[np.ndarray], where: str) -> np.ndarray:
    shapes = {im.shape for im in images}
    if len(shapes) > 1:
        raise ValueError(f"images of {where} differ in size: {sorted(shapes)[:4]}")
    return np.stack(images)


def _member_key(name: str) -> tuple[str, str, str] | None:
    parts = [p for p in name.split("/") if p not in ("", ".")]
    if len(parts) < 3 or not parts[-1].lower().endswith(IMAGE_SUFFIXES) or parts[-1].startswith("."):
        return None
    return parts[-3], parts[-2], parts[-1]


def list_classes(source: os.PathLike | str, split: str = "train") -> list[str]:
    """Sorted class folder names of ``split`` in a directory or tarball."""
    source = Path(source)
    if source.is_dir():
        return sorted(p.name for p in (source / split).iterdir() if p.is_dir())
    with tarfile.open(source, "r:*") as tf:
        return sorted({k[1] for k in map(_member_key, tf.getnames()) if k and k[0] == split})


def _read_from_tar(path: Path, wanted: set[tuple[str, str]], mode: str) -> dict[tuple[str, str], np.ndarray]:
    found: dict[tuple[str, str], list[tuple[str, np.ndarray]]] = {w: [] for w in wanted}
    # One sequential pass: a gzip stream cannot seek backwards cheaply.
    with tarfile.open(path, "r:*") as tf:
        for member in tf:
            if not member.isfile():
                continue
            key = _member_key(member.name)
            if key is None or key[:2] not in found:
                continue
            data = tf.extractfile(member).read()
            found[key[:2]].append((key[2], _decode(data, mode, f"{path}:{member.name}")))
    out = {}
    for group, items in found.items():
        items.sort(key=lambda t: t[0])  # file-name order, independent of the archive order
        out[group] = _stack([a for _, a in items], f"{path}:{group[0]}/{group[1]}") if items else None
    return out


def _read_from_dir(root: Path, wanted: set[tuple[str, str]], mode: str) -> dict[tuple[str, str], np.ndarray]:
    out = {}
    for split, cls in wanted:
        folder = root / split / cls
        files = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES) if folder.is_dir() else []
        out[(split, cls)] = _stack([_decode(p, mode, str(p)) for p in files], str(folder)) if files else None
    return out


def read_image_folder(
    source: os.PathLike | str,
    classes: Sequence[str] | None = None,
    *,
    splits: Iterable[str] = SPLITS,
    load_classes: Sequence[str] | None = None,
    mode: str = "RGB",
    cache_dir: os.PathLike | str | bool | None = None,
    name: str | None = None,
    source_label: str | None = None,
) -> ImageDataset:
    """Read an image-folder data set from a directory or a (gzipped) tarball.

    Args:
        source: directory or tarball with ``<split>/<class>/<file>`` entries.
        classes: all class names in label order (label = index); default: sorted folder names.
        splits: which splits to read; "train" and "test" (a missing one is returned empty).
        load_classes: subset of ``classes`` to decode (labels keep their full-list index).
        mode: pillow mode, "RGB" or "L".
        cache_dir: cache root (see ``resolve_cache_dir``); False disables caching.
        name, source_label: ``ImageDataset.name`` and ``.source``.
    """
    source = Path(source)
    if not source.exists():
        raise FileNotFoundError(f"image folder or tarball {source} does not exist")
    splits = tuple(splits)
    for s in splits:
        if s not in SPLITS:
            raise ValueError(f"split must be one of {SPLITS}; got {s!r}")
    if classes is None:
        classes = list_classes(source, splits[0])
    classes = tuple(classes)
    chosen = tuple(classes if load_classes is None else load_classes)
    for c in chosen:
        if c not in classes:
            raise ValueError(f"unknown class {c!r}; accepted: {list(classes)}")

    cache_root = resolve_cache_dir(cache_dir)
    cache_sub = None if cache_root is None else cache_root / f"{source_fingerprint(source)}-{mode}"
    arrays: dict[tuple[str, str], np.ndarray | None] = {}
    wanted = set()
    for s in splits:
        for c in chosen:
            f = None if cache_sub is None else cache_sub / s / f"{c}.npy"
            if f is not None and f.is_file():
                arrays[(s, c)] = np.load(f)
            else:
                wanted.add((s, c))
    if wanted:
        decoded = (_read_from_dir if source.is_dir() else _read_from_tar)(source, wanted, mode)
        for key, arr in decoded.items():
            arrays[key] = arr
            if cache_sub is not None and arr is not None:
                save_npy_atomic(cache_sub / key[0] / f"{key[1]}.npy", arr)

    def gather(split: str):
        xs, ys = [], []
        for c in chosen:
            a = arrays.get((split, c))
            if a is not None and len(a):
                xs.append(a)
                ys.append(np.full(len(a), classes.index(c), dtype=np.int64))
        if not xs:
            return np.zeros((0, 1 if mode == "L" else 3, 0, 0), np.float32), np.zeros(0, np.int64)
        return to_float_images(np.concatenate(xs)), np.concatenate(ys)

    x_train, y_train = gather("train") if "train" in splits else gather("__none__")
    x_test, y_test = gather("test") if "test" in splits else gather("__none__")
    if len(x_train) + len(x_test) == 0:
        raise FileNotFoundError(f"no images of classes {list(chosen)} in splits {list(splits)} "
                                f"under {source} (expected <split>/<class>/<file>)")
    return ImageDataset(
        name=name or source.name.split(".")[0],
        x_train=x_train,
        y_train=y_train,
        x_test=x_test,
        y_test=y_test,
        classes=classes,
        source=source_label or f"image folder {source.name}",
        path=str(source),
    )
