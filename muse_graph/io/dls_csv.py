"""The DLS state-estimation benchmark layout (iit-DLSLab/state_estimation_benchmark), read as a
Recording: the files used for the GrandTour ANYmal-D evaluation of MUSE, IEKF and the invariant
smoother.

A folder holding

- ``sensor_data.csv``: one row per sample, columns by position: ``t`` (s), gyro ``ω`` (3, rad/s,
  IMU frame), accelerometer (3, m/s²), joint positions ``q`` (n, rad), joint velocities ``dq``
  (n, rad/s), contact flags (one per leg, > 0.5 is stance);
- ``groundtruth.csv`` (optional): ``t`` (s), position (3, m), quaternion ``qx qy qz qw``
  (normalised on reading), velocity (3, m/s).

A first line that holds letters and does not parse as numbers is a header and is skipped (a
number such as ``1e-05`` does not make a header). The files carry no names, so the config says
what the columns are (``dataset.dls``): the joint names in column order, the leg order of the
contact columns (default: ``robot.legs``, else the robot model's legs) and the frame of the
ground-truth velocity (its frame is not documented upstream; the repository ships a script
that permutes it, so the default drops it). The robot is ``robot.model``. The contact flags
become ``feet.contact``, used by ``frontend.contact.mode: recorded`` (what ``auto`` picks for a
feet stream without forces). The IMU frame is the one ``robot.T_b_imu`` names.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from muse_graph.errors import DataError, RecordingError
from muse_graph.geometry import quat_to_rot
from muse_graph.io.loaded import LoadedRecording
from muse_graph.recording import (
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)
from muse_graph.sanitize import InputPolicy, clean_samples

if TYPE_CHECKING:
    from muse_graph.config import Config

SENSOR_FILE = "sensor_data.csv"
GT_FILE = "groundtruth.csv"
VELOCITY_FRAMES = ("none", "world", "base")
_GT_COLS = 1 + 3 + 4 + 3


@dataclass(frozen=True)
class DlsLayout:
    """What the DLS files do not say about themselves (``dataset.dls`` and ``robot`` keys).

    joints: names of the n joints of the q and dq columns, in column order.
    legs: leg names of the contact columns, in order; None: ``foot_frames``' order, else the
    robot model's. robot: ``robot.model`` (a built-in name or a URDF path). foot_frames:
    ``robot.legs`` (leg -> foot frame) or None. velocity_frame: frame of the ground-truth
    velocity: "world", "base" (rotated into world with the ground-truth attitude) or "none"
    (dropped).
    """

    joints: tuple[str, ...] | None = None
    legs: tuple[str, ...] | None = None
    robot: str | None = None
    foot_frames: dict[str, str] | None = None
    velocity_frame: str = "none"

    @classmethod
    def from_config(cls, cfg: Config) -> DlsLayout:
        """The layout a run config describes."""
        d = cfg.dataset.dls
        return cls(
            joints=None if d.joints is None else tuple(d.joints),
            legs=None if d.legs is None else tuple(d.legs),
            robot=cfg.robot.model,
            foot_frames=None if cfg.robot.legs is None else dict(cfg.robot.legs),
            velocity_frame=d.velocity_frame,
        )


def _is_header(line: str) -> bool:
    fields = [f.strip() for f in line.split(",") if f.strip()]
    try:
        [float(f) for f in fields]
    except ValueError:
        return any(c.isalpha() for c in line)
    return False


def _read_rows(path: Path, what: str) -> np.ndarray:
    """All numeric rows of one DLS CSV file, (N, k) float64 (header line skipped)."""
    try:
        with path.open() as fh:
            first = fh.readline()
    except OSError as exc:
        raise DataError(f"cannot read {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise DataError(f"{path}: not a text file (it is not UTF-8)") from None
    skip = 1 if _is_header(first) else 0
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "input contained no data"
            rows = np.loadtxt(path, delimiter=",", skiprows=skip, dtype=np.float64, ndmin=2)
    except (ValueError, UnicodeDecodeError) as exc:
        msg = str(exc).split("; use")[0]
        raise DataError(f"{path}: {msg} ({what})") from None
    if rows.shape[0] == 0:
        raise DataError(f"{path}: no samples ({what})")
    return rows


def _stamps(t_s: np.ndarray) -> np.ndarray:
    return np.round(t_s * 1e9).astype(np.int64)


def _legs_and_meta(layout: DlsLayout, path: Path) -> tuple[tuple[str, ...], Meta]:
    """Leg order of the contact columns and the meta (robot, legs) the layout gives."""
    if layout.robot is None:
        raise DataError(
            f"{path}: the DLS layout names no robot; set robot.model in the config "
            "(e.g. anymal_c, or a URDF path)"
        )
    from muse_graph.robot import load_robot

    robot = load_robot(layout.robot, legs=layout.foot_frames)
    legs = layout.legs or robot.legs
    unknown = [leg for leg in legs if leg not in robot.foot_frames]
    if unknown:
        raise DataError(
            f"dataset.dls.legs {list(legs)}: leg(s) {unknown} are not legs of robot "
            f"{layout.robot} ({list(robot.legs)}); set robot.legs to map them to foot frames"
        )
    meta = Meta(
        sequence=path.name,
        robot=layout.robot,
        legs={leg: robot.foot_frames[leg] for leg in legs},
        base_dir=path,
    )
    return tuple(legs), meta


def _sensor_streams(
    path: Path, layout: DlsLayout, legs: tuple[str, ...], policy: InputPolicy, notes: list[str]
) -> tuple[ImuStream, JointStream, FeetStream]:
    f = path / SENSOR_FILE
    n_legs = len(legs)
    rows = _read_rows(f, f"t, gyro(3), acc(3), q(n), dq(n), contact({n_legs})")
    n2 = rows.shape[1] - 7 - n_legs
    if layout.joints is None:
        raise DataError(
            f"{f}: set dataset.dls.joints to the names of the {max(n2, 0) // 2} joints of the q "
            "and dq columns, in column order"
        )
    n = len(layout.joints)
    if rows.shape[1] != 7 + 2 * n + n_legs:
        raise DataError(
            f"{f}: rows have {rows.shape[1]} values; the layout for {n} joints and {n_legs} legs "
            f"needs {7 + 2 * n + n_legs} (t, gyro 3, acc 3, q {n}, dq {n}, contact {n_legs})"
        )
    t, cols = clean_samples(SENSOR_FILE, _stamps(rows[:, 0]), {"v": rows}, policy, notes)
    v = cols["v"]
    try:
        imu = ImuStream(t_ns=t, gyro=v[:, 1:4], acc=v[:, 4:7])
        joints = JointStream(
            t_ns=t, names=layout.joints, q=v[:, 7 : 7 + n], dq=v[:, 7 + n : 7 + 2 * n]
        )
        feet = FeetStream(t_ns=t, legs=legs, contact=v[:, 7 + 2 * n :] > 0.5)
    except RecordingError as exc:
        raise RecordingError(f"{f}: {exc}") from None
    return imu, joints, feet


def _groundtruth(
    path: Path, layout: DlsLayout, policy: InputPolicy, notes: list[str]
) -> GroundTruthStream | None:
    f = path / GT_FILE
    if not f.is_file():
        return None
    rows = _read_rows(f, "t, p(3), qx qy qz qw, v(3)")
    if rows.shape[1] != _GT_COLS:
        raise DataError(
            f"{f}: rows have {rows.shape[1]} values, the layout needs {_GT_COLS} "
            "(t, p 3, qx qy qz qw, v 3)"
        )
    t, cols = clean_samples(GT_FILE, _stamps(rows[:, 0]), {"v": rows}, policy, notes)
    v = cols["v"]
    q = v[:, [7, 4, 5, 6]]  # xyzw -> wxyz
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    if (norm < 1e-9).any():
        raise DataError(f"{f}: row {int(np.argmax(norm < 1e-9))} holds a zero quaternion")
    q = q / norm
    vel: np.ndarray | None = v[:, 8:11]
    if layout.velocity_frame == "base":
        vel = np.einsum("nij,nj->ni", quat_to_rot(q), v[:, 8:11])
    elif layout.velocity_frame == "none":
        vel = None
        notes.append(
            f"{GT_FILE}: velocity dropped (its frame is not documented; set "
            "dataset.dls.velocity_frame to world or base to keep it)"
        )
    try:
        return GroundTruthStream(t_ns=t, position=v[:, 1:4], quat=q, velocity=vel)
    except RecordingError as exc:
        raise RecordingError(f"{f}: {exc}") from None


def read_dls_csv(
    path: Path, layout: DlsLayout, policy: InputPolicy | None = None
) -> LoadedRecording:
    """Read a DLS benchmark folder (see the module docstring) as a Recording.

    policy: sort, de-duplicate and drop non-finite rows as :mod:`muse_graph.sanitize` says;
    None: the default policy. Raises DataError naming the file and what the layout needs.
    """
    path = Path(path)
    if not (path / SENSOR_FILE).is_file():
        raise DataError(f"{path}: required file {SENSOR_FILE} is missing (DLS benchmark layout)")
    if layout.velocity_frame not in VELOCITY_FRAMES:
        raise DataError(
            f"dataset.dls.velocity_frame {layout.velocity_frame!r}: expected one of "
            f"{', '.join(VELOCITY_FRAMES)}"
        )
    policy = policy or InputPolicy()
    notes: list[str] = []
    legs, meta = _legs_and_meta(layout, path)
    imu, joints, feet = _sensor_streams(path, layout, legs, policy, notes)
    gt = _groundtruth(path, layout, policy, notes)
    rec = Recording(meta=meta, imu=imu, joints=joints, feet=feet, groundtruth=gt)
    sources = {
        "imu": SENSOR_FILE,
        "joints": SENSOR_FILE,
        "feet": f"{SENSOR_FILE} (contact flags)",
        "camera": "-",
        "groundtruth": GT_FILE,
    }
    return LoadedRecording(rec, "dls-csv", sources, notes)
