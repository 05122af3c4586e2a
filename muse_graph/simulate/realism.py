"""Realism effects of the simulator (issue 16): levels ``off | nominal | harsh`` and one key each.

Every key defaults to None, which takes the value of the chosen level; setting a key (``--set
clock_jitter=1e-4``) overrides that effect alone. ``off`` is every effect at zero (today's
recordings, bit for bit), ``nominal`` the values below, ``harsh`` about 3x nominal. The resolved
values go into meta ``simulation: realism:``, which no estimator reads.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any, Literal

from pydantic import Field

from muse_graph.config import StrictModel

DEG = math.pi / 180.0
Level = Literal["off", "nominal", "harsh"]
DqSource = Literal["ideal", "driver", "missing"]

# key -> (nominal, harsh, description with source). "off" is 0 / False / "ideal" for every key.
EFFECTS: dict[str, tuple[Any, Any, str]] = {
    # 1. model mismatch
    "link_length_error": (
        0.0075,
        0.0225,
        "std of the relative error of every leg link length (hip offset, thigh, calf), per leg; "
        "issue 16 range 0.5-1 %, the order found by leg kinematic calibration "
        "(Yang, Choset, Manchester, 'Online kinematic calibration for legged robots', RA-L 2022)",
    ),
    "encoder_offset": (
        0.35 * DEG,
        1.05 * DEG,
        "std of the constant zero offset of every joint encoder, rad (0.35 deg; 0.2-0.5 deg: "
        "the zeroing error of a jig calibration, Yang et al. RA-L 2022)",
    ),
    "mass_error": (
        0.05,
        0.15,
        "std of the relative error of the total mass behind the foot forces (payload, cables, "
        "battery; Unitree's Aliengo spec lists 21 kg without payload)",
    ),
    "com_offset": (
        0.01,
        0.03,
        "std of the horizontal CoM offset per axis, m, shifting the load between feet "
        "(cm-level CoM errors, Yang et al. RA-L 2022)",
    ),
    # 2. feet
    "foot_radius": (
        0.0265,
        0.0265,
        "radius of the foot sphere, m: the URDF foot point (the sphere's centre) rolls by "
        "r * rotation during stance (Aliengo URDF collision sphere 0.0265 m; harsh keeps it)",
    ),
    "stance_micro_slip": (
        1e-3,
        3e-3,
        "std of the horizontal creep of every stance foot, m per stance, slower than the 0.01 m/s "
        "slip label (mm-level stance slip reported by Bloesch et al., 'State estimation for "
        "legged robots', RSS 2012)",
    ),
    "soil_compliance": (
        1e-3,
        3e-3,
        "sink of a foot into the ground under its full load share, m (rubber foot pad and "
        "compacted soil, mm-level; Bloesch et al. RSS 2012)",
    ),
    "stick_slip_episodes": (
        2.0,
        6.0,
        "mean number of extra stick-slip episodes of random direction and speed in a stance "
        "that slips (soap, mud: stick-slip friction, e.g. Jenelten et al., 'Perceptive "
        "locomotion in rough terrain', RA-L 2019, slippery ground experiments)",
    ),
    "slip_vertical_fraction": (
        0.1,
        0.3,
        "vertical (sinking) part of a stick-slip episode, relative to its horizontal distance",
    ),
    "rare_slip_probability": (
        0.005,
        0.015,
        "chance that a stance on ordinary ground has one short slip (20-60 ms, 0.05-0.3 m/s)",
    ),
    # 3. clocks
    "clock_jitter": (
        50e-6,
        150e-6,
        "std of the stamping jitter of every sample (IMU, joints/feet, camera clocks), s; ROS "
        "driver stamps on a loaded Linux host jitter by tens of us (>= 30 us, issue 16)",
    ),
    "clock_offset": (
        3e-3,
        9e-3,
        "std of the constant offset of the IMU and the camera clocks from the joint clock, s "
        "(a few ms; Furgale, Rehder, Siegwart, 'Unified temporal and spatial calibration', "
        "IROS 2013, estimate offsets of this order)",
    ),
    "camera_latency": (
        0.02,
        0.06,
        "camera stamping latency: a pose is stamped this long after the instant it describes, "
        "s (T265 pose latency 10-30 ms; Intel RealSense T265 datasheet and issue 16)",
    ),
    "clock_drop_probability": (
        0.002,
        0.006,
        "chance that a sample is dropped, per sample and stream",
    ),
    "clock_duplicate_probability": (
        0.002,
        0.006,
        "chance that a sample is delivered twice (same values, a new stamp 0.1-0.5 ms later)",
    ),
    "clock_gap_rate": (
        0.1,
        0.3,
        "driver stalls per second and stream; each loses 20-100 ms of samples (as real "
        "drivers do; the real iCub log of issue 16 has 15-100 ms gaps)",
    ),
    "clock_burst_rate": (
        0.05,
        0.15,
        "stale bursts per second and stream: ~6 samples within 1.5 ms repeating the last value, "
        "85 % of them right after a gap (the iCub pattern: 54 bursts in 20 s, set 2.7)",
    ),
    # 4. IMU
    "imu_scale_error": (
        0.01,
        0.03,
        "std of the scale-factor error per accelerometer and gyro axis (BMI088 datasheet: "
        "sensitivity tolerance ~1 %)",
    ),
    "imu_misalignment": (
        0.01,
        0.03,
        "std of the axis misalignment (cross-axis sensitivity) per off-diagonal term, rad "
        "(BMI088 datasheet: cross-axis sensitivity ~1 %)",
    ),
    "acc_turn_on_bias": (
        0.05,
        0.15,
        "norm of a constant accelerometer turn-on bias (random direction), m/s², even with "
        "--noise off (BMI088 datasheet: zero-g offset of tens of mg)",
    ),
    "gyro_turn_on_bias": (
        0.003,
        0.009,
        "norm of a constant gyro turn-on bias (random direction), rad/s, even with --noise off "
        "(BMI088 datasheet: zero-rate offset up to ~1 deg/s)",
    ),
    "touchdown_vibration": (
        3.0,
        9.0,
        "peak accelerometer vibration at each touchdown, m/s² (a 30-60 Hz ring decaying in "
        "20 ms; the gyro rings at 0.05 rad/s per m/s²), as trunk IMUs of trotting quadrupeds "
        "show (Bloesch et al. RSS 2012)",
    ),
    # 5. encoders and forces
    "dq_source": (
        "ideal",
        "driver",
        "joint velocity: ideal (the exact derivative), driver (finite difference of q "
        "quantized to encoder_resolution, low-passed at dq_cutoff: the Unitree SDK's) or "
        "missing (no dq in the recording)",
    ),
    "encoder_resolution": (
        2.0 * math.pi / 32768 / 9.1,
        2.0 * math.pi / 32768 / 9.1,
        "encoder quantum at the joint for dq_source=driver, rad (15-bit rotor encoder, 9.1:1 "
        "gear: Unitree A1/Aliengo motors)",
    ),
    "dq_cutoff": (
        50.0,
        50.0,
        "cut-off of the driver's first-order dq low-pass, Hz (a lag of ~3 ms)",
    ),
    "force_bias": (
        5.0,
        15.0,
        "std of the constant bias per foot and axis of the foot force, N (Unitree foot "
        "sensors drift by several N between calibrations)",
    ),
    "force_scale_error": (
        0.1,
        0.3,
        "std of the relative scale error of each foot's force sensor (uncalibrated Unitree "
        "foot pressure sensors)",
    ),
    "swing_ringing": (
        10.0,
        30.0,
        "peak force ringing after lift-off, N (a 25 Hz ring decaying in 40 ms: the swinging "
        "foot's inertia on the sensor)",
    ),
    "force_raw_counts": (
        False,
        True,
        "report foot forces as raw sensor counts (an unknown 2-8 counts per N plus an offset) "
        "instead of newtons",
    ),
    # 6. camera
    "camera_correlated_position": (
        3e-3,
        9e-3,
        "std of the correlated (Gauss-Markov, camera_noise_time) position error per axis, m "
        "(T265 pose error is slowly varying, not white: Agarwal et al. 2020, T265 evaluation)",
    ),
    "camera_correlated_rotation": (
        0.2 * DEG,
        0.6 * DEG,
        "std of the correlated attitude error per axis, rad",
    ),
    "camera_noise_time": (
        0.5,
        0.5,
        "correlation time of the camera's correlated pose error, s",
    ),
    "camera_lin_vel_noise": (
        0.02,
        0.06,
        "white noise of the camera's linear velocity per axis, m/s (T265 twist noise)",
    ),
    "camera_ang_vel_noise": (
        0.01,
        0.03,
        "white noise of the camera's angular velocity per axis, rad/s",
    ),
    "camera_scale_drift": (
        0.01,
        0.03,
        "scale error of the camera's odometry, growing to this fraction over a minute (~1 %, "
        "T265 visual-inertial scale drift)",
    ),
    "camera_jump_rate": (
        1.0 / 60.0,
        3.0 / 60.0,
        "relocalisation jumps per second (a step of 2-5 cm and 0.5 deg in the reported pose)",
    ),
    "camera_loss_turn_rate": (
        0.8,
        0.4,
        "yaw rate above which the camera loses tracking for 0.2-0.5 s, rad/s (0: never; T265 "
        "tracking loss on fast turns; harsh: a third of the margin above the scenario turns)",
    ),
    # 7. extrinsics
    "extrinsic_rotation_error": (
        0.5 * DEG,
        1.5 * DEG,
        "rotation (random axis) between the true T_b_imu / T_b_c and the ones in meta, rad "
        "(0.5 deg: CAD-based extrinsics; Furgale et al. IROS 2013 calibration accuracy)",
    ),
    "extrinsic_translation_error": (
        3e-3,
        9e-3,
        "translation (random direction) between the true T_b_imu / T_b_c and meta's, m",
    ),
}


# parameters of an effect rather than effects: "off" keeps their nominal value
PARAMETERS = ("encoder_resolution", "dq_cutoff", "camera_noise_time")


def _off(nominal: Any, key: str = "") -> Any:
    if key in PARAMETERS:
        return nominal
    if isinstance(nominal, bool):
        return False
    if isinstance(nominal, str):
        return "ideal"
    return 0.0


def _fmt(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v).lower()


def _f(key: str) -> Any:
    """The pydantic field of one effect key: None (the level's value), description with values."""
    nom, harsh, desc = EFFECTS[key]
    text = f"{desc}; nominal {_fmt(nom)}, harsh {_fmt(harsh)}, off {_fmt(_off(nom, key))}"
    if isinstance(nom, bool | str):
        return Field(None, description=text)
    return Field(None, ge=0, description=text)


class RealismConfig(StrictModel):
    """Realism level and per-effect overrides (None: the level's value; see EFFECTS)."""

    realism: Level = Field(
        "nominal",
        description="realism level: off (today's ideal model, bit for bit), nominal (every "
        "effect at its nominal value) or harsh (about 3x nominal, plus driver dq and raw force "
        "counts); each effect key overrides its own value",
    )
    link_length_error: float | None = _f("link_length_error")
    encoder_offset: float | None = _f("encoder_offset")
    mass_error: float | None = _f("mass_error")
    com_offset: float | None = _f("com_offset")
    foot_radius: float | None = _f("foot_radius")
    stance_micro_slip: float | None = _f("stance_micro_slip")
    soil_compliance: float | None = _f("soil_compliance")
    stick_slip_episodes: float | None = _f("stick_slip_episodes")
    slip_vertical_fraction: float | None = _f("slip_vertical_fraction")
    rare_slip_probability: float | None = _f("rare_slip_probability")
    clock_jitter: float | None = _f("clock_jitter")
    clock_offset: float | None = _f("clock_offset")
    camera_latency: float | None = _f("camera_latency")
    clock_drop_probability: float | None = _f("clock_drop_probability")
    clock_duplicate_probability: float | None = _f("clock_duplicate_probability")
    clock_gap_rate: float | None = _f("clock_gap_rate")
    clock_burst_rate: float | None = _f("clock_burst_rate")
    imu_scale_error: float | None = _f("imu_scale_error")
    imu_misalignment: float | None = _f("imu_misalignment")
    acc_turn_on_bias: float | None = _f("acc_turn_on_bias")
    gyro_turn_on_bias: float | None = _f("gyro_turn_on_bias")
    touchdown_vibration: float | None = _f("touchdown_vibration")
    dq_source: DqSource | None = _f("dq_source")
    encoder_resolution: float | None = _f("encoder_resolution")
    dq_cutoff: float | None = _f("dq_cutoff")
    force_bias: float | None = _f("force_bias")
    force_scale_error: float | None = _f("force_scale_error")
    swing_ringing: float | None = _f("swing_ringing")
    force_raw_counts: bool | None = _f("force_raw_counts")
    camera_correlated_position: float | None = _f("camera_correlated_position")
    camera_correlated_rotation: float | None = _f("camera_correlated_rotation")
    camera_noise_time: float | None = _f("camera_noise_time")
    camera_lin_vel_noise: float | None = _f("camera_lin_vel_noise")
    camera_ang_vel_noise: float | None = _f("camera_ang_vel_noise")
    camera_scale_drift: float | None = _f("camera_scale_drift")
    camera_jump_rate: float | None = _f("camera_jump_rate")
    camera_loss_turn_rate: float | None = _f("camera_loss_turn_rate")
    extrinsic_rotation_error: float | None = _f("extrinsic_rotation_error")
    extrinsic_translation_error: float | None = _f("extrinsic_translation_error")


def resolve(cfg: RealismConfig) -> SimpleNamespace:
    """The value of every effect (attribute per key) for this level and overrides."""
    out: dict[str, Any] = {}
    for key, (nom, harsh, _) in EFFECTS.items():
        v = getattr(cfg, key, None)
        if v is None:
            v = {"off": _off(nom, key), "nominal": nom, "harsh": harsh}[cfg.realism]
        out[key] = v
    return SimpleNamespace(**out)


def is_off(r: SimpleNamespace) -> bool:
    """True when every effect is at its off value (the recording is today's)."""
    return all(getattr(r, k) == _off(nom, k) for k, (nom, _, _) in EFFECTS.items())


def meta_dict(cfg: RealismConfig, r: SimpleNamespace) -> dict[str, Any]:
    """YAML-friendly record of the level and the resolved value of every effect."""
    vals = {k: (v if isinstance(v, bool | str) else float(v)) for k, v in vars(r).items()}
    return {"level": cfg.realism, **vals}


def nominal_value(key: str) -> Any:
    """The nominal value of one effect key."""
    return EFFECTS[key][0]


__all__ = ["EFFECTS", "RealismConfig", "is_off", "meta_dict", "nominal_value", "resolve"]
