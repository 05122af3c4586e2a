"""Damaged files, run through ``muse-graph run``: a truncated ROS 1 bag, a ROS 2 bag directory
without its storage file, empty files, and a topic whose message type is not the expected one.
Each stops with exit 2 and one line naming what is wrong."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag2 import Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from muse_graph.io import save_recording
from tests.faults.helpers import assert_exit2, run_cli, write_config


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("file_faults")


@pytest.fixture(scope="module")
def cfg(work: Path) -> Path:
    return write_config(work, ["filter"])


@pytest.fixture(scope="module")
def rec(sim: Callable[..., Any]) -> Any:
    return sim("flat_trot", duration=8.0)


def run(cfg: Path, data: Path, out: Path, capsys: Any) -> Any:
    return run_cli(["run", str(cfg), "--data", str(data), "--out", str(out)], capsys)


def test_truncated_ros1_bag(rec: Any, work: Path, cfg: Path, capsys: Any) -> None:
    bag = work / "whole.bag"
    save_recording(rec, bag, "ros1")
    data = bag.read_bytes()
    cut = work / "cut.bag"
    cut.write_bytes(data[: len(data) * 2 // 3])  # as if the recorder died mid-write
    out = work / "cut_run"
    assert_exit2(run(cfg, cut, out, capsys), out, f"cannot read bag {cut}", "truncated or corrupt")


def test_ros2_bag_missing_its_storage_file(rec: Any, work: Path, cfg: Path, capsys: Any) -> None:
    bag = work / "ros2bag"
    save_recording(rec, bag, "ros2")
    storage = [p for p in bag.iterdir() if p.suffix == ".mcap"]
    assert len(storage) == 1, f"expected one .mcap in {list(bag.iterdir())}"
    storage[0].unlink()
    out = work / "ros2_run"
    assert_exit2(run(cfg, bag, out, capsys), out, f"cannot read bag {bag}", storage[0].name)


@pytest.mark.parametrize("kind", ["bag", "mcap", "csv"])
def test_empty_file(kind: str, rec: Any, work: Path, cfg: Path, capsys: Any) -> None:
    if kind == "csv":
        data = work / "empty_csv"
        save_recording(rec, data, "csv")
        (data / "imu.csv").write_text("")
        expect = [f"{data / 'imu.csv'}: the file is empty"]
    else:
        data = work / f"empty.{kind}"
        data.write_bytes(b"")
        expect = [f"cannot read bag {data}", "seems to be empty"]
    out = work / f"empty_{kind}_run"
    assert_exit2(run(cfg, data, out, capsys), out, *expect)


RAW_IMU = "vendor_msgs/msg/RawImu"
RAW_IMU_MSG = "std_msgs/Header header\nint32[6] counts\n"


def test_unknown_message_type_on_a_mapped_topic(work: Path, capsys: Any) -> None:
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(RAW_IMU_MSG, RAW_IMU))
    bag = work / "vendor_bag"
    with Writer(bag, version=9) as w:
        conn = w.add_connection("/vendor/imu", RAW_IMU, typestore=store)
        Header = store.types["std_msgs/msg/Header"]
        Time = store.types["builtin_interfaces/msg/Time"]
        Raw = store.types[RAW_IMU]
        for i in range(5):
            msg = Raw(Header(Time(0, i * 4_000_000), "imu"), np.zeros(6, dtype=np.int32))
            w.write(conn, i * 4_000_000, store.serialize_cdr(msg, RAW_IMU))
    cfg = write_config(work, ["filter"], dataset={"topics": {"imu": "/vendor/imu"}})
    out = work / "vendor_run"
    assert_exit2(
        run(cfg, bag, out, capsys),
        out,
        "topic '/vendor/imu' (imu) has type vendor_msgs/msg/RawImu",
        "expected sensor_msgs/msg/Imu",
    )
    shutil.rmtree(bag)
