"""Run every check on one recording (the order of the doctor's table)."""

from __future__ import annotations

from pathlib import Path

from muse_graph.config import Config
from muse_graph.doctor.context import DoctorInput
from muse_graph.doctor.forces import force_checks, force_signal, stance_masks
from muse_graph.doctor.gyro import gyro_check
from muse_graph.doctor.imu import gravity_check, rest_checks
from muse_graph.doctor.joints import joint_checks
from muse_graph.doctor.legodom import leg_odometry_check, slip_gate_check
from muse_graph.doctor.report import Report
from muse_graph.doctor.streams import stream_checks
from muse_graph.errors import MuseGraphError
from muse_graph.recording import Recording


def prepare(cfg: Config, data: Path | None = None, config_dir: Path | None = None) -> DoctorInput:
    """Load the recording the config (or ``data``) names, and its robot when that resolves."""
    from muse_graph.run.experiment import load_input

    notes: list[str] = []
    rec = load_input(cfg, data, config_dir, notes)
    return with_robot(rec, cfg, notes)


def with_robot(rec: Recording, cfg: Config, notes: list[str] | None = None) -> DoctorInput:
    """A DoctorInput for ``rec``: the robot resolved as a run resolves it (or its error)."""
    from muse_graph.run.runner import resolve_robot

    try:
        robot, rec = resolve_robot(cfg, rec)
    except MuseGraphError as exc:
        return DoctorInput(rec, cfg, None, str(exc), list(notes or []))
    return DoctorInput(rec, cfg, robot, None, list(notes or []))


def examine(di: DoctorInput, plots: Path | None = None) -> Report:
    """Every check on ``di``; figures into ``plots`` when given."""
    report = Report()
    stream_checks(di, report)
    rest_checks(di, report)
    if not joint_checks(di, report):
        gyro_check(di, None, report)
        return report
    try:
        gravity_check(di, report)
        levels = force_checks(di, report)
        stance = stance_masks(di, levels)
        gyro_check(di, stance, report)
        leg_odometry_check(di, stance, report)
        slip_gate_check(di, stance, report)
    except MuseGraphError as exc:
        report.add("legs", "fail", str(exc))
        return report
    if plots is not None and levels:
        from muse_graph.doctor.figures import force_histograms

        sig = force_signal(di)
        assert sig is not None
        unit = "counts" if report.status_of("foot forces") == "warn" else "N"
        report.figures += force_histograms(plots, sig[1], levels, di.cfg.frontend.contact, unit)
    return report
