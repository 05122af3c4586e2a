"""Pydantic models of every config section. Unknown keys are an error that names them.

Each section is added by the issue that needs it; every field carries a default and a
description, which ``configs/README.md`` and ``muse-graph run --help-config`` show.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Literal, Self, get_args

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

from muse_graph.errors import ConfigError


class _Yaml12FloatLoader(yaml.SafeLoader):
    """SafeLoader that reads ``1e-3`` as a float (YAML 1.2); PyYAML's 1.1 rules read a string.

    Booleans follow YAML 1.2 too: only true/false, so ``mode: off`` stays the string "off".
    """


_BOOL = "tag:yaml.org,2002:bool"
_Yaml12FloatLoader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != _BOOL]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Yaml12FloatLoader.add_implicit_resolver(
    _BOOL, re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF")
)
_Yaml12FloatLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def yaml_error_line(exc: yaml.YAMLError) -> str:
    """One line for a YAML parser error: where and what (the parser's own text spans 8 lines)."""
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    problem = getattr(exc, "problem", None) or getattr(exc, "context", None) or type(exc).__name__
    if mark is None:
        return str(problem)
    return f"line {mark.line + 1}, column {mark.column + 1}: {problem}"


def yaml_load(text: str) -> Any:
    """Parse YAML text, reading exponent floats such as ``1e-3`` as numbers."""
    return yaml.load(text, Loader=_Yaml12FloatLoader)


class StrictModel(BaseModel):
    """A config section: unknown keys are rejected, values are validated on assignment."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class TopicMap(StrictModel):
    """Which bag topic holds which stream. ``{leg}`` in ``feet_wrench`` is the leg name."""

    imu: str = Field("/imu", description="sensor_msgs/Imu topic")
    joint_states: str = Field("/joint_states", description="sensor_msgs/JointState topic")
    feet_wrench: str = Field(
        "/feet/{leg}/wrench",
        description="geometry_msgs/WrenchStamped topic per foot; {leg} is replaced by the leg name",
    )
    camera: str = Field("/camera/odom", description="nav_msgs/Odometry topic of the camera")
    groundtruth: str = Field(
        "/groundtruth/pose",
        description="geometry_msgs/PoseStamped (or nav_msgs/Odometry) ground-truth topic",
    )
    groundtruth_feet: str = Field(
        "/groundtruth/feet", description="muse_graph_msgs/msg/FootLabels contact and slip labels"
    )
    feet_contact: str = Field(
        "/feet/contact",
        description="muse_graph_msgs/msg/FootLabels contact flags from the robot (slip left empty)",
    )
    meta: str = Field("/muse_graph/meta", description="std_msgs/String holding meta.yaml")

    def explicit(self) -> set[str]:
        """Names of the streams whose topic the user set explicitly (so it must exist)."""
        return set(self.model_fields_set)


class SimulateConfig(StrictModel):
    """A synthetic recording made on the fly by ``muse_graph.simulate``."""

    scenario: Literal["static", "flat_trot", "stairs_crawl", "rocks_slippery_trot", "long_trot"] = (
        Field("flat_trot", description="simulated scenario")
    )
    seed: int = Field(0, description="random seed of the sensor noise and terrain")
    duration: float | None = Field(
        None, gt=0, description="length of the recording, s; default: the scenario's own length"
    )
    noise: bool = Field(True, description="false makes every sensor ideal (no noise, bias, drift)")
    realism: Literal["off", "nominal", "harsh"] = Field(
        "nominal",
        description="simulator realism (issue 16): off (the estimators' own model, ideal clocks), "
        "nominal or harsh; single effects by name under options (see simulate --help)",
    )
    options: dict[str, Any] = Field(
        default_factory=dict,
        description="further simulator options by name, e.g. {slippery_start: 1.5} "
        "(see muse_graph.simulate.option_index())",
    )
    cache: bool = Field(
        True,
        description="keep the generated recording as a CSV folder in the user cache "
        "($MUSE_GRAPH_CACHE, else ~/.cache/muse-graph) and reuse it on the next run",
    )


class DlsCsvConfig(StrictModel):
    """Column meaning of the DLS benchmark layout (``format: dls-csv``; muse_graph.io.dls_csv)."""

    joints: list[str] | None = Field(
        None, description="names of the q and dq columns' joints, in column order (required)"
    )
    legs: list[str] | None = Field(
        None,
        description="legs of the contact columns, in order; default: robot.legs, else the "
        "robot model's legs",
    )
    velocity_frame: Literal["none", "world", "base"] = Field(
        "none",
        description="frame of groundtruth.csv's velocity (undocumented upstream): world, base "
        "(rotated into world with the ground-truth attitude), or none (dropped)",
    )


class DatasetConfig(StrictModel):
    """Where the recording comes from."""

    path: Path | None = Field(
        None, description="recording: .bag file, ROS 2 bag directory, .mcap file or CSV folder"
    )
    format: Literal["auto", "ros1", "ros2", "csv", "dls-csv"] = Field(
        "auto",
        description="reader to use; auto guesses it from the path (dls-csv: a folder with "
        "sensor_data.csv, the DLS benchmark layout)",
    )
    topics: TopicMap = Field(default_factory=TopicMap, description="topic map for ROS bags")
    simulate: SimulateConfig | None = Field(
        None, description="simulate the recording instead of reading path (used when path is unset)"
    )
    max_gap_s: float = Field(
        2.0,
        gt=0,
        description="an imu or joints gap longer than this stops the run, s (shorter gaps and "
        "gaps in other streams are warnings)",
    )
    max_bad_fraction: float = Field(
        0.01,
        ge=0,
        le=1,
        description="samples holding NaN or inf are dropped while at most this fraction of a "
        "stream; more stops the run",
    )
    sort: bool = Field(
        False,
        description="sort a stream whose timestamps go backwards (false: stop naming the stream "
        "and index)",
    )
    start_s: float | None = Field(
        None,
        ge=0,
        description="keep only samples from this time on, seconds from the recording's first "
        "stamp (applied before every check, so a log can start at its rest), s",
    )
    end_s: float | None = Field(
        None,
        gt=0,
        description="keep only samples before this time, seconds from the recording's first "
        "stamp, s",
    )
    joint_names: dict[str, str] = Field(
        default_factory=dict,
        description="rename the log's joints to the URDF's, {log name: URDF name} (e.g. "
        "{FL_hip: FL_hip_joint}); joints not listed keep their names",
    )
    leg_names: dict[str, str] = Field(
        default_factory=dict,
        description="rename the log's legs (feet columns or topics, meta legs) to the robot's, "
        "{log name: robot leg}",
    )

    @model_validator(mode="after")
    def _check_crop(self) -> DatasetConfig:
        if self.start_s is not None and self.end_s is not None and self.end_s <= self.start_s:
            raise ValueError(f"end_s ({self.end_s}) must be after start_s ({self.start_s})")
        return self

    gyro_units_check: bool = Field(
        True,
        description="stop when the motion says the gyro reads deg/s, not rad/s (false: for the "
        "rare log that fools the check)",
    )
    dls: DlsCsvConfig = Field(
        default_factory=DlsCsvConfig, description="column meaning of the dls-csv layout"
    )


class RobotConfig(StrictModel):
    """The robot model. Unset keys come from the recording's meta.yaml."""

    model: str | None = Field(
        None, description="built-in model name (aliengo) or URDF path; default: meta.yaml robot"
    )
    legs: dict[str, str] | None = Field(
        None, description="leg name -> foot frame name in the URDF; default: meta.yaml legs"
    )
    T_b_imu: list[float] | str | None = Field(
        None, description="IMU in base, [x, y, z, qw, qx, qy, qz] or a URDF frame name"
    )
    T_b_c: list[float] | str | None = Field(
        None, description="camera in base, [x, y, z, qw, qx, qy, qz] or a URDF frame name"
    )
    foot_radius: Literal["auto"] | float = Field(
        "auto",
        description="radius of the foot spheres, m: the stance foot rolls, so the contact "
        "point, not the URDF foot point (the sphere's centre), stays still (leg odometry, slip "
        "test and footholds). auto: each foot frame's collision sphere in the URDF (aliengo "
        "0.0265, go1 0.02), 0 where the foot has none (flat soles, e.g. the iCub); 0 turns "
        "rolling off",
    )

    @field_validator("foot_radius")
    @classmethod
    def _radius_not_negative(cls, v: str | float) -> str | float:
        if not isinstance(v, str) and not v >= 0:
            raise ValueError(f"must be 'auto' or a radius >= 0 m, got {v}")
        return v


PeerKind = Literal["ekf", "iekf", "fixed_lag", "combined_fixed_lag"]
# The GTSAM legged peers by estimator name -> ``kind`` of muse_graph.peers.run_gtsam_legged.
PEER_KINDS: dict[str, PeerKind] = {
    "gtsam_ekf": "ekf",
    "gtsam_iekf": "iekf",
    "gtsam_fixed_lag": "fixed_lag",
    "gtsam_combined_fixed_lag": "combined_fixed_lag",
}
ESTIMATORS = (
    "camera",
    "camera_smoothed",
    "filter",
    "isam2",
    "isam2_online",
    "batch",
    "fixed_lag",
    "fixed_lag_online",
    *PEER_KINDS,
)


def _known_estimators(names: list[str], what: str) -> list[str]:
    unknown = [n for n in names if n not in ESTIMATORS]
    if unknown:
        raise ValueError(f"unknown {what} {unknown} (known: {', '.join(ESTIMATORS)})")
    if len(set(names)) != len(names):
        raise ValueError(f"{what} listed twice in {names}")
    return names


class EvaluationConfig(StrictModel):
    """How estimates are scored against the ground truth (docs/metrics.md §9, metrics.json)."""

    alignment: Literal["se3", "sim3", "posyaw", "origin", "none"] = Field(
        "se3", description="alignment of ate_trans_rmse_m / ate_rot_rmse_deg (se3 = evo_ape -a)"
    )
    max_diff: float = Field(
        0.01, gt=0, description="association: nearest stamp within this many seconds"
    )
    rpe_delta_m: float = Field(1.0, gt=0, description="RPE pair spacing in metres travelled")
    rpe_delta_s: float = Field(1.0, gt=0, description="RPE pair spacing in seconds (rpe1s_*)")
    estimators: list[str] | None = Field(
        None, description="estimators to score; default: every estimator that ran"
    )

    @field_validator("estimators")
    @classmethod
    def _check_estimators(cls, v: list[str] | None) -> list[str] | None:
        return None if v is None else _known_estimators(v, "evaluation estimator")


class BaselinesConfig(StrictModel):
    """Settings of the single-sensor baselines (``camera``, ``camera_smoothed``)."""

    camera_smoothed_window_s: float = Field(
        0.2,
        gt=0,
        description="camera_smoothed: length of the centred moving average of the camera pose "
        "(rotations by the chordal mean), s. NON-CAUSAL: each pose uses camera samples up to "
        "half the window ahead; the window shrinks symmetrically at the ends of the log",
    )


class OutputsConfig(StrictModel):
    """What a run writes besides trajectories and metrics."""

    figures: bool = Field(True, description="write figures/ (false: trajectories and metrics only)")
    formats: list[Literal["png", "pdf"]] = Field(
        ["png", "pdf"], min_length=1, description="file formats of every figure"
    )
    dpi: int = Field(200, gt=0, description="resolution of PNG figures, dots per inch")
    progress: bool = Field(True, description="show progress bars on long loops")


class ImuSensorConfig(StrictModel):
    """IMU noise as continuous-time densities (white noise and bias random walk), SI units."""

    acc_noise_density: float = Field(
        1.7e-3,
        gt=0,
        description="accelerometer white noise, m/s²/√Hz (175 µg/√Hz: Bosch Sensortec's BMI088 "
        "product figure; its datasheet BST-BMI088-DS001 gives 160 (x, y) and 190 (z) µg/√Hz at "
        "±3 g, as quoted by secondary sources); the simulator's imu.acc_noise_density is the "
        "same figure from the same source",
    )
    gyro_noise_density: float = Field(
        2.4e-4,
        gt=0,
        description="gyro white noise, rad/s/√Hz (Bosch BMI088 datasheet BST-BMI088-DS001: "
        "0.014 °/s/√Hz typical, also stated by Bosch Sensortec support); the simulator's "
        "imu.gyro_noise_density is the same figure from the same source",
    )
    acc_bias_rw: float = Field(
        1e-3,
        gt=0,
        description="accelerometer bias random walk, m/s³/√Hz (assumption: the BMI088 datasheet "
        "gives no bias random walk; a loose value for a consumer MEMS part)",
    )
    gyro_bias_rw: float = Field(
        1e-4,
        gt=0,
        description="gyro bias random walk, rad/s²/√Hz (assumption: the BMI088 datasheet gives "
        "no bias random walk; a loose value for a consumer MEMS part)",
    )


class JointSensorConfig(StrictModel):
    """Joint encoder noise (white, per joint)."""

    position_std: float = Field(
        1.1e-4,
        gt=0,
        description="joint angle noise, rad (assumption: quantisation of a 14-bit absolute "
        "encoder, 2π/2¹⁴/√12); used only when the front end finds no rest to calibrate on "
        "(frontend.calibration); the peers' contact_sigma is a model noise",
    )
    velocity_std: float = Field(
        0.1,
        gt=0,
        description="joint velocity noise, rad/s, propagated through the leg Jacobian by the "
        "front end when it finds no rest to calibrate on (frontend.calibration measures it "
        "otherwise) (assumption: no datasheet figure; that encoder differenced at 1 kHz gives "
        "0.16 rad/s before any filtering)",
    )


class FootForceSensorConfig(StrictModel):
    """Foot force sensor noise."""

    force_std: float = Field(
        10.0,
        gt=0,
        description="foot force noise per axis, N (assumption: no datasheet figure; no estimator "
        "reads it yet: contact uses the thresholds under frontend.contact)",
    )


class CameraSensorConfig(StrictModel):
    """Tracking-camera pose noise, used by the back end's camera factors."""

    position_std: float = Field(
        0.01,
        gt=0,
        description="position noise of one pose factor (between mode: per keyframe step), m "
        "(assumption: the Intel T265 datasheet gives no pose noise)",
    )
    rotation_std: float = Field(
        0.01,
        gt=0,
        description="rotation noise of one pose factor (between mode: per keyframe step), rad "
        "(assumption: the Intel T265 datasheet gives no pose noise)",
    )
    velocity_std: float = Field(
        0.05,
        gt=0,
        description="velocity noise per axis, m/s: the front end's R2 (assumption: the Intel "
        "T265 datasheet gives no velocity noise)",
    )
    latency_s: float = Field(
        0.0,
        ge=0,
        le=1.0,
        description="camera latency: a pose is stamped this long after the instant it "
        "describes, so the back end reads the camera at keyframe time + latency_s, s (a T265 "
        "reports 10-30 ms; 0: the stamps are taken as exact)",
    )


class SensorsConfig(StrictModel):
    """Sensor noise: the one place the estimators (front end, back end and GTSAM peers) take it
    from. Never read from a recording: a recording's meta noise and the camera's own variances
    are ignored (``backend.camera.use_pose_var`` opts in to the latter)."""

    imu: ImuSensorConfig = Field(default_factory=ImuSensorConfig, description="IMU noise")
    joints: JointSensorConfig = Field(
        default_factory=JointSensorConfig, description="joint encoder noise"
    )
    feet: FootForceSensorConfig = Field(
        default_factory=FootForceSensorConfig, description="foot force noise"
    )
    camera: CameraSensorConfig = Field(
        default_factory=CameraSensorConfig, description="camera pose noise"
    )


class _SensorsHolder(StrictModel):
    """A config section that reads the run's ``sensors:`` (handed over by :class:`Config`;
    standalone sections see the defaults)."""

    _sensors: SensorsConfig = PrivateAttr(default_factory=SensorsConfig)

    @property
    def sensors(self) -> SensorsConfig:
        """The run's sensor noise (``Config.sensors``)."""
        return self._sensors

    def with_sensors(self, sensors: SensorsConfig | None) -> Self:
        """This section reading ``sensors`` (None: unchanged); returns self."""
        if sensors is not None:
            self._sensors = sensors
        return self


class ContactConfig(StrictModel):
    """Stance detection per leg (docs/frontend.md §2)."""

    mode: Literal["auto", "force_norm", "normal_force", "torque", "recorded"] = Field(
        "auto",
        description="auto follows the data: force_norm with full foot forces, normal_force when "
        "only normal forces are logged, recorded when the feet stream holds contact flags only, "
        "torque when there are no foot forces but joint torques; recorded passes the robot's "
        "own contact flags through",
    )
    f_enter: float = Field(
        30.0,
        gt=0,
        description="enter stance above this force, N; used only when the rest calibration "
        "gives no per-leg thresholds (frontend.calibration.enter_fraction)",
    )
    f_leave: float = Field(
        15.0,
        ge=0,
        description="leave stance below this force, N; used only when the rest calibration "
        "gives no per-leg thresholds (frontend.calibration.leave_fraction)",
    )
    torque_dynamics: bool = Field(
        False,
        description="torque mode: subtract the leg's RNEA torque (q, dq, ddq); false: quasi-static",
    )
    max_gap_s: float = Field(
        0.1,
        gt=0,
        description="foot-force samples further apart than this (and times outside the feet "
        "stream) give no stance, hence no leg odometry, s",
    )


class LegOdometryConfig(StrictModel):
    """Base velocity from the stance legs' kinematics (docs/frontend.md §3)."""

    dq_source: Literal["auto", "recording", "finite_difference"] = Field(
        "auto",
        description="joint velocity: auto chooses per leg the source with the smaller "
        "foot-velocity noise at the calibration rest (the recording's dq, or filtered finite "
        "differences of q; dq when no rest is found, finite differences without dq); reported "
        "in settings.calibration.dq_source",
    )
    dq_cutoff_hz: float = Field(
        25.0, gt=0, description="low-pass cutoff of the finite-difference joint velocity, Hz"
    )
    gyro_std: float = Field(
        0.01,
        ge=0,
        description="angular-rate noise propagated through the ω×p term, rad/s; the rest "
        "calibration's gyro noise replaces it when a rest is found",
    )
    velocity_std_floor: float = Field(
        0.05,
        ge=0,
        description="per-leg model noise added to each leg's velocity (foot roll, impacts), m/s",
    )


class SlipConfig(StrictModel):
    """Slip detection on stance feet (docs/frontend.md §4)."""

    enabled: bool = Field(True, description="run slip detection (false: every stance leg is good)")
    v_slip: float = Field(
        0.07,
        gt=0,
        description="horizontal foot speed in world above which a stance foot slips, m/s "
        "(why 0.07: BENCHMARKS.md §D.1)",
    )
    n_debounce: int = Field(
        2,
        ge=1,
        description="fewest consecutive samples above the entry threshold (v_slip, or the chi2 "
        "gate's) before the estimate treats a leg as slipping (and debounce_s)",
    )
    debounce_s: float = Field(
        0.012,
        ge=0,
        description="the estimate treats a leg as slipping once it stays above the entry "
        "threshold this long, s (in median steps, at least n_debounce samples)",
    )
    report_s: float = Field(
        0.04,
        ge=0,
        description="a slip is reported (result slip flags, the back end's drop mode) once the "
        "leg has been above the entry threshold or slipping this long, s (at least "
        "debounce_s), from its first sample above it; shorter excursions, e.g. a real leg's "
        "touchdown and lift-off transients, only leave the average (BENCHMARKS.md, issue 18)",
    )
    v_slip_leave: float = Field(
        0.03,
        ge=0,
        description="a slipping stance foot stays flagged until its horizontal speed falls below "
        "this, m/s (capped at v_slip)",
    )
    mode: Literal["drop", "inflate"] = Field(
        "drop",
        description="drop: slipping (and merely suspect) legs leave the leg average, R1 is "
        "inflated only when no clean stance leg is left; inflate (the MUSE paper): every stance "
        "leg stays in the average and R1 is inflated whenever a stance leg slips",
    )
    slip_covariance_gain: float = Field(
        1e3,
        ge=1,
        description="R1 is multiplied by this when the leg average still holds slipping legs",
    )
    friction_cone: bool = Field(
        False, description="also flag a stance foot whose force leaves the cone |f_t| > mu f_n"
    )
    mu: float = Field(0.6, gt=0, description="friction coefficient of the friction-cone test")
    gate: Literal["chi2", "speed"] = Field(
        "chi2",
        description="chi2: the stance foot's horizontal world velocity against its own covariance "
        "(joint noise through J, the omega x p term, the predicted base-velocity covariance and "
        "gate_model_std), flagged above the chi2(2) quantile of false_alarm; speed: the fixed "
        "v_slip / v_slip_leave thresholds",
    )
    false_alarm: float = Field(
        1e-3,
        gt=0,
        lt=1,
        description="chi2 gate: per-sample probability that a non-slipping foot exceeds the "
        "entry threshold (before debouncing)",
    )
    false_alarm_leave: float = Field(
        0.1,
        gt=0,
        lt=1,
        description="chi2 gate: a slipping foot stays flagged until its statistic falls below "
        "the chi2(2) quantile of this (the hysteresis of v_slip_leave)",
    )
    gate_model_std: float = Field(
        0.02,
        ge=0,
        description="chi2 gate: isotropic kinematic model error of a stance foot's velocity "
        "(compliance, foot roll, the model's lengths), m/s",
    )
    touchdown_profile: bool = Field(
        True,
        description="chi2 gate: scale each leg's gate covariance by the median statistic per "
        "0.01 s since touchdown over the gait window after the rest (impacts, force-sensor lag; "
        "reported in settings.calibration.slip_gate_touchdown_scale); needs a rest and swing",
    )


class CalibrationConfig(StrictModel):
    """Noise, bias and contact thresholds measured on the log itself (issue 18)."""

    enabled: bool = Field(
        True,
        description="calibrate from a rest found in the first search_s seconds; false (or no "
        "rest): the configured values",
    )
    search_s: float = Field(
        5.0, ge=0, description="a rest may start up to this long after the first sample, s"
    )
    min_rest_s: float = Field(0.5, gt=0, description="shortest rest that calibrates, s")
    gait_window_s: float = Field(
        4.0, gt=0, description="span after the rest whose gait gives each leg's swing force, s"
    )
    swing_height_m: float = Field(
        0.03,
        gt=0,
        description="a leg swings when its foot rises this far above the lowest foot (beyond "
        "its clearance at rest) in 5 % of the gait window, m",
    )
    enter_fraction: float = Field(
        0.5,
        gt=0,
        lt=1,
        description="per-leg f_enter = swing + enter_fraction (stance - swing) level, any unit",
    )
    leave_fraction: float = Field(
        0.25,
        gt=0,
        lt=1,
        description="per-leg f_leave = swing + leave_fraction (stance - swing) level, any unit",
    )
    measured: dict[str, Any] | None = Field(
        None,
        description="written by a run into its results config.yaml: the values calibrated on "
        "the log (also in metrics.json settings.calibration); ignored on input",
    )


class AttitudeConfig(StrictModel):
    """Nonlinear observer (Grip et al.) cascaded with an XKF (docs/frontend.md §5–6)."""

    k_p: float = Field(10.0, gt=0, description="NLO proportional gain k_P, 1/s")
    k_i: float = Field(0.02, gt=0, description="NLO integral gain k_I (bias pole near -k_I), 1/s")
    bias_bound: float = Field(
        0.1, gt=0, description="NLO gyro-bias saturation, each axis in [-bound, bound], rad/s"
    )
    bias_gate_deg: float = Field(
        5.0,
        gt=0,
        le=90,
        description="the NLO updates its gyro bias only while its innovation is below this "
        "angle, deg (90: always), so a large initial error does not wind the bias up",
    )
    q_att: float = Field(
        1e-6,
        gt=0,
        description="XKF attitude process noise density, rad²/s: a tuning of the filter (gyro "
        "noise plus the NLO linearisation error, (1e-3 rad/s/√Hz)² by default), not the "
        "gyro's white noise sensors.imu.gyro_noise_density",
    )
    q_bias: float = Field(
        1e-5,
        ge=0,
        description="XKF gyro-bias random-walk density, rad²/s³. Not the datasheet's in-run "
        "drift (sensors.imu.gyro_bias_rw² = 1e-8): a real gyro's bias moves with the motion "
        "(1 % cross-axis sensitivity × a 0.2 rad/s turn is 2 mrad/s, swings of ±10 mrad/s "
        "between turns were seen; touchdown vibration rectifies), which 1e-5 follows within "
        "seconds; with 1e-8 the XKF tilt was up to 0.42° worse than the NLO's on nominal-realism "
        "trots (BENCHMARKS.md, issue 17)",
    )
    p0_att: float = Field(
        1e-3,
        gt=0,
        description="XKF initial attitude variance (also after a reset), rad²: about the NLO's "
        "error after its transient",
    )
    p0_bias: float = Field(
        1e-4,
        gt=0,
        description="XKF initial gyro-bias variance, rad²/s² (MEMS turn-on biases reach "
        "several mrad/s; 1e-6 left a 0.7° XKF tilt error for tens of seconds)",
    )
    r_acc: float = Field(
        0.004,
        gt=0,
        description="XKF variance of the normalized accelerometer direction, per axis (with "
        "acceleration aiding the gait accelerations are in the reference, not in this noise)",
    )
    gravity_reference: Literal["constant", "leg_observer", "kf_acceleration"] = Field(
        "leg_observer",
        description="what the NLO and XKF compare the accelerometer with. constant (the MUSE "
        "paper): f_b against (0, 0, g), gait accelerations are noise; leg_observer: a "
        "translational observer in the base frame (gyro, accelerometer, leg velocity; no "
        "attitude estimate enters) estimates gravity in the base, which replaces f_b; "
        "kf_acceleration: the world specific force a_w - g_w from the fusion KF's velocity "
        "(closes a loop through the XKF: not globally stable, kept for comparison)",
    )
    observer_bandwidth: float = Field(
        2.0,
        gt=0,
        description="leg_observer: natural frequency of its error dynamics (damping 0.7), rad/s",
    )
    aiding_timeout_s: float = Field(
        0.1,
        gt=0,
        description="kf_acceleration: fall back to quasi-static after this long without a "
        "leg or camera velocity measurement, s",
    )
    r_mag_camera: float = Field(
        1e-4,
        gt=0,
        description="XKF variance of the camera pseudo-magnetometer (camera attitude noise²), rad²",
    )
    r_mag_self: float = Field(
        16.0,
        gt=0,
        description="XKF variance of the self-referenced pseudo-magnetometer (camera off): ignore",
    )
    reset_angle_deg: float = Field(
        2.0,
        gt=0,
        le=180,
        description="reset the XKF to the NLO (state and covariance P0) when they differ by more "
        "than this angle, deg (180: never); the result's warnings count the resets",
    )
    init_window_s: float = Field(
        0.5,
        gt=0,
        description="initial roll/pitch from the accelerometer over this window, s; when the "
        "robot moves in it, the leg velocity's change removes the acceleration (and a warning "
        "says so)",
    )
    gap_gyro_std: float = Field(
        0.3,
        ge=0,
        description="angular-rate noise density where IMU samples are missing and the camera "
        "gives no rate (the gyro is interpolated across the gap), rad/s/√Hz",
    )


class FusionConfig(StrictModel):
    """Kalman filter on world position and velocity (docs/frontend.md §7)."""

    acc_noise_density: float = Field(
        0.03,
        gt=0,
        description="process noise of the input u = R f + g (accelerometer and attitude errors), "
        "m/s²/√Hz: a tuning of the filter, about 18 times the accelerometer's white noise "
        "sensors.imu.acc_noise_density, since the attitude error enters through R",
    )
    camera_velocity: bool = Field(True, description="use the camera velocity z2")
    camera_position: bool = Field(True, description="use the camera position z3")
    camera_position_std: float = Field(
        0.5,
        gt=0,
        description="camera position white noise R3, per axis, m: a tuning of the filter (the "
        "position is loosely held so leg odometry leads between camera corrections), not the "
        "camera's pose noise sensors.camera.position_std",
    )
    camera_position_drift: float = Field(
        0.01,
        ge=0,
        description="camera position drift std per metre walked horizontally since the anchor, "
        "on world x and y (assumption: VIO drifts ~1 % of the distance, the figure commonly "
        "quoted for the T265, the same as the simulator's camera_drift_fraction): a correlated "
        "error of z3 carried as a consider state (Schmidt), so samples sharing it are not "
        "averaged, m/m",
    )
    camera_climb_drift: float = Field(
        0.05,
        ge=0,
        description="camera position drift std per metre climbed or descended since the "
        "anchor, on world z (a consider state like camera_position_drift), m/m (assumption: "
        "VIO scale error on climbs, no published T265 figure; the simulator's "
        "camera_vertical_drift takes the same assumption)",
    )
    leg_drift_std: float = Field(
        0.005,
        ge=0,
        description="slowly varying relative error of the leg-odometry velocity, a fraction of "
        "the speed (link lengths, encoder offsets, the attitude's tilt offset, compliance): the "
        "velocity updates cannot reveal it, so it enters the position as a random walk of "
        "density 2 τ σ² |v|² (τ = leg_drift_time_s). Position NEES (3 dof, median of 10 dev "
        "seeds, nominal realism) without it / with 0.005: flat trot 7.0 / 3.1, stairs 7.3 / "
        "6.3 (first-pose aligned 39 / 3.7, 7.8 / 4.4; BENCHMARKS.md issue 17); 0: white "
        "leg-velocity errors (the paper)",
    )
    leg_drift_time_s: float = Field(
        5.0,
        gt=0,
        description="correlation time of leg_drift_std's error, s: the error is fixed in the "
        "base, so it turns in the world with the heading (a flat trot turns every ~10 s)",
    )
    tilt_offset_std: float = Field(
        0.01,
        ge=0,
        description="std of the tilt offset of the attitude per base axis (roll, pitch), rad: "
        "the accelerometer's cross-axis sensitivity (~1 %, Bosch BMI088 datasheet) and the IMU's "
        "mounting error (~0.5°) tilt the gravity the attitude filters level on, which no "
        "attitude filter observes; it turns the leg velocity (a forward speed into a vertical "
        "one). The KF's gain does not model it, its reported covariance does (P + D, "
        "docs/frontend.md §7.6); 0: not modelled",
    )
    yaw_drift_density: float = Field(
        0.006,
        ge=0,
        description="random walk of the heading error while the yaw is gyro-only (camera off "
        "or stale), rad/√s: the gyro's scale, cross-axis and bias errors left after the rest "
        "calibration. It turns the leg velocity about world z, and enters the reported "
        "covariance like tilt_offset_std. 0.006: first-pose position NEES of dev-seed flat "
        "trots, camera off, nominal realism, 2.2 at 30 s (seeds 0-9) and 1.7 at 20 s (seeds "
        "0-4); 0.01: 1.4, 1.3; 0: 8.7, 5.4 (heading error at 30 s: median 2.0°, up to 7.7°; "
        "BENCHMARKS.md issue 17); 0: not modelled",
    )
    p0_position: float = Field(1e-6, gt=0, description="initial position variance, m²")
    p0_velocity: float = Field(0.01, gt=0, description="initial velocity variance, m²/s²")
    gap_acc_std: float = Field(
        1.0,
        gt=0,
        description="where IMU samples are missing (frontend.imu_gap_s) the prediction uses "
        "zero acceleration with this noise density instead, m/s²/√Hz",
    )


class FrontendConfig(_SensorsHolder):
    """The MUSE filter front end (docs/frontend.md)."""

    camera: bool = Field(
        True,
        description="use the tracking camera (pseudo-magnetometer, velocity, position); "
        "false: proprioceptive only, yaw is gyro-only",
    )
    camera_timeout_s: float = Field(
        0.05,
        gt=0,
        description="a camera sample older than this no longer feeds the pseudo-magnetometer, s",
    )
    camera_gap_warn_s: float = Field(
        0.5, gt=0, description="camera gaps longer than this are reported as dropouts, s"
    )
    imu_gap_s: float = Field(
        0.02,
        gt=0,
        description="an IMU interval longer than this is a gap: the filter steps on the joint "
        "stamps inside it (legs, camera rates) with inflated process noise "
        "(fusion.gap_acc_std, attitude.gap_gyro_std), s",
    )
    contact: ContactConfig = Field(default_factory=ContactConfig, description="stance detection")
    leg_odometry: LegOdometryConfig = Field(
        default_factory=LegOdometryConfig, description="leg odometry"
    )
    slip: SlipConfig = Field(default_factory=SlipConfig, description="slip detection")
    calibration: CalibrationConfig = Field(
        default_factory=CalibrationConfig, description="calibration on the log's rest"
    )
    attitude: AttitudeConfig = Field(
        default_factory=AttitudeConfig, description="attitude observer and XKF"
    )
    fusion: FusionConfig = Field(
        default_factory=FusionConfig, description="position/velocity Kalman filter"
    )


class BackendImuConfig(StrictModel):
    """Preintegration settings (the IMU noise densities are ``sensors.imu``)."""

    integration_sigma: float = Field(
        3e-4,
        gt=0,
        description="preintegration position-integration noise, m/s/√Hz: a position random walk "
        "(much smaller values make long IMU-only stretches numerically indeterminate; why 3e-4: "
        "BENCHMARKS.md §D.2)",
    )
    gap_s: float = Field(
        0.2,
        gt=0,
        description="an IMU interval longer than this is a gap bridged by weak priors (so is a "
        "shorter one followed by a burst of late-stamped samples); shorter intervals with "
        "samples missing are integrated on interpolated samples with their measured "
        "interpolation error (simulated stalls: 0.05 -> 0.2 s took isam2 from 22.7 to 5.5 mm, "
        "BENCHMARKS.md issue 19)",
    )
    motion_noise: bool = Field(
        False,
        description="IMU white noise per keyframe interval measured on the log (second "
        "differences within 0.5 s, floored at the calibrated or sensors.imu density, "
        "muse_graph.backend.motion_noise): touchdown vibration makes a trotting IMU read ~4x "
        "its rest noise. On, flat_trot 10 s nominal dev seeds 0-4: isam2 better on 4 of 5 "
        "(median 8.65 -> 8.74 mm), fixed_lag on 4 of 5 (median 12.2 -> 10.3 mm); the real iCub "
        "log reads 2x its rest density and isam2 goes 4.01 -> 4.19 mm, batch 3.95 -> 4.36: off "
        "by default (BENCHMARKS.md issue 19)",
    )
    missing_acc_std: float = Field(
        1.0,
        gt=0,
        description="extra accelerometer noise density over an interval with IMU samples "
        "missing (shorter than gap_s), used only when the log has no gap-free stretch as long "
        "to measure the interpolation error on, m/s²/√Hz",
    )
    missing_gyro_std: float = Field(
        0.3,
        gt=0,
        description="the same for the gyro, rad/s/√Hz",
    )


class BackendPriorConfig(StrictModel):
    """Priors on the first keyframe's pose, velocity and bias (all three are needed)."""

    source: Literal["frontend", "groundtruth", "gravity"] = Field(
        "frontend",
        description="prior mean: the front end's first state, the ground truth (synthetic "
        "evaluation), or rest at the origin levelled by gravity",
    )
    rot_sigma: float = Field(0.01, gt=0, description="attitude prior sigma, rad")
    pos_sigma: float = Field(0.01, gt=0, description="position prior sigma, m")
    vel_sigma: float = Field(0.05, gt=0, description="velocity prior sigma, m/s")
    acc_bias_sigma: float = Field(0.1, gt=0, description="accelerometer bias prior sigma, m/s²")
    gyro_bias_sigma: float = Field(
        0.01,
        gt=0,
        description="gyro bias prior sigma, rad/s. Legs + IMU barely observe the z bias on a "
        "steady trot (it trades against a lateral acc bias), so this prior is what holds it "
        "without the camera (why 0.01: BENCHMARKS.md §D.3)",
    )
    gyro_bias_from_rest: bool = Field(
        True,
        description="when the front end calibrated on a rest (frontend.calibration), the gyro "
        "bias prior is the mean gyro reading there, with sigma rest_sigma_floor ⊕ σ_g/√T (else "
        "the prior source's bias and gyro_bias_sigma, with a warning); this is what pins the "
        "heading's z bias. The smoother looks for no rest of its own",
    )
    rest_sigma_floor: float = Field(
        5e-4,
        gt=0,
        description="smallest sigma of the gyro bias from rest (a standing robot sways), rad/s",
    )


class BackendFootholdConfig(StrictModel):
    """Foothold factors (``backend.leg.model: foothold | both``)."""

    joint_std: float = Field(
        0.005,
        gt=0,
        description="joint-position noise through the foot Jacobian (σ_q² J Jᵀ), rad: a model "
        "term (leg flex, kinematic errors), not the encoder noise (sensors.joints.position_std, "
        "or the front end's calibrated settings.calibration.joint_position_std_rad, both far "
        "smaller)",
    )
    roll_sigma: float = Field(
        0.005,
        ge=0,
        description="isotropic sigma of the contact point rolling on a rounded foot, m (about "
        "foot radius × the shank's angle change in a stance)",
    )
    min_sigma: float = Field(
        0.003, ge=0, description="isotropic floor (link-length and offset errors), m"
    )
    walk_sigma: float = Field(
        0.0,
        ge=0,
        description="random walk of the foothold between consecutive keyframes of one stance "
        "(micro-slip, rolling), m/√s; 0: one foothold variable per stance (real iCub, "
        "foothold only: isam2 ATE 5.0 mm with 0, 8.2 mm with 0.002)",
    )


class BackendLegConfig(StrictModel):
    """Leg-velocity factors from the front end's stance-leg base velocity."""

    enabled: bool = Field(True, description="add one leg-velocity factor per keyframe")
    window_s: float | None = Field(
        None,
        gt=0,
        description="width of the averaging window centred on each keyframe, s; null: the "
        "keyframe's own cell (midpoint to midpoint), so every leg sample is used exactly once "
        "(0.02 s when the samples cannot be transported)",
    )
    transport: bool = Field(
        True,
        description="move each leg sample to the keyframe time with the IMU and the front end's "
        "attitude before averaging (needs the front end's result)",
    )
    r1: Literal["scatter", "frontend"] = Field(
        "scatter",
        description="per-sample leg covariance: scatter rescales the front end's R1 by the 3x3 "
        "factor found in the spread of the transported samples within the keyframe cells (fixes "
        "its level and axes, e.g. the front end's per-leg floor, keeps its shape and slip "
        "inflation; needs transport); frontend uses R1 as given",
    )
    min_sigma: float = Field(
        5e-4,
        ge=0,
        description="isotropic sigma added to the averaged R1, m/s: the IMU transport's own error "
        "(accelerometer noise over half a cell, gravity through the attitude error)",
    )
    slip: Literal["inflated", "drop"] = Field(
        "inflated",
        description="inflated: use the front end's slip-inflated R1; drop: leave slipping "
        "samples out of the average",
    )
    kernel: Literal["none", "huber", "cauchy"] = Field(
        "cauchy",
        description="robust kernel; cauchy discounts slips the front end missed "
        "(BENCHMARKS.md §D.4)",
    )
    kernel_param: float = Field(
        3.0,
        gt=0,
        description="robust kernel width, sigmas of the whole 3-D error (its squared norm "
        "averages 3 for an inlier; why 3: BENCHMARKS.md §D.5)",
    )
    correlation_time_s: float = Field(
        0.0,
        ge=0,
        description="correlation time of the leg-velocity errors within a keyframe, s: each "
        "average's covariance grows by (1 + ρ)/(1 − ρ), ρ = exp(−dt/τ) (an effective sample "
        "count, at most all samples worth one); 0: white samples",
    )
    bias: Literal["off", "with_camera", "on"] = Field(
        "with_camera",
        description="leg-velocity bias (VILENS-style): a base-frame velocity offset L(k), one "
        "Vector3 per keyframe, that every leg-velocity factor adds to the predicted base "
        "velocity; it carries the legs' error that lasts longer than a keyframe (link lengths, "
        "encoder offsets: a speed-proportional error). with_camera: only when the graph has "
        "camera factors, the one sensor that observes it (without one it only frees the "
        "velocity: real iCub ATE 3.9 -> 31 mm); on; off",
    )
    bias_sigma: tuple[float, float, float] = Field(
        (5e-3, 5e-3, 0.0),
        description="prior sigma of the leg-velocity bias per base axis (x forward, y left, z "
        "up), m/s; 0: no bias on that axis (held at zero). 5 mm/s is about 1 % of a 0.5 m/s "
        "trot (0.75 % link-length and 0.35° encoder errors); none on z, where a bias trades "
        "against pitch and frees the tilt the legs hold (docs/backend.md §6.7)",
    )
    bias_walk_sigma: tuple[float, float, float] = Field(
        (1e-3, 1e-3, 0.0),
        description="random walk of the leg-velocity bias between keyframes per base axis, "
        "m/s/√s (the bias follows speed changes over seconds)",
    )
    model: Literal["velocity", "foothold", "both"] = Field(
        "velocity",
        description="leg factors: velocity (one base-velocity factor per keyframe), foothold "
        "(each stance phase a world foothold tied to the pose by the FK foot position at each "
        "keyframe; velocity factors when the track has no foot positions), or both; velocity "
        "on 10 dev seeds with the rolling-foot term: both within 0.2 mm of it, foothold 7-30 mm "
        "worse on flat and rocks (BENCHMARKS.md, rolling feet)",
    )
    foothold: BackendFootholdConfig = Field(
        default_factory=BackendFootholdConfig, description="foothold factors"
    )


class BackendCameraConfig(StrictModel):
    """Camera pose factors through T_b_c."""

    mode: Literal["between", "anchor", "absolute", "off"] = Field(
        "anchor",
        description="anchor (default: each pose against an odometry frame that drifts slowly, "
        "the T265's error structure: white pose noise that does not accumulate plus drift), "
        "between keyframes (each step an independent error, so the white pose noise "
        "accumulates as a random walk: loose), absolute (anchored), or off",
    )
    use_pose_var: bool = Field(
        False,
        description="absolute and anchor modes: use the camera stream's own pose variances "
        "when present, for a camera whose reported covariance you trust (else "
        "sensors.camera is the white noise of one pose; a simulated recording's variances are "
        "the simulator's exact noise)",
    )
    anchor_period_s: float = Field(
        1.0, gt=0, description="anchor mode: one anchor variable per this many seconds, s"
    )
    drift_rot_sigma: float = Field(
        3e-4,
        gt=0,
        description="anchor mode: random walk of the odometry frame's yaw (about world z), "
        "rad/√s (a VIO drifting 1°/min turns 2.9e-4 rad in one 1-s anchor link; the walk "
        "under-states drift over minutes, where the legs and gyro hold yaw)",
    )
    drift_tilt_sigma: float = Field(
        1e-4,
        gt=0,
        description="anchor mode: random walk of the odometry frame's roll and pitch, rad/√s "
        "(assumption: a VIO sees gravity, so its frame does not tilt; 1e-4·√60 s = 0.05° in a "
        "minute)",
    )
    drift_pos_sigma: float = Field(
        2e-3,
        gt=0,
        description="anchor mode: random walk of the odometry frame's position per axis while "
        "not moving, m/√s (assumption: a standing T265 drifts by millimetres)",
    )
    drift_pos_fraction: float = Field(
        0.01,
        ge=0,
        description="anchor mode: position drift of the odometry frame per metre the camera "
        "moves between two anchors, per axis, m/m (T265 drift ~1 % of the distance)",
    )
    drift_climb_fraction: float = Field(
        0.05,
        ge=0,
        description="anchor mode: extra vertical drift per metre climbed or descended between "
        "two anchors, m/m (assumption, as frontend.fusion.camera_climb_drift)",
    )
    max_gap_s: float = Field(
        0.2, gt=0, description="no camera factor where camera samples are further apart, s"
    )
    kernel: Literal["none", "huber", "cauchy"] = Field("none", description="robust kernel")
    kernel_param: float = Field(1.345, gt=0, description="robust kernel width, sigmas")


class BackendIsam2Config(StrictModel):
    """iSAM2 settings (also used by the fixed lag, except the factorization: its own key)."""

    relinearize_threshold: float = Field(
        1e-3,
        gt=0,
        description="relinearize variables whose delta exceeds this (larger values leave the "
        "final estimate short of the batch optimum; why 1e-3: BENCHMARKS.md §D.6)",
    )
    relinearize_threshold_position: float | None = Field(
        0.05,
        gt=0,
        description="iSAM2 only: relinearize a pose only when its position moved more than "
        "this, m (rotations, velocities, biases keep relinearize_threshold): gyro-only yaw "
        "shifts every old position a little, which otherwise re-linearizes the whole chain "
        "and makes the per-keyframe cost grow with the run; null: one threshold for all",
    )
    relinearize_skip: int = Field(
        10, ge=1, description="check relinearization every N updates (1: every update, slower)"
    )
    wildfire_threshold: float = Field(
        0.01,
        gt=0,
        description="back-substitution stops where the update changes less than this (the "
        "relinearize threshold's units); the final estimate always uses a full one",
    )
    final_iterations: int = Field(
        10, ge=0, description="extra iSAM2 passes after the last keyframe (final estimate only)"
    )
    factorization: Literal["cholesky", "qr"] = Field(
        "cholesky", description="linear solver: cholesky (fast) or qr (robust when ill-conditioned)"
    )


class BackendConfig(_SensorsHolder):
    """GTSAM back end (docs/backend.md): keyframes, factors and smoothers."""

    keyframe_period: float = Field(0.1, gt=0, description="keyframe spacing on IMU samples, s")
    keyframe_min_spacing: float = Field(
        0.3,
        gt=0,
        le=1,
        description="no two keyframes closer than this fraction of keyframe_period (an IMU "
        "factor over a fraction of a millisecond next to a gap bridge is numerically "
        "indeterminant); IMU gaps separated by a shorter burst are bridged as one",
    )
    keyframes_at_contact: bool = Field(
        False, description="also place keyframes at contact changes (touch-down / lift-off)"
    )
    initial_values: Literal["frontend", "imu"] = Field(
        "frontend", description="linearization points: the front end's states, or pim.predict"
    )
    fixed_lag_s: float = Field(2.0, gt=0, description="fixed-lag smoother window, s")
    fixed_lag_factorization: Literal["cholesky", "qr"] = Field(
        "qr",
        description="linear solver of the fixed-lag smoother: qr, because the unobservable "
        "absolute position and yaw grow weaker against the stiff IMU chain until Cholesky fails "
        "on long logs; cholesky is faster (BENCHMARKS.md §D.7)",
    )
    fixed_lag_relinearize_skip: int = Field(
        1,
        ge=1,
        description="the fixed-lag smoother checks relinearization every N updates: 1, because "
        "a keyframe leaving the window is marginalized at its current linearization point, and "
        "with iSAM2's skip of 10 stale points let the weak absolute yaw and position wander "
        "(BENCHMARKS.md §D.8)",
    )
    fixed_lag_relinearize_threshold_pose: float | None = Field(
        0.1,
        gt=0,
        description="the fixed-lag smoother relinearizes a pose (and a camera anchor or "
        "foothold) only when a component of its delta exceeds this, rad or m; velocities and "
        "biases keep isam2.relinearize_threshold (null: that for all). A marginal keeps the "
        "Jacobians of the point its keyframe left the window at; relinearizing the rotations "
        "it ties (at 1e-3, nearly every update) makes the window's information inconsistent, "
        "and tilt and acc bias walk off together (flat_trot 10 s nominal, dev seeds 0-4: "
        "fixed_lag attitude 6.0-15.9 deg -> 0.4-6.5; BENCHMARKS.md issue 19)",
    )
    batch_max_iterations: int = Field(100, ge=1, description="Levenberg-Marquardt iterations")
    covariances: bool = Field(True, description="compute keyframe marginal covariances")
    recover: bool = Field(
        True, description="on an indeterminant system add weak priors and retry, with a warning"
    )
    imu: BackendImuConfig = Field(
        default_factory=BackendImuConfig, description="IMU preintegration"
    )
    prior: BackendPriorConfig = Field(
        default_factory=BackendPriorConfig, description="first-keyframe priors"
    )
    leg: BackendLegConfig = Field(default_factory=BackendLegConfig, description="leg factors")
    camera: BackendCameraConfig = Field(
        default_factory=BackendCameraConfig, description="camera factors"
    )
    isam2: BackendIsam2Config = Field(
        default_factory=BackendIsam2Config, description="iSAM2 settings"
    )
    used: dict[str, Any] | None = Field(
        None,
        description="written by a run into its results config.yaml: the IMU noise (calibrated "
        "on the log's rest, or sensors.imu) and gyro-bias prior the smoother used (also in "
        "metrics.json settings.smoother); ignored on input",
    )


class FilterPeerSettings(StrictModel):
    """A GTSAM filter peer's (EKF, IEKF) settings, frozen from its issue-15 sweep.

    The sweep is ``configs/sweeps/peers_<kind>.yaml`` on dev seeds 10-12, its table and rule
    ``benchmarks/figures/peers_sweep.md``; GTSAM's ``LeggedEstimatorExample`` values are
    contact sigma (0.03, 0.03, 0.02) m, foothold random walk 1e-4 m/√s and IMU scale 1.
    """

    contact_sigma: tuple[float, float, float] = Field(
        (0.03, 0.03, 0.02),
        description="foot-position measurement noise x, y, z, m (tuned; GTSAM's example: "
        "0.03, 0.03, 0.02)",
    )
    foothold_process_sigma: float = Field(
        1e-4,
        gt=0,
        description="random walk of a stance foot in world, m/√s (tuned for the filters; the "
        "smoothers keep GTSAM's example 1e-4)",
    )
    imu_noise_scale: float = Field(
        1.0,
        gt=0,
        description="factor on every sensors.imu density and bias random walk, for this peer "
        "only (our estimators keep sensors.imu), before the noise floors (acc 1e-3 m/s²/√Hz, gyro "
        "1e-4 rad/s/√Hz, so factors below ~0.6 reach the floors); tuned, GTSAM's example: 1",
    )
    contact_period_s: float = Field(
        0.0,
        ge=0,
        description="longest gap between contact events, s (0: every IMU sample, as the filters "
        "are run); events are also sent at every stance change",
    )


class GraphPeerSettings(FilterPeerSettings):
    """A GTSAM fixed-lag smoother peer's settings, frozen from its issue-15 sweep.

    Like :class:`FilterPeerSettings`, plus the Huber kernel; GTSAM's example: no Huber kernel,
    contact events every 0.1 s (its example data's rate). A smoother adds a state per event.
    """

    contact_period_s: float = Field(
        0.1,
        ge=0,
        description="longest gap between contact events, s (0: every IMU sample); events are "
        "also sent at every stance change; each event adds a state to the window (tuned; GTSAM's "
        "example data: 0.1)",
    )
    robust_contact: bool = Field(
        False,
        description="Huber kernel (peers.huber_k) on the contact factors (tuned; GTSAM's "
        "example: off)",
    )


def _frozen_filter(sigma: float, walk: float, imu: float) -> FilterPeerSettings:
    return FilterPeerSettings(
        contact_sigma=(sigma, sigma, sigma), foothold_process_sigma=walk, imu_noise_scale=imu
    )


def _frozen_graph(sigma: float, imu: float, robust: bool, period: float) -> GraphPeerSettings:
    return GraphPeerSettings(
        contact_sigma=(sigma, sigma, sigma),
        imu_noise_scale=imu,
        robust_contact=robust,
        contact_period_s=period,
    )


# The frozen issue-15 sweep choices (rule and tables: benchmarks/figures/peers_sweep.md).
TUNED_EKF = _frozen_filter(sigma=0.03, walk=1e-3, imu=3.0)
TUNED_IEKF = _frozen_filter(sigma=0.03, walk=1e-3, imu=3.0)
TUNED_FIXED_LAG = _frozen_graph(sigma=0.01, imu=3.0, robust=False, period=0.1)
TUNED_COMBINED_FIXED_LAG = _frozen_graph(sigma=0.005, imu=1.0, robust=False, period=0.1)


class PeersConfig(_SensorsHolder):
    """The GTSAM 4.3 legged peers (``gtsam_ekf``, ``gtsam_iekf``, ``gtsam_fixed_lag``,
    ``gtsam_combined_fixed_lag``), run on the MUSE filter's contact flags (and its slip flags
    when ``frontend.slip.enabled``).

    The keys below are shared by every peer; each peer's tuned values (contact noise, foothold
    random walk, IMU noise factor, contact period, Huber kernel) are its own section, whose
    defaults are frozen from the issue-15 peer sweep. The IMU noise is ``sensors.imu`` times the
    peer's ``imu_noise_scale``; values below a small floor are raised to it so the filters keep
    a non-singular process noise.
    """

    gtsam_ekf: FilterPeerSettings = Field(
        default_factory=lambda: TUNED_EKF.model_copy(deep=True),
        description="gtsam_ekf's tuned settings",
    )
    gtsam_iekf: FilterPeerSettings = Field(
        default_factory=lambda: TUNED_IEKF.model_copy(deep=True),
        description="gtsam_iekf's tuned settings",
    )
    gtsam_fixed_lag: GraphPeerSettings = Field(
        default_factory=lambda: TUNED_FIXED_LAG.model_copy(deep=True),
        description="gtsam_fixed_lag's tuned settings",
    )
    gtsam_combined_fixed_lag: GraphPeerSettings = Field(
        default_factory=lambda: TUNED_COMBINED_FIXED_LAG.model_copy(deep=True),
        description="gtsam_combined_fixed_lag's tuned settings",
    )
    rest_bias_s: float = Field(
        1.0,
        ge=0,
        description="estimate a constant IMU bias from this initial standstill, s (0: off; "
        "skipped with a warning when the robot moves). The peers never estimate bias otherwise",
    )
    lag_s: float = Field(1.0, gt=0, description="fixed-lag smoothers: window length, s")
    init_from_groundtruth: bool = Field(
        False,
        description="start from the first ground-truth pose and velocity (a labelled extra, "
        "not a fair start); false: from the log, like ours (gravity levelling at rest, zero "
        "yaw, position and velocity)",
    )
    integration_sigma: float = Field(
        1e-3, gt=0, description="preintegration position noise, m/√s (GTSAM example value)"
    )
    foothold_init_sigma: float = Field(
        0.5, gt=0, description="prior sigma of a new foothold, m (example)"
    )
    terrain_height: float | None = Field(
        None, description="if set, a height prior on every stance foot at this world z, m"
    )
    height_prior_sigma: float = Field(0.02, gt=0, description="sigma of that height prior, m")
    huber_k: float = Field(
        2.0, gt=0, description="Huber threshold of the smoothers' robust_contact, in sigmas"
    )
    init_sigma_rot: float = Field(1e-3, gt=0, description="initial attitude sigma, rad")
    init_sigma_pos: float = Field(1e-3, gt=0, description="initial position sigma, m")
    init_sigma_vel: float = Field(1e-2, gt=0, description="initial velocity sigma, m/s")
    f_enter: float = Field(30.0, gt=0, description="default contact: enter stance above, N")
    f_leave: float = Field(15.0, ge=0, description="default contact: leave stance below, N")
    rolling_feet: bool = Field(
        True,
        description="feed the peers the rolling foot sphere's contact point (the front end's "
        "offsets, docs/frontend.md §3.5) when the foot radius > 0; false: the FK sphere centre, "
        "as GTSAM's example does",
    )

    def tuned(self, kind: str) -> FilterPeerSettings:
        """The tuned section of the peer ``kind`` (ekf, iekf, fixed_lag, combined_fixed_lag)."""
        section: FilterPeerSettings = getattr(self, f"gtsam_{kind}")
        return section


class Config(StrictModel):
    """A whole experiment config."""

    dataset: DatasetConfig = Field(default_factory=DatasetConfig, description="input data")
    robot: RobotConfig = Field(default_factory=RobotConfig, description="robot model")
    estimators: list[str] = Field(
        ["camera", "filter", "isam2"],
        description=f"estimators to run, any of: {', '.join(ESTIMATORS)}",
    )
    evaluation: EvaluationConfig = Field(
        default_factory=EvaluationConfig, description="metrics settings"
    )
    outputs: OutputsConfig = Field(default_factory=OutputsConfig, description="results folder")
    baselines: BaselinesConfig = Field(
        default_factory=BaselinesConfig, description="single-sensor baselines"
    )
    frontend: FrontendConfig = Field(
        default_factory=FrontendConfig, description="MUSE filter front end"
    )
    backend: BackendConfig = Field(
        default_factory=BackendConfig, description="GTSAM smoother back end"
    )
    peers: PeersConfig = Field(default_factory=PeersConfig, description="GTSAM legged peers")
    sensors: SensorsConfig = Field(
        default_factory=SensorsConfig,
        description="sensor noise, read by the front end, the back end and the peers",
    )

    @model_validator(mode="after")
    def _share_sensors(self) -> Config:
        # One SensorsConfig object for every section, so a change to cfg.sensors reaches all.
        for section in (self.frontend, self.backend, self.peers):
            section._sensors = self.sensors
        return self

    @field_validator("estimators")
    @classmethod
    def _check_run_estimators(cls, v: list[str]) -> list[str]:
        return _known_estimators(v, "estimator")


_IMU_KEYS = ("acc_noise_density", "gyro_noise_density", "acc_bias_rw", "gyro_bias_rw")
# Keys that moved (old dotted key -> where the value lives now, or what replaced it): an old
# config gets one line naming the new place instead of a bare "unknown key".
MOVED_KEYS: dict[str, str] = {
    **{f"backend.imu.{k}": f"sensors.imu.{k}" for k in _IMU_KEYS},
    "backend.camera.pos_sigma": "sensors.camera.position_std",
    "backend.camera.rot_sigma": "sensors.camera.rotation_std",
    "frontend.leg_odometry.joint_velocity_std": "sensors.joints.velocity_std",
    "frontend.fusion.camera_velocity_std": "sensors.camera.velocity_std",
    **{f"peers.{k}": f"sensors.imu.{k}" for k in _IMU_KEYS},
    "backend.prior.rest_min_s": "frontend.calibration.min_rest_s (the smoother takes the "
    "front end's calibrated rest)",
    "backend.prior.rest_gyro_max": "frontend.calibration (the smoother takes the front end's "
    "calibrated rest)",
    "backend.prior.rest_acc_tol": "frontend.calibration (the smoother takes the front end's "
    "calibrated rest)",
}


def _format_validation_error(err: ValidationError, model: type[BaseModel]) -> str:
    e = err.errors()[0]
    loc = ".".join(str(p) for p in e["loc"])
    if e["type"] == "extra_forbidden" and loc in MOVED_KEYS:
        return f"config key '{loc}' has moved: use {MOVED_KEYS[loc]}"
    if e["type"] == "extra_forbidden":
        parent: type[BaseModel] | None = model
        for part in e["loc"][:-1]:
            fld = parent.model_fields.get(str(part)) if parent is not None else None
            ann = fld.annotation if fld is not None else None
            # An optional section (``X | None``) names its model among the union's members.
            members = (ann, *get_args(ann))
            models = [a for a in members if isinstance(a, type) and issubclass(a, BaseModel)]
            parent = models[0] if models else None
        allowed = ", ".join(parent.model_fields) if parent is not None else "?"
        return f"unknown config key '{loc}' (allowed here: {allowed})"
    return f"bad config value at '{loc}': {e['msg']}"


def parse_override(item: str) -> tuple[list[str], Any]:
    """Split ``key.path=value`` into the key path and the YAML-parsed scalar value."""
    if "=" not in item:
        raise ConfigError(f"--set expects key.path=value, got {item!r}")
    key, raw = item.split("=", 1)
    parts = [p for p in key.strip().split(".") if p]
    if not parts:
        raise ConfigError(f"--set has an empty key in {item!r}")
    try:
        value = yaml_load(raw) if raw.strip() else None
    except yaml.YAMLError as exc:
        raise ConfigError(f"--set {key}: value {raw!r} is not valid YAML ({exc})") from None
    return parts, value


def set_dotted(doc: dict[str, Any], key: str, value: Any) -> dict[str, Any]:
    """Set ``doc[a][b][c] = value`` for ``key`` "a.b.c", creating missing sections; returns
    ``doc`` (e.g. ``set_dotted({}, "frontend.slip.mode", "inflate")``)."""
    node = doc
    *parents, leaf = key.split(".")
    for p in parents:
        node = node.setdefault(p, {})
    node[leaf] = value
    return doc


def apply_overrides(data: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Apply ``--set key.path=value`` overrides to a raw config dict (returns a new dict)."""
    import copy

    out = copy.deepcopy(data)
    for item in overrides:
        parts, value = parse_override(item)
        node = out
        for p in parts[:-1]:
            nxt = node.get(p)
            if nxt is None:
                nxt = node[p] = {}
            if not isinstance(nxt, dict):
                raise ConfigError(f"--set {'.'.join(parts)}: '{p}' is not a section")
            node = nxt
        node[parts[-1]] = value
    return out


def config_from_dict(data: dict[str, Any] | None) -> Config:
    """Validate a raw dict into a :class:`Config`, raising :class:`ConfigError` on bad keys."""
    try:
        return Config.model_validate(data or {})
    except ValidationError as err:
        raise ConfigError(_format_validation_error(err, Config)) from None


def load_config(path: Path | None, overrides: list[str] | None = None) -> Config:
    """Read a YAML config (or the defaults when path is None) and apply overrides."""
    data: dict[str, Any] = {}
    if path is not None:
        try:
            loaded = yaml_load(Path(path).read_text())
        except FileNotFoundError:
            raise ConfigError(f"config file not found: {path}") from None
        except yaml.YAMLError as exc:
            raise ConfigError(f"config {path} is not valid YAML: {yaml_error_line(exc)}") from None
        if loaded is not None and not isinstance(loaded, dict):
            raise ConfigError(f"config {path} must be a mapping at the top level")
        data = loaded or {}
    return config_from_dict(apply_overrides(data, overrides or []))
