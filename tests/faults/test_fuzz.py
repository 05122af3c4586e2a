"""Hypothesis fuzzing: the CSV reader, the config loader and the Recording validators raise only
the project's documented errors (MuseGraphError subclasses), whatever the input."""

from __future__ import annotations

import contextlib
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from muse_graph.config import apply_overrides, config_from_dict, load_config
from muse_graph.errors import MuseGraphError
from muse_graph.io.csv_folder import read_csv_folder
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)
from muse_graph.sanitize import InputPolicy, check_recording

SETTINGS = settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

CELLS = st.sampled_from(
    ["0", "1", "-1", "2.5", "1e-3", "nan", "inf", "-inf", "1e400", "", " ", "abc", "0x10",
     "9223372036854775808", "-9223372036854775809", "4000000", "true", "1,2", '"3"', "\u00e9"]
)  # fmt: skip
HEADERS = st.sampled_from(["t_ns", "ax", "ay", "az", "wx", "wy", "wz", "q_FL_hip_joint", "x", ""])


@st.composite
def csv_text(draw: Any) -> str:
    """A CSV-ish text: a header of plausible and wrong names, rows of good and bad cells."""
    header = draw(st.lists(HEADERS, min_size=0, max_size=8))
    if draw(st.booleans()):
        header = ["t_ns", "ax", "ay", "az", "wx", "wy", "wz"][: draw(st.integers(1, 7))] + header
    n_rows = draw(st.integers(0, 6))
    lines = [",".join(header)]
    for i in range(n_rows):
        width = draw(st.integers(0, len(header) + 2))
        cells = [str(i * 4_000_000) if draw(st.booleans()) else draw(CELLS)]
        cells += [draw(CELLS) for _ in range(max(width - 1, 0))]
        lines.append(",".join(cells))
    return "\n".join(lines) + ("\n" if draw(st.booleans()) else "")


GOOD_JOINTS = "t_ns,q_a\n0,0.1\n4000000,0.2\n8000000,0.3\n"


@pytest.fixture(scope="module")
def folder() -> Any:
    d = Path(tempfile.mkdtemp(prefix="fuzz_csv_"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


@SETTINGS
@given(text=csv_text(), raw=st.binary(max_size=64), which=st.sampled_from(["imu", "joints"]))
def test_csv_reader_raises_only_documented_errors(
    folder: Path, text: str, raw: bytes, which: str
) -> None:
    good_imu = "t_ns,ax,ay,az,wx,wy,wz\n0,0,0,9.81,0,0,0\n4000000,0,0,9.81,0,0,0\n"
    (folder / "imu.csv").write_text(good_imu)
    (folder / "joints.csv").write_text(GOOD_JOINTS)
    target = folder / f"{which}.csv"
    if raw and raw[0] % 4 == 0:
        target.write_bytes(raw)  # arbitrary bytes, often not UTF-8
    else:
        target.write_text(text)
    for policy in (None, InputPolicy(), InputPolicy(sort=True, max_bad_fraction=1.0)):
        try:
            loaded = read_csv_folder(folder, policy)
        except MuseGraphError:
            continue
        with contextlib.suppress(MuseGraphError):
            check_recording(loaded.recording, policy)


KEYS = st.sampled_from(
    ["dataset", "path", "simulate", "scenario", "duration", "frontend", "slip", "v_slip",
     "backend", "estimators", "max_gap_s", "sort", "outputs", "formats", "x", "0", "camera"]
)  # fmt: skip
SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-(10**20), 10**20), st.floats(allow_nan=True),
    st.text(max_size=8), st.sampled_from(["off", "flat_trot", "png", "1e-3", "-"]),
)  # fmt: skip
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(KEYS, inner, max_size=4)),
    max_leaves=12,
)


@SETTINGS
@given(doc=st.dictionaries(KEYS, VALUES, max_size=5))
def test_config_dicts_raise_only_config_errors(doc: dict[str, Any]) -> None:
    with contextlib.suppress(MuseGraphError):
        config_from_dict(doc)


@SETTINGS
@given(
    text=st.text(
        alphabet=st.sampled_from(list("abc:- \n\t[]{},'\"!&*#|>%@`0123456789.e")), max_size=60
    ),
    overrides=st.lists(st.text(max_size=20), max_size=3),
)
def test_config_files_and_overrides_raise_only_config_errors(
    folder: Path, text: str, overrides: list[str]
) -> None:
    path = folder / "fuzz.yaml"
    path.write_text(text)
    with contextlib.suppress(MuseGraphError):
        load_config(path, overrides)
    with contextlib.suppress(MuseGraphError):
        apply_overrides({"a": {"b": 1}, "c": 2}, overrides)


def arrays(min_dims: int = 0, max_dims: int = 3) -> Any:
    dtypes = st.sampled_from([np.float64, np.float32, np.int64, np.int32, np.bool_, np.complex128])
    shapes = hnp.array_shapes(min_dims=min_dims, max_dims=max_dims, min_side=0, max_side=5)
    return hnp.arrays(dtypes, shapes)


ANY = st.one_of(
    arrays(), st.none(), st.just([["a", "b"]]), st.just(object()), st.integers(), st.text()
)


@SETTINGS
@given(
    t=st.one_of(arrays(0, 2), st.just(np.arange(5) * 4_000_000)),
    a=ANY,
    b=ANY,
    c=ANY,
    names=st.lists(st.sampled_from(["a", "b", "a"]), max_size=3),
)
def test_recording_validators_raise_only_recording_errors(
    t: Any, a: Any, b: Any, c: Any, names: list[str]
) -> None:
    makers = [
        lambda: ImuStream(t_ns=t, acc=a, gyro=b),
        lambda: JointStream(t_ns=t, names=tuple(names), q=a, dq=b, tau=c),
        lambda: FeetStream(t_ns=t, legs=tuple(names), force=a, normal_force=b, contact=c),
        lambda: CameraStream(t_ns=t, position=a, quat=b, lin_vel=c, ang_vel=a),
        lambda: GroundTruthStream(t_ns=t, position=a, quat=b, velocity=c),
    ]
    built = []
    for make in makers:
        with contextlib.suppress(MuseGraphError):
            built.append(make())
    imu = next((s for s in built if isinstance(s, ImuStream)), None)
    js = next((s for s in built if isinstance(s, JointStream)), None)
    if imu is not None and js is not None:
        with contextlib.suppress(MuseGraphError):
            check_recording(Recording(meta=Meta(), imu=imu, joints=js))
