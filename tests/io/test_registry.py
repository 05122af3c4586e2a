"""Format guessing from the path, and save_recording's refuse-to-overwrite / atomic behaviour."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

import pytest

from muse_graph.errors import DataError
from muse_graph.io import detect_format, load_recording, save_recording
from muse_graph.recording import Recording


def test_detect_format_by_path(tmp_path: Path) -> None:
    (tmp_path / "a.bag").write_bytes(b"")
    (tmp_path / "b.mcap").write_bytes(b"")
    (tmp_path / "ros2").mkdir()
    (tmp_path / "ros2" / "metadata.yaml").write_text("")
    (tmp_path / "csv").mkdir()
    (tmp_path / "csv" / "imu.csv").write_text("")
    expected = {"a.bag": "ros1", "b.mcap": "ros2", "ros2": "ros2", "csv": "csv"}
    for name, fmt in expected.items():
        assert detect_format(tmp_path / name) == fmt, f"{name} should be {fmt}"


@pytest.mark.parametrize("kind", ["empty_dir", "txt_file"])
def test_unknown_layout_says_what_was_expected(tmp_path: Path, kind: str) -> None:
    target = tmp_path / ("thing" if kind == "empty_dir" else "thing.txt")
    if kind == "empty_dir":
        target.mkdir()
    else:
        target.write_text("hello")
    with pytest.raises(DataError, match=r"cannot tell the format.*\.bag.*metadata\.yaml.*imu\.csv"):
        load_recording(target)


def test_missing_path(tmp_path: Path) -> None:
    with pytest.raises(DataError, match="not found"):
        load_recording(tmp_path / "nope.bag")


def test_explicit_format_must_match_the_path(tmp_path: Path) -> None:
    (tmp_path / "a.bag").write_bytes(b"")
    with pytest.raises(DataError, match="ROS 1"):
        load_recording(tmp_path / "a.bag", format="ros2")
    with pytest.raises(DataError, match="unknown format 'hdf5'"):
        load_recording(tmp_path / "a.bag", format="hdf5")


@pytest.mark.parametrize(("fmt", "name"), [("csv", "c"), ("ros1", "r.bag"), ("ros2", "r2")])
def test_save_refuses_an_existing_path(
    tmp_path: Path, make_rec: Callable[..., Recording], fmt: str, name: str
) -> None:
    out = tmp_path / name
    out.mkdir()
    marker = out / "keep.txt"
    marker.write_text("mine")
    with pytest.raises(DataError, match="already exists"):
        save_recording(make_rec(camera=False), out, fmt)
    assert marker.read_text() == "mine", "existing output untouched"
    assert sorted(p.name for p in tmp_path.iterdir()) == [name], "no temp folder left"


@pytest.mark.parametrize(("fmt", "name"), [("csv", "c"), ("ros1", "r.bag"), ("ros2", "r2")])
def test_failed_save_leaves_nothing(
    tmp_path: Path, make_rec: Callable[..., Recording], fmt: str, name: str
) -> None:
    # A meta extra YAML cannot represent: the CSV writer meets it last, after the stream
    # files are written; the bag writers while preparing messages, inside the temp folder.
    rec = make_rec(camera=False)
    rec = rec.replace(meta=dataclasses.replace(rec.meta, extra={"bad": object()}))
    with pytest.raises(DataError, match="cannot be written as YAML"):
        save_recording(rec, tmp_path / name, fmt)
    assert list(tmp_path.iterdir()) == [], "a failure mid-write leaves no file or temp folder"


def test_save_rejects_bad_arguments(tmp_path: Path, make_rec: Callable[..., Recording]) -> None:
    rec = make_rec(camera=False)
    with pytest.raises(DataError, match=r"\*\.bag"):
        save_recording(rec, tmp_path / "x", "ros1")
    with pytest.raises(DataError, match="unknown output format"):
        save_recording(rec, tmp_path / "x", "parquet")
    with pytest.raises(DataError, match="storage"):
        save_recording(rec, tmp_path / "x", "ros2", storage="leveldb")
    with pytest.raises(DataError, match="does not exist"):
        save_recording(rec, tmp_path / "no" / "such" / "dir", "csv")
    assert list(tmp_path.iterdir()) == [], "nothing written"
