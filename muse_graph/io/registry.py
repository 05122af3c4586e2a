"""Guess a recording's format from its path, and load or save it atomically.

| path | format |
|---|---|
| ``*.bag`` file | ros1 |
| directory with ``metadata.yaml`` | ros2 |
| ``*.mcap`` (or ``*.db3``) file | ros2, a single storage file |
| directory with ``imu.csv`` | csv |
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import Literal

from muse_graph.config import TopicMap
from muse_graph.errors import DataError
from muse_graph.io.bag_reader import read_bag
from muse_graph.io.bag_writer import Storage, write_bag
from muse_graph.io.csv_folder import read_csv_folder, write_csv_folder
from muse_graph.io.loaded import LoadedRecording
from muse_graph.recording import Recording
from muse_graph.sanitize import InputPolicy

FORMATS = ("ros1", "ros2", "csv")
Format = Literal["ros1", "ros2", "csv"]
STORAGES = ("mcap", "sqlite3")

_EXPECTED = (
    "expected a .bag file (ROS 1), a ROS 2 bag directory with metadata.yaml, a .mcap file, "
    "or a CSV folder with imu.csv"
)


def detect_format(path: Path) -> str:
    """The format of the recording at ``path``: "ros1", "ros2" or "csv" (DataError if unknown)."""
    path = Path(path)
    if not path.exists():
        raise DataError(f"recording not found: {path}")
    if path.is_file():
        if path.suffix == ".bag":
            return "ros1"
        if path.suffix in (".mcap", ".db3"):
            return "ros2"
    elif path.is_dir():
        if (path / "metadata.yaml").is_file():
            return "ros2"
        if (path / "imu.csv").is_file():
            return "csv"
        if (path / "joints.csv").is_file() or (path / "meta.yaml").is_file():
            raise DataError(f"{path}: required file imu.csv is missing (a CSV folder needs it)")
    raise DataError(f"cannot tell the format of {path}: {_EXPECTED}")


def read_recording(
    path: Path,
    format: str = "auto",
    topics: TopicMap | None = None,
    policy: InputPolicy | None = None,
) -> LoadedRecording:
    """Load a recording with its provenance (see :class:`LoadedRecording`).

    policy: clean each stream's samples as :func:`muse_graph.sanitize.clean_samples` does,
    noting what changed in ``notes``; None (default): unsorted, repeated or non-finite samples
    are an error.
    """
    path = Path(path)
    fmt = detect_format(path) if format == "auto" else format
    if fmt not in FORMATS:
        raise DataError(f"unknown format {format!r}; expected auto, {', '.join(FORMATS)}")
    if not path.exists():
        raise DataError(f"recording not found: {path}")
    if fmt == "csv":
        loaded = read_csv_folder(path, policy)
        if topics is not None and topics.explicit():
            loaded.notes.append("the topic map applies to bags only; ignored for a CSV folder")
        return loaded
    if fmt == "ros1" and path.suffix != ".bag":
        raise DataError(f"{path}: a ROS 1 bag must be a .bag file")
    if fmt == "ros2" and path.suffix == ".bag":
        raise DataError(f"{path}: a .bag file is ROS 1, not ROS 2")
    return read_bag(path, topics, policy)


def load_recording(
    path: Path,
    format: str = "auto",
    topics: TopicMap | None = None,
    policy: InputPolicy | None = None,
) -> Recording:
    """Read the recording at ``path``: a ROS 1 .bag, a ROS 2 bag (directory or .mcap file) or a
    CSV folder. ``format`` "auto" guesses it from the path; ``topics`` maps bag topics to streams;
    ``policy`` cleans samples (see :func:`read_recording`).
    """
    return read_recording(path, format, topics, policy).recording


def guess_output_format(path: Path) -> str:
    """Output format from a destination name: ``.bag`` means ros1; anything else needs --format."""
    if Path(path).suffix == ".bag":
        return "ros1"
    raise DataError(
        f"cannot guess the output format of {path} from its name; give the format "
        f"({', '.join(FORMATS)})"
    )


def save_recording(
    rec: Recording,
    path: Path,
    format: str,
    storage: str = "mcap",
    topics: TopicMap | None = None,
) -> None:
    """Write ``rec`` to a NEW ``path`` as "ros1" (.bag file), "ros2" (bag directory of
    ``storage`` "mcap" or "sqlite3") or "csv" (folder).

    The output is built under a temporary name beside ``path`` and renamed into place, so a
    failure leaves nothing behind. An existing ``path`` is refused.
    """
    path = Path(path)
    if format not in FORMATS:
        raise DataError(f"unknown output format {format!r}; expected {', '.join(FORMATS)}")
    if storage not in STORAGES:
        raise DataError(f"unknown ROS 2 storage {storage!r}; expected {', '.join(STORAGES)}")
    if format == "ros1" and path.suffix != ".bag":
        raise DataError(f"{path}: a ROS 1 bag must be named *.bag")
    if path.exists() or path.is_symlink():
        raise DataError(f"{path} already exists; refusing to overwrite it")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise DataError(f"output folder {parent} does not exist")
    # The temp dir is a sibling (same filesystem, so the rename is atomic); the output inside it
    # already has its final name, which ROS 2 bags embed in their storage file names.
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=parent))
    try:
        staged = tmp / path.name
        if format == "csv":
            write_csv_folder(rec, staged)
        else:
            write_bag(rec, staged, 1 if format == "ros1" else 2, _storage(storage), topics)
        if path.exists():
            raise DataError(f"{path} appeared while writing; refusing to overwrite it")
        staged.rename(path)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _storage(storage: str) -> Storage:
    return "sqlite3" if storage == "sqlite3" else "mcap"
