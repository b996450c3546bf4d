"""Image data readers for the ensemble chapters (6 and 7): CIFAR-10 (python batches or the JPEG copy),
image folders and tarballs, IDX files (MNIST, Fashion-MNIST), scikit-learn digits, and the
chapter's binary problems.

The data directory is the ``data_dir`` argument or ``$AZIZ_DATA_DIR``; a missing data set raises
:class:`DatasetNotFoundError` (a FileNotFoundError) saying where it looked and how to get it.
Images are float32 NCHW in [0, 1], labels int64, and every result names its copy in ``source``.
"""

from imagedata.binary import (
    CIFAR10_PAIR_SIZES,
    CIFAR10_PAIRS,
    DATASETS,
    BinaryPair,
    binary_pair,
    cifar10_pair,
    load_binary_problem,
    load_dataset,
)
from imagedata.cifar10 import (
    CIFAR10_CLASSES,
    CIFAR10_MD5,
    CIFAR10_SHA256,
    CIFAR10_URL,
    SOURCE_BATCHES,
    SOURCE_JPEG,
    download_cifar10,
    load_cifar10,
    read_cifar10_batches,
    write_cifar10_batch,
)
from imagedata.common import (
    CACHE_DIR_ENV,
    DATA_DIR_ENV,
    DatasetNotFoundError,
    ImageDataset,
    resolve_cache_dir,
    resolve_data_dir,
    verify_checksum,
)
from imagedata.digits import load_digits_dataset
from imagedata.idx import load_fashion_mnist, load_mnist, read_idx, read_idx_folder, write_idx
from imagedata.image_folder import list_classes, read_image_folder
from imagedata.sampling import class_counts, stratified_indices

__all__ = [
    "BinaryPair", "CACHE_DIR_ENV", "CIFAR10_CLASSES", "CIFAR10_MD5", "CIFAR10_PAIRS",
    "CIFAR10_PAIR_SIZES", "CIFAR10_SHA256", "CIFAR10_URL", "DATASETS", "DATA_DIR_ENV",
    "DatasetNotFoundError", "ImageDataset", "SOURCE_BATCHES", "SOURCE_JPEG", "binary_pair",
    "cifar10_pair", "download_cifar10", "list_classes", "load_cifar10", "load_dataset",
    "load_binary_problem", "load_digits_dataset", "load_fashion_mnist", "load_mnist", "read_cifar10_batches",
    "read_idx", "read_idx_folder", "read_image_folder", "resolve_cache_dir", "resolve_data_dir",
    "verify_checksum", "write_cifar10_batch", "write_idx", "class_counts", "stratified_indices",
]
