"""``muse-graph doctor`` (issue 20 item 7): the simulated scenarios and the real iCub log pass;
a wrong T_b_imu, a flipped joint, a deg/s gyro, an accelerometer in g and forces in counts are
each reported by the check that should see them."""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from muse_graph.config import Config, config_from_dict
from muse_graph.doctor import Report, examine, with_robot
from muse_graph.geometry import matrix_to_pose7
from muse_graph.io import load_recording, save_recording
from muse_graph.recording import Recording
from tests.faults.helpers import run_cli

SCENARIOS = ["static", "flat_trot", "stairs_crawl", "rocks_slippery_trot", "long_trot"]
MOVING = SCENARIOS[1:]
ROOT = Path(__file__).resolve().parents[2]
ICUB = ROOT / "data" / "icub_com_sinusoid"


def _row(rep: Report, name: str) -> tuple[str, str]:
    c = next((c for c in rep.checks if c.name == name), None)
    assert c is not None, f"no row {name!r} in {[c.name for c in rep.checks]}"
    return c.status, c.detail


def _doctor(rec: Recording, cfg: Config | None = None) -> Report:
    return examine(with_robot(rec, cfg or Config()))


@pytest.fixture(scope="module")
def trot(sim: Callable[..., Any]) -> Recording:
    # realism off (issue 16): the tests inject gaps and duplicate stamps and count them, which
    # needs a clock without nominal realism's own gaps, drops and bursts
    return sim("flat_trot", duration=12.0, realism="model")


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_simulated_scenarios_pass(sim: Callable[..., Any], scenario: str) -> None:
    # realism off (issue 16): under nominal realism the true T_b_imu is ~0.5° off the meta's and
    # the legs' kinematics are mismatched, so the gravity angle is ~1.0° (static), above the
    # 1° bound this test holds the exact model to; the doctor's own fail threshold is 5°.
    rep = _doctor(sim(scenario, duration=12.0, realism="model"))
    failed = [(c.name, c.detail) for c in rep.checks if c.status == "fail"]
    assert not failed, f"{scenario}: {failed}"
    status, detail = _row(rep, "gravity vs T_b_imu")
    angle = float(detail.split("°")[0])
    # The simulated robot stands level on flat ground with its true extrinsic.
    assert status == "pass" and angle < 1.0, f"{scenario}: {detail}"
    status, detail = _row(rep, "foot forces")
    assert status == "pass" and "newtons" in detail, f"{scenario}: {detail}"
    if scenario in MOVING:
        status, detail = _row(rep, "leg odometry")
        assert status == "pass", f"{scenario}: {detail}"
        slopes = [float(s) for s in re.findall(r"slope (-?[\d.]+)", detail)]
        assert len(slopes) == 4 and all(0.67 < s < 1.5 for s in slopes), detail


def test_a_wrong_t_b_imu_fails_the_gravity_check(trot: Recording) -> None:
    T = np.asarray(trot.meta.T_b_imu).copy()
    a = math.radians(10.0)  # the mounting error injected
    Rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    T[:3, :3] = Rx @ T[:3, :3]
    cfg = config_from_dict({"robot": {"T_b_imu": [float(x) for x in matrix_to_pose7(T)]}})
    rep = _doctor(trot, cfg)
    status, detail = _row(rep, "gravity vs T_b_imu")
    assert status == "fail" and rep.failed, detail
    angle = float(detail.split("°")[0])
    assert abs(angle - 10.0) < 1.0, f"measured {angle}° for a 10° error"


def test_a_flipped_knee_fails_limits_and_that_legs_odometry(trot: Recording) -> None:
    j = trot.joints
    assert j.dq is not None
    k = j.names.index("FL_calf_joint")
    q, dq = j.q.copy(), j.dq.copy()
    q[:, k] *= -1.0
    dq[:, k] *= -1.0
    rep = _doctor(trot.replace(joints=dataclasses.replace(j, q=q, dq=dq)))
    assert rep.failed
    status, detail = _row(rep, "joint limits")
    assert status == "fail" and "FL_calf_joint" in detail and "sign looks flipped" in detail
    status, detail = _row(rep, "leg odometry")
    assert status == "fail", detail
    fl = re.search(r"FL corr (-?[\d.]+) slope (-?[\d.]+)", detail)
    assert fl is not None and float(fl.group(1)) < 0.2, f"FL should disagree: {detail}"
    others = re.findall(r"(?:FR|RL|RR) corr ([\d.]+) slope ([\d.]+) \(\d+ windows\)", detail)
    assert len(others) == 3, f"the other legs still agree: {detail}"


def test_units_of_the_imu(trot: Recording) -> None:
    deg = trot.replace(imu=dataclasses.replace(trot.imu, gyro=trot.imu.gyro * 180 / math.pi))
    status, detail = _row(_doctor(deg), "gyro units")
    assert status == "fail" and "pi/180" in detail, detail
    in_g = trot.replace(imu=dataclasses.replace(trot.imu, acc=trot.imu.acc / 9.81))
    status, detail = _row(_doctor(in_g), "accelerometer units")
    assert status == "fail" and "multiply the accelerometer by 9.81" in detail, detail


def test_forces_in_counts_are_named_and_thresholds_scale(trot: Recording) -> None:
    scale, offset = 7.5, 20.0  # counts per newton and a sensor offset, as on a Go1
    feet = trot.feet
    assert feet is not None and feet.force is not None
    fz = feet.force[..., 2]
    newtons = dataclasses.replace(feet, force=None, normal_force=fz)
    counts = dataclasses.replace(feet, force=None, normal_force=fz * scale + offset)
    rep_n = _doctor(trot.replace(feet=newtons))
    rep_c = _doctor(trot.replace(feet=counts))
    status, detail = _row(rep_c, "foot forces")
    assert status == "warn" and "raw counts, not newtons" in detail, detail
    _, det_n = _row(rep_n, "contact thresholds")
    _, det_c = _row(rep_c, "contact thresholds")
    enter_n = [float(x) for x in re.findall(r"(?:FL|FR|RL|RR) ([\d.]+)/", det_n)]
    enter_c = [float(x) for x in re.findall(r"(?:FL|FR|RL|RR) ([\d.]+)/", det_c)]
    assert len(enter_n) == len(enter_c) == 4
    # Levels are percentiles and Otsu's split, which commute with the sensor's affine map, so
    # the thresholds map exactly (up to the 4 significant digits printed).
    for n, c in zip(enter_n, enter_c, strict=True):
        assert c == pytest.approx(scale * n + offset, rel=2e-3), (det_n, det_c)


def test_the_slip_gate_false_alarm_rate_at_rest(trot: Recording) -> None:
    # The speed gate at 5 mm/s flags a still foot's noise; the doctor replays it and suggests
    # a v_slip above the rest's foot speed.
    speed = {"gate": "speed", "v_slip": 0.005, "v_slip_leave": 0.003}
    rep = _doctor(trot, config_from_dict({"frontend": {"slip": speed}}))
    status, detail = _row(rep, "slip gate at rest")
    assert status in ("warn", "fail") and "speed gate" in detail, detail
    assert rep.suggest["frontend.slip.v_slip"] > 0.005, rep.suggest
    # The default chi2 gate: the front end's own flags, at a false-alarm rate of 1e-3 before
    # debouncing, stay under 1 % of the rest's stance samples.
    status, detail = _row(_doctor(trot), "slip gate at rest")
    assert status == "pass" and "chi2 gate" in detail and "FL 0.0 %" in detail, detail
    # A chi2 gate with no model error, a 30 % false-alarm rate and no debounce flags the rest's
    # noise.
    loose = {"false_alarm": 0.3, "false_alarm_leave": 0.5, "gate_model_std": 0.0}
    loose |= {"n_debounce": 1, "debounce_s": 0.0, "report_s": 0.0}
    rep = _doctor(trot, config_from_dict({"frontend": {"slip": loose}}))
    status, detail = _row(rep, "slip gate at rest")
    assert status in ("warn", "fail"), f"a 30 % false-alarm gate passed at rest: {detail}"
    assert "frontend.slip.v_slip" not in rep.suggest, "v_slip is unused by the chi2 gate"


def test_a_gap_and_near_duplicate_stamps_are_warned(trot: Recording) -> None:
    imu = trot.imu
    t = imu.t_ns.copy()
    t[1001] = t[1000] + 100_000  # 0.1 ms after its predecessor: a near-duplicate stamp
    keep = np.ones(t.size, dtype=bool)
    keep[2000:2100] = False  # 0.4 s missing
    bad = dataclasses.replace(imu, t_ns=t)._take(np.flatnonzero(keep))
    status, detail = _row(_doctor(trot.replace(imu=bad)), "stream imu")
    assert status == "warn", detail
    assert "1 gap(s)" in detail and "longest step 404.0 ms" in detail, detail
    assert "1 near-duplicate" in detail, detail


def _cli(args: list[str], capsys: Any) -> tuple[int, str, str]:
    r = run_cli(args, capsys)
    return r.code, r.out, r.err


def test_cli_exit_codes_table_and_figures(trot: Recording, tmp_path: Path, capsys: Any) -> None:
    good = tmp_path / "good"
    save_recording(trot, good, "csv")
    code, out, err = _cli(["doctor", str(good), "--plots", str(tmp_path / "p")], capsys)
    assert code == 0, out + err
    assert "gravity vs T_b_imu" in out and "leg odometry" in out
    assert "m/s²" in out, "units survive rich's markup"
    assert (tmp_path / "p" / "forces.png").stat().st_size > 1000
    j = trot.joints
    assert j.dq is not None
    k = j.names.index("RR_calf_joint")
    q, dq = j.q.copy(), j.dq.copy()
    q[:, k] *= -1.0
    dq[:, k] *= -1.0
    bad = tmp_path / "bad"
    save_recording(trot.replace(joints=dataclasses.replace(j, q=q, dq=dq)), bad, "csv")
    code, out, err = _cli(["doctor", str(bad)], capsys)
    assert code == 2 and "fail" in out and "Traceback" not in err, out + err


@pytest.mark.skipif(not ICUB.is_dir(), reason="data/icub_com_sinusoid is not in this checkout")
def test_the_real_icub_log_passes(capsys: Any) -> None:
    rep = _doctor(load_recording(ICUB))
    failed = [(c.name, c.detail) for c in rep.checks if c.status == "fail"]
    assert not failed, failed
    status, detail = _row(rep, "gravity vs T_b_imu")
    assert status == "pass", detail
    status, detail = _row(rep, "foot forces")
    assert status == "pass" and "newtons" in detail, detail
    code, _, err = _cli(["doctor", str(ICUB)], capsys)
    assert code == 0, err


def test_the_legs_see_the_gyros_yaw_turn(trot: Recording) -> None:
    """Two standing feet are fixed in the world: their vector turns by minus the base's yaw,
    so the legs' turn over the gyro's is 1 in rad/s and pi/180 in deg/s."""
    from muse_graph.doctor.forces import force_checks, stance_masks
    from muse_graph.doctor.gyro import leg_turns

    for factor, want in ((1.0, 1.0), (180 / math.pi, math.pi / 180)):
        rec = trot.replace(imu=dataclasses.replace(trot.imu, gyro=trot.imu.gyro * factor))
        di = with_robot(rec, Config())
        stance = stance_masks(di, force_checks(di, Report()))
        assert stance is not None
        got = leg_turns(di, stance)
        assert got is not None and got.usable, got
        assert got.corr > 0.9 and got.ratio == pytest.approx(want, rel=0.1), got


def test_a_log_that_starts_moving_before_its_rest_gets_a_crop(trot: Recording) -> None:
    # Shift the first 0.6 s of the gyro by a turning rate: the rest now starts at 0.6 s.
    g = trot.imu.gyro.copy()
    n = int(np.searchsorted(trot.imu.t_ns, trot.imu.t_ns[0] + 600_000_000))
    g[:n, 2] += 0.5
    rep = _doctor(trot.replace(imu=dataclasses.replace(trot.imu, gyro=g)))
    status, detail = _row(rep, "rest")
    assert status == "warn" and "dataset.start_s" in detail, detail
    # The rest detector averages over 0.1-s windows: its start is good to half a window.
    assert rep.suggest["dataset.start_s"] == pytest.approx(0.6, abs=0.05), rep.suggest
    assert "frontend.slip.v_slip" not in rep.suggest, "the turn before the rest is not in it"
