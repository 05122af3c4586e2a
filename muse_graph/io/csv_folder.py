"""The CSV folder format (docs/interfaces.md §2; ``data/README.md`` documents every column).

A folder holds ``imu.csv`` and ``joints.csv`` (required), optional ``feet.csv``, ``camera.csv``,
``groundtruth.csv`` and ``meta.yaml``. Every CSV has a header row and ``t_ns`` (int64 ns) first;
the other columns may come in any order. Floats are written in Python's shortest repr, which
reads back to the identical float64; flags are written 0/1.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from muse_graph.errors import DataError, RecordingError
from muse_graph.io.loaded import LoadedRecording
from muse_graph.io.metadoc import meta_from_yaml, meta_to_yaml
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)
from muse_graph.sanitize import InputPolicy, clean_samples

FILES = {
    "imu": "imu.csv",
    "joints": "joints.csv",
    "feet": "feet.csv",
    "camera": "camera.csv",
    "groundtruth": "groundtruth.csv",
}
META_FILE = "meta.yaml"

IMU_COLS = ("ax", "ay", "az", "wx", "wy", "wz")
POSE_COLS = ("px", "py", "pz", "qw", "qx", "qy", "qz")
TWIST_COLS = ("vx", "vy", "vz", "wx", "wy", "wz")
VAR_COLS = ("var_px", "var_py", "var_pz", "var_rx", "var_ry", "var_rz")
VEL_COLS = ("vx", "vy", "vz")
JOINT_PREFIXES = ("q_", "dq_", "tau_")
# Longest prefix first, so e.g. "gt_contact_FL" is not taken for a "contact_" column.
FEET_PREFIXES = ("gt_contact_", "gt_slip_", "contact_", "fx_", "fy_", "fz_")

F64 = NDArray[np.float64]

# -- writing ----------------------------------------------------------------------------------


def _write_table(
    path: Path, header: Sequence[str], t_ns: NDArray[np.int64], cols: Sequence[np.ndarray]
) -> None:
    """Write ``t_ns`` then the (N, k) blocks in ``cols`` (float or bool) as one CSV."""
    n = len(t_ns)
    columns: list[list[str]] = [[str(t) for t in t_ns.tolist()]]
    for c in cols:
        c2 = c.reshape(n, int(np.prod(c.shape[1:])))
        for col in c2.T.tolist():
            if c2.dtype == np.bool_:
                columns.append(["1" if v else "0" for v in col])
            else:
                columns.append(list(map(float.__repr__, col)))  # shortest round-trip form
    if len(columns) != len(header):
        raise AssertionError(f"{path.name}: {len(columns)} columns for {len(header)} names")
    lines = [",".join(header), *(",".join(row) for row in zip(*columns, strict=True))]
    path.write_text("\n".join(lines) + "\n")


def write_csv_folder(rec: Recording, path: Path) -> None:
    """Write ``rec`` as a new CSV folder at ``path`` (created; it must not exist)."""
    path = Path(path)
    path.mkdir(parents=False, exist_ok=False)
    imu = rec.imu
    _write_table(path / FILES["imu"], ("t_ns", *IMU_COLS), imu.t_ns, [imu.acc, imu.gyro])

    j = rec.joints
    header = ["t_ns", *(f"q_{n}" for n in j.names)]
    blocks: list[np.ndarray] = [j.q]
    for prefix, arr in (("dq_", j.dq), ("tau_", j.tau)):
        if arr is not None:
            header += [f"{prefix}{n}" for n in j.names]
            blocks.append(arr)
    _write_table(path / FILES["joints"], header, j.t_ns, blocks)

    if rec.feet is not None:
        f = rec.feet
        header = ["t_ns"]
        blocks = []
        if f.force is not None:
            for k, leg in enumerate(f.legs):
                header += [f"fx_{leg}", f"fy_{leg}", f"fz_{leg}"]
                blocks.append(f.force[:, k, :])
        elif f.normal_force is not None:
            header += [f"fz_{leg}" for leg in f.legs]
            blocks.append(f.normal_force)
        for prefix, flags in (("contact_", f.contact), ("gt_contact_", f.gt_contact)):
            if flags is not None:
                header += [f"{prefix}{leg}" for leg in f.legs]
                blocks.append(flags)
        if f.gt_slip is not None:
            header += [f"gt_slip_{leg}" for leg in f.legs]
            blocks.append(f.gt_slip)
        _write_table(path / FILES["feet"], header, f.t_ns, blocks)

    if rec.camera is not None:
        c = rec.camera
        header = ["t_ns", *POSE_COLS, *TWIST_COLS]
        blocks = [c.position, c.quat, c.lin_vel, c.ang_vel]
        if c.pose_var is not None:
            header += VAR_COLS
            blocks.append(c.pose_var)
        _write_table(path / FILES["camera"], header, c.t_ns, blocks)

    if rec.groundtruth is not None:
        g = rec.groundtruth
        header = ["t_ns", *POSE_COLS]
        blocks = [g.position, g.quat]
        if g.velocity is not None:
            header += VEL_COLS
            blocks.append(g.velocity)
        _write_table(path / FILES["groundtruth"], header, g.t_ns, blocks)

    if not rec.meta.is_default():  # never invent a meta.yaml the source did not have
        (path / META_FILE).write_text(meta_to_yaml(rec.meta))


# -- reading ----------------------------------------------------------------------------------


def _not_text(path: Path) -> DataError:
    """The error for a CSV that holds bytes that are not UTF-8 text, naming the first bad line."""
    raw = path.read_bytes()
    try:
        raw.decode("utf-8")
        where = ""
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        where = f" line {line}: byte 0x{raw[exc.start]:02x} is not UTF-8 text"
    return DataError(
        f"{path}{where or ': not UTF-8 text'}; the file looks binary or corrupted "
        "(a CSV must be plain text: re-export it, or cut the damaged rows)"
    )


class _Table:
    """One CSV file: its column names, int64 stamps and float values by column name."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            with path.open() as fh:
                first = fh.readline()
        except OSError as exc:
            raise DataError(f"cannot read {path}: {exc.strerror}") from None
        except UnicodeDecodeError:
            raise _not_text(path) from None
        if not first:
            raise DataError(f"{path}: the file is empty (a CSV needs a header row and samples)")
        self.columns = [c.strip() for c in first.strip().split(",")] if first.strip() else []
        if not self.columns or self.columns[0] != "t_ns":
            raise DataError(f"{path}: the header row must start with t_ns, got {first.strip()!r}")
        dup = sorted({c for c in self.columns if self.columns.count(c) > 1})
        if dup:
            raise DataError(f"{path}: duplicate columns {dup}")
        k = len(self.columns)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # "input contained no data"
                self.t_ns = np.loadtxt(
                    path, delimiter=",", skiprows=1, usecols=0, dtype=np.int64, ndmin=1
                )
                # All columns (not usecols), so that a row of the wrong length is an error.
                table = np.loadtxt(path, delimiter=",", skiprows=1, dtype=np.float64, ndmin=2)
            if table.size and table.shape[1] != k:
                raise DataError(f"{path}: rows have {table.shape[1]} values, the header {k} names")
            self.values: F64 = table.reshape(-1, k)[:, 1:]
        except UnicodeDecodeError:
            raise _not_text(path) from None
        except ValueError as exc:
            # numpy appends advice about its own API after a ';' that means nothing to users
            raise DataError(f"{path}: {str(exc).split('; use')[0]}") from None
        self._index = {c: i - 1 for i, c in enumerate(self.columns) if i}

    def clean(self, stream: str, policy: InputPolicy, notes: list[str]) -> None:
        """Sort, de-duplicate and drop non-finite rows as ``policy`` says (see sanitize)."""
        self.t_ns, cols = clean_samples(stream, self.t_ns, {"values": self.values}, policy, notes)
        self.values = cols["values"]

    def has(self, name: str) -> bool:
        return name in self._index

    def cols(self, names: Sequence[str]) -> F64:
        """Columns (N, len(names)) float64."""
        missing = [n for n in names if n not in self._index]
        if missing:
            raise DataError(f"{self.path}: missing columns {missing}")
        return self.values[:, [self._index[n] for n in names]]

    def flags(self, names: Sequence[str]) -> NDArray[np.bool_]:
        v = self.cols(names)
        bad = (v != 0.0) & (v != 1.0)
        if bad.any():
            i, j = (int(x[0]) for x in np.nonzero(bad))
            raise DataError(
                f"{self.path}: column {names[j]} row {i} holds {v[i, j]!r}; flags must be 0 or 1"
            )
        return v.astype(np.bool_)

    def check_known(self, allowed: set[str], hint: str) -> None:
        unknown = [c for c in self.columns[1:] if c not in allowed]
        if unknown:
            raise DataError(f"{self.path}: unknown columns {unknown}; expected {hint}")

    def optional_group(self, names: Sequence[str]) -> F64 | None:
        """All of ``names`` (N, k), or None when none is present; a partial group is an error."""
        present = [n for n in names if self.has(n)]
        if not present:
            return None
        if len(present) != len(names):
            missing = [n for n in names if not self.has(n)]
            raise DataError(f"{self.path}: has {present} but not {missing}; give all or none")
        return self.cols(names)


def _imu(tab: _Table) -> ImuStream:
    tab.check_known(set(IMU_COLS), ", ".join(IMU_COLS))
    v = tab.cols(IMU_COLS)
    return ImuStream(t_ns=tab.t_ns, acc=v[:, :3], gyro=v[:, 3:])


def _split_prefixed(tab: _Table, prefixes: Sequence[str]) -> dict[str, list[str]]:
    """Column suffixes by prefix, in column order; unknown columns are an error."""
    out: dict[str, list[str]] = {p: [] for p in prefixes}
    unknown = []
    for c in tab.columns[1:]:
        p = next((p for p in prefixes if c.startswith(p) and len(c) > len(p)), None)
        if p is None:
            unknown.append(c)
        else:
            out[p].append(c[len(p) :])
    if unknown:
        raise DataError(
            f"{tab.path}: unknown columns {unknown}; expected names starting with "
            f"{', '.join(prefixes)}"
        )
    return out


def _joints(tab: _Table) -> JointStream:
    groups = _split_prefixed(tab, JOINT_PREFIXES)
    names = groups["q_"]
    if not names:
        raise DataError(f"{tab.path}: no q_<joint> columns")
    blocks: dict[str, F64 | None] = {}
    for p in ("dq_", "tau_"):
        got = groups[p]
        if got and set(got) != set(names):
            raise DataError(
                f"{tab.path}: {p}<joint> columns {sorted(got)} do not match the q_ joints "
                f"{sorted(names)}"
            )
        blocks[p] = tab.cols([f"{p}{n}" for n in names]) if got else None
    return JointStream(
        t_ns=tab.t_ns,
        names=tuple(names),
        q=tab.cols([f"q_{n}" for n in names]),
        dq=blocks["dq_"],
        tau=blocks["tau_"],
    )


def _feet(tab: _Table) -> FeetStream:
    groups = _split_prefixed(tab, FEET_PREFIXES)
    # A feet file holds forces (fz_<leg>, optionally fx_, fy_) or, without them, contact flags.
    legs = groups["fz_"] or groups["contact_"]
    if not legs:
        raise DataError(f"{tab.path}: no fz_<leg> (or contact_<leg>) columns")
    for p in FEET_PREFIXES:
        if groups[p] and set(groups[p]) != set(legs):
            raise DataError(
                f"{tab.path}: {p}<leg> columns name legs {sorted(groups[p])}, "
                f"the fz_ columns {sorted(legs)}"
            )
    has_xy = bool(groups["fx_"]) or bool(groups["fy_"])
    if has_xy and not (groups["fx_"] and groups["fy_"]):
        raise DataError(f"{tab.path}: give both fx_<leg> and fy_<leg>, or only fz_<leg>")
    force = normal = None
    if has_xy:
        force = np.stack([tab.cols([f"fx_{g}", f"fy_{g}", f"fz_{g}"]) for g in legs], axis=1)
    elif groups["fz_"]:
        normal = tab.cols([f"fz_{g}" for g in legs])

    def flags(p: str) -> NDArray[np.bool_] | None:
        return tab.flags([f"{p}{g}" for g in legs]) if groups[p] else None

    return FeetStream(
        t_ns=tab.t_ns,
        legs=tuple(legs),
        force=force,
        normal_force=normal,
        contact=flags("contact_"),
        gt_contact=flags("gt_contact_"),
        gt_slip=flags("gt_slip_"),
    )


def _camera(tab: _Table) -> CameraStream:
    tab.check_known(set(POSE_COLS + TWIST_COLS + VAR_COLS), ", ".join(POSE_COLS + TWIST_COLS))
    v = tab.cols(POSE_COLS + TWIST_COLS)
    return CameraStream(
        t_ns=tab.t_ns,
        position=v[:, 0:3],
        quat=v[:, 3:7],
        lin_vel=v[:, 7:10],
        ang_vel=v[:, 10:13],
        pose_var=tab.optional_group(VAR_COLS),
    )


def _groundtruth(tab: _Table) -> GroundTruthStream:
    tab.check_known(set(POSE_COLS + VEL_COLS), ", ".join(POSE_COLS) + " and optional vx, vy, vz")
    v = tab.cols(POSE_COLS)
    return GroundTruthStream(
        t_ns=tab.t_ns, position=v[:, :3], quat=v[:, 3:], velocity=tab.optional_group(VEL_COLS)
    )


_PARSERS = {
    "imu": _imu,
    "joints": _joints,
    "feet": _feet,
    "camera": _camera,
    "groundtruth": _groundtruth,
}


def read_csv_folder(path: Path, policy: InputPolicy | None = None) -> LoadedRecording:
    """Read a CSV folder (see the module docstring).

    policy: sort, de-duplicate and drop non-finite rows as :mod:`muse_graph.sanitize` says
    (noted in ``notes``); None: any such row is an error.
    """
    path = Path(path)
    if not path.is_dir():
        raise DataError(f"CSV folder not found: {path}")
    streams: dict[str, object] = {}
    notes: list[str] = []
    for name, fname in FILES.items():
        f = path / fname
        if not f.exists():
            if name in ("imu", "joints"):
                raise DataError(f"{path}: required file {fname} is missing")
            streams[name] = None
            continue
        try:
            tab = _Table(f)
            if policy is not None:
                tab.clean(name, policy, notes)
            streams[name] = _PARSERS[name](tab)
        except RecordingError as exc:
            raise RecordingError(f"{f}: {exc}") from None
    meta_path = path / META_FILE
    if meta_path.exists():
        meta = meta_from_yaml(meta_path.read_text(), str(meta_path), path)
    else:
        meta = Meta(base_dir=path)
        notes.append(
            f"no {META_FILE} in {path}: the robot and its legs must come from the config "
            "(robot.model, robot.legs); T_b_imu is identity unless robot.T_b_imu is set"
        )
    rec = Recording(meta=meta, **streams)  # type: ignore[arg-type]
    return LoadedRecording(rec, "csv", dict(FILES), notes)
