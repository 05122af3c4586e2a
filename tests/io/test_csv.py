"""CSV folder reading rules: exact floats, column order, optional groups and clear errors."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from iohelpers import JOINTS, assert_same_recording

from muse_graph.errors import DataError, RecordingError
from muse_graph.io import load_recording, save_recording
from muse_graph.recording import ImuStream, JointStream, Meta, Recording

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=40, deadline=None)
@given(
    values=st.lists(st.tuples(*[finite] * 6), min_size=1, max_size=8),
    t0=st.integers(min_value=-(2**62), max_value=2**62),
)
def test_any_float64_and_int64_survives_csv_exactly(
    tmp_path_factory: pytest.TempPathFactory, values: list[tuple[float, ...]], t0: int
) -> None:
    arr = np.array(values, dtype=np.float64)
    t = t0 + np.arange(len(arr), dtype=np.int64) * 3
    imu = ImuStream(t_ns=t, acc=arr[:, :3], gyro=arr[:, 3:])
    joints = JointStream(t_ns=t, names=("j",), q=arr[:, :1])
    rec = Recording(meta=Meta(), imu=imu, joints=joints)
    out = tmp_path_factory.mktemp("hyp") / "rec"
    save_recording(rec, out, "csv")
    back = load_recording(out)
    assert np.array_equal(back.imu.t_ns, t), "int64 stamps exact (beyond float64's 2^53)"
    # Compare bit patterns so that -0.0 vs 0.0 would also be caught.
    assert (back.imu.acc.view(np.int64) == arr[:, :3].view(np.int64)).all(), "acc bits changed"
    assert (back.imu.gyro.view(np.int64) == arr[:, 3:].view(np.int64)).all(), "gyro bits changed"


@pytest.fixture
def folder(tmp_path: Path, make_rec: Callable[..., Recording]) -> Path:
    out = tmp_path / "rec"
    save_recording(make_rec(), out, "csv")
    return out


def _edit(path: Path, fn: Callable[[list[list[str]]], list[list[str]]]) -> None:
    rows = [line.split(",") for line in path.read_text().splitlines()]
    path.write_text("\n".join(",".join(r) for r in fn(rows)) + "\n")


def _drop(*names: str) -> Callable[[list[list[str]]], list[list[str]]]:
    """An edit removing the columns whose header starts with any of ``names``."""

    def edit(rows: list[list[str]]) -> list[list[str]]:
        keep = [i for i, h in enumerate(rows[0]) if not h.startswith(names)]
        return [[r[i] for i in keep] for r in rows]

    return edit


def test_columns_in_any_order(folder: Path, make_rec: Callable[..., Recording]) -> None:
    rng = np.random.default_rng(3)
    for name in ("imu.csv", "joints.csv", "feet.csv", "camera.csv", "groundtruth.csv"):

        def shuffle(rows: list[list[str]]) -> list[list[str]]:
            perm = [0, *(1 + rng.permutation(len(rows[0]) - 1))]
            return [[r[i] for i in perm] for r in rows]

        _edit(folder / name, shuffle)
    back = load_recording(folder)
    ref = make_rec()
    # Joint and leg order follow the file; compare by name.
    for j in JOINTS:
        a, b = ref.joints.index(j), back.joints.index(j)
        assert np.array_equal(ref.joints.q[:, a], back.joints.q[:, b]), f"q of {j}"
        assert np.array_equal(ref.joints.tau[:, a], back.joints.tau[:, b]), f"tau of {j}"
    assert ref.feet is not None and back.feet is not None
    for leg in ref.feet.legs:
        a, b = ref.feet.legs.index(leg), back.feet.legs.index(leg)
        assert np.array_equal(ref.feet.force[:, a], back.feet.force[:, b]), f"force of {leg}"
        assert np.array_equal(ref.feet.gt_slip[:, a], back.feet.gt_slip[:, b]), f"slip of {leg}"
    assert np.array_equal(ref.camera.quat, back.camera.quat), "camera quat by column name"


def test_normal_force_only_feet(folder: Path) -> None:
    _edit(folder / "feet.csv", _drop("fx_", "fy_"))
    feet = load_recording(folder).feet
    assert feet is not None and feet.force is None, "only fz_ columns: no force vector"
    assert feet.normal_force is not None and feet.normal_force.shape[1] == 4, "fz per leg"


def test_minimal_folder_without_meta(tmp_path: Path, folder: Path) -> None:
    mini = tmp_path / "mini"
    mini.mkdir()
    shutil.copy(folder / "imu.csv", mini)
    shutil.copy(folder / "joints.csv", mini)
    rec = load_recording(mini)
    assert rec.feet is None and rec.camera is None and rec.groundtruth is None, "optional files"
    assert rec.meta.base_dir == mini, "relative paths refer to the folder"
    assert rec.meta.robot == "", "no meta.yaml: no robot is invented (issue 20 item 1)"


def test_same_recording_after_shuffle_free_reload(
    folder: Path, make_rec: Callable[..., Recording]
) -> None:
    assert_same_recording(make_rec(), load_recording(folder))


@pytest.mark.parametrize(
    ("name", "edit", "error", "pattern"),
    [
        ("imu.csv", lambda r: [[*x, "0"] for x in r[:1]] + r[1:], DataError, r"imu\.csv.*row"),
        ("imu.csv", lambda r: [r[0] + ["bogus"]] + [[*x, "1"] for x in r[1:]], DataError,
         r"unknown columns \['bogus'\]"),
        ("imu.csv", lambda r: [["time", *r[0][1:]], *r[1:]], DataError, "must start with t_ns"),
        ("imu.csv", lambda r: [r[0], r[1], [r[2][0], "nan", *r[2][2:]], *r[3:]], RecordingError,
         r"imu\.csv: imu\.acc: non-finite value at index 1"),
        ("imu.csv", lambda r: [r[0], r[2], r[1], *r[3:]], RecordingError,
         r"imu\.csv: imu: timestamps not strictly increasing at index 1"),
        ("imu.csv", lambda r: [r[0], [r[1][0], "1,2", *r[1][2:]], *r[2:]], DataError, r"imu\.csv"),
        ("feet.csv", lambda r: [r[0], [*r[1][:13], "2", *r[1][14:]], *r[2:]], DataError,
         r"flags must be 0 or 1"),
        ("feet.csv", _drop("fx_FL"), DataError, r"fx_<leg> columns name legs"),
        ("feet.csv", _drop("fx_"), DataError, r"give both fx_<leg> and fy_<leg>"),
        ("joints.csv", _drop("tau_RR_calf"), DataError, r"tau_<joint> columns .* do not match"),
        ("joints.csv", _drop("q_"), DataError, r"no q_<joint> columns"),
        ("camera.csv", _drop("var_rz"), DataError, r"var_rz.*give all or none"),
        ("groundtruth.csv", _drop("qw"), DataError, r"missing columns \['qw'\]"),
        ("camera.csv", lambda r: [r[0], [*r[1][:4], "2.0", *r[1][5:]], *r[2:]], RecordingError,
         r"camera\.quat: quaternion at index 0 has norm"),
    ],
)  # fmt: skip
def test_bad_csv_gives_one_clear_error(
    folder: Path,
    name: str,
    edit: Callable[[list[list[str]]], list[list[str]]],
    error: type[Exception],
    pattern: str,
) -> None:
    _edit(folder / name, edit)
    with pytest.raises(error, match=pattern):
        load_recording(folder)


def test_missing_required_file(folder: Path) -> None:
    (folder / "joints.csv").unlink()
    with pytest.raises(DataError, match=r"required file joints\.csv is missing"):
        load_recording(folder, format="csv")


def test_bad_meta_yaml(folder: Path) -> None:
    (folder / "meta.yaml").write_text("T_b_imu: [1, 2, 3]\n")
    with pytest.raises(DataError, match=r"meta\.yaml.*T_b_imu must be"):
        load_recording(folder)


def test_missing_imu_csv_beside_joints_csv(folder: Path) -> None:
    # issue 20: without imu.csv the folder used to be "of unknown format"
    (folder / "imu.csv").unlink()
    with pytest.raises(DataError, match=r"required file imu\.csv is missing"):
        load_recording(folder)


def test_broken_meta_yaml_is_one_line_naming_the_line(folder: Path) -> None:
    (folder / "meta.yaml").write_text("sequence: s\nrobot: aliengo\nlegs: {FL: FL_foot\n  T: [1\n")
    with pytest.raises(DataError) as err:
        load_recording(folder)
    msg = str(err.value)
    assert "\n" not in msg, f"one line, not the parser's multi-line report: {msg!r}"
    assert "meta.yaml" in msg and "not valid YAML (line 4" in msg, msg


def test_binary_csv_names_file_and_line(folder: Path) -> None:
    imu = folder / "imu.csv"
    lines = imu.read_bytes().split(b"\n")
    lines[7] = lines[7][:5] + b"\xe8\x00\xff" + lines[7][5:]  # line 8 of the file
    imu.write_bytes(b"\n".join(lines))
    with pytest.raises(DataError) as err:
        load_recording(folder)
    msg = str(err.value)
    assert msg.startswith(f"{imu} line 8: byte 0xe8 is not UTF-8 text"), msg
    assert "binary or corrupted" in msg and "\n" not in msg, msg
    imu.write_bytes(b"\xff\xfe" + b"\x00" * 20)
    with pytest.raises(DataError, match=r"imu\.csv line 1: byte 0xff is not UTF-8"):
        load_recording(folder)
