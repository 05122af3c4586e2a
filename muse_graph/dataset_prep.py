"""A recording as the config says to use it: cropped in time, joints and legs renamed.

Applied right after loading and before every check (sanitising, rest detection), so a log can
be cut to start at its rest and a Unitree SDK log (``FL_hip``...) can be matched to a URDF
(``FL_hip_joint``...) without rewriting the data. Stamps stay absolute (no time shift).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from muse_graph.config import DatasetConfig
from muse_graph.errors import ConfigError
from muse_graph.recording import Recording

_NS = 1_000_000_000


def crop(rec: Recording, start_s: float | None, end_s: float | None) -> tuple[Recording, str]:
    """Every stream restricted to [first stamp + start_s, first stamp + end_s), s; returns the
    cropped recording and a note. Raises ConfigError when the window holds no IMU data."""
    t0 = rec.t0_ns
    lo = None if start_s is None else t0 + round(start_s * _NS)
    hi = None if end_s is None else t0 + round(end_s * _NS)
    span = (rec.t1_ns - t0) / _NS
    out = rec.slice(lo, hi)
    if len(out.imu) < 2 or len(out.joints) < 2:
        raise ConfigError(
            f"dataset.start_s/end_s keep no data: the window {start_s or 0.0:g} s to "
            f"{'the end' if end_s is None else f'{end_s:g} s'} is outside the recording's "
            f"{span:.3f} s"
        )
    note = (
        f"cropped to {start_s or 0.0:g} s .. {'end' if end_s is None else f'{end_s:g} s'} "
        f"of {span:.3f} s (dataset.start_s/end_s): {out.duration_s:.3f} s of IMU kept"
    )
    return out, note


def _renamed(
    names: tuple[str, ...], mapping: Mapping[str, str], what: str, key: str
) -> tuple[str, ...]:
    unknown = sorted(set(mapping) - set(names))
    if unknown:
        raise ConfigError(
            f"{key} names {what} {unknown} that the recording lacks; it has {list(names)}"
        )
    new = tuple(mapping.get(n, n) for n in names)
    if len(set(new)) != len(new):
        raise ConfigError(f"{key} maps two {what} to one name: {list(new)}")
    return new


def rename(
    rec: Recording, joint_names: Mapping[str, str], leg_names: Mapping[str, str]
) -> tuple[Recording, list[str]]:
    """The recording with joints renamed by ``joint_names`` and legs (feet stream and meta
    legs) by ``leg_names``, both {log name: new name}; returns it and notes."""
    notes: list[str] = []
    changes: dict[str, object] = {}
    if joint_names:
        names = _renamed(rec.joints.names, joint_names, "joints", "dataset.joint_names")
        changes["joints"] = dataclasses.replace(rec.joints, names=names)
        notes.append(f"{len(joint_names)} joints renamed by dataset.joint_names")
    if leg_names:
        feet, meta = rec.feet, rec.meta
        log_legs = feet.legs if feet is not None else tuple(meta.legs)
        new = _renamed(log_legs, leg_names, "legs", "dataset.leg_names")
        if feet is not None:
            changes["feet"] = dataclasses.replace(feet, legs=new)
        if meta.legs:
            legs = {leg_names.get(k, k): v for k, v in meta.legs.items()}
            changes["meta"] = dataclasses.replace(meta, legs=legs)
        notes.append(f"legs renamed by dataset.leg_names: {', '.join(new)}")
    return (rec.replace(**changes) if changes else rec), notes


def prepare(rec: Recording, dataset: DatasetConfig) -> tuple[Recording, list[str]]:
    """Apply the dataset section's crop and renames to ``rec``; returns it and notes."""
    notes: list[str] = []
    if dataset.start_s is not None or dataset.end_s is not None:
        rec, note = crop(rec, dataset.start_s, dataset.end_s)
        notes.append(note)
    rec, more = rename(rec, dataset.joint_names, dataset.leg_names)
    return rec, notes + more
