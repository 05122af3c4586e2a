"""The three smoothers behind one interface: iSAM2, batch Levenberg-Marquardt, fixed lag.

Each takes a :class:`~muse_graph.backend.problem.Problem` and returns SmootherResults. An
indeterminant linear system (GTSAM raises RuntimeError "... (Symbol: b0)") is reported with the
keyframe time and keys; with ``recover`` weak priors are added on that keyframe's variables and
the solve is retried (one loop for all three, :func:`with_recovery`), which is sound because the
priors are far weaker than any measurement and only remove the unobservable directions;
otherwise a SmootherError stops the run.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from typing import Any, TypeVar

import gtsam
import numpy as np
from gtsam.symbol_shorthand import B, V, X
from numpy.typing import NDArray

from muse_graph.backend.errors import SmootherError
from muse_graph.backend.problem import Problem, Step, predict_state
from muse_graph.backend.result import (
    KeyframeStates,
    SmootherResult,
    make_result,
    states_from_values,
)
from muse_graph.backend.state import copy_state, estimated_state, insert_state
from muse_graph.config import BackendConfig

F64 = NDArray[np.float64]
T = TypeVar("T")

_SYMBOL = re.compile(r"\(Symbol: ([a-zA-Z])(\d+)\)")
MAX_RECOVERIES = 5
YAW_THRESHOLD_FACTOR = 10.0
ACC_BIAS_THRESHOLD = 0.05  # m/s²


def indeterminant_key(err: Exception) -> int | None:
    """The GTSAM key named in an indeterminant-system error message, or None."""
    m = _SYMBOL.search(str(err))
    if not m:
        return None
    return int(gtsam.Symbol(m.group(1), int(m.group(2))).key())


def weak_priors(k: int, values: gtsam.Values) -> gtsam.NonlinearFactorGraph:
    """Priors on X(k), V(k), B(k) at their current values: 0.1 rad / 1 m, 1 m/s, 0.5 m/s² and
    0.05 rad/s, far weaker than IMU, leg or camera factors yet stiff enough for Cholesky."""
    g = gtsam.NonlinearFactorGraph()
    if values.exists(X(k)):
        sig = np.array([0.1] * 3 + [1.0] * 3)
        g.push_back(
            gtsam.PriorFactorPose3(
                X(k), values.atPose3(X(k)), gtsam.noiseModel.Diagonal.Sigmas(sig)
            )
        )
    if values.exists(V(k)):
        g.push_back(
            gtsam.PriorFactorVector(
                V(k), values.atVector(V(k)), gtsam.noiseModel.Isotropic.Sigma(3, 1.0)
            )
        )
    if values.exists(B(k)):
        sig = np.array([0.5] * 3 + [0.05] * 3)
        g.push_back(
            gtsam.PriorFactorConstantBias(
                B(k), values.atConstantBias(B(k)), gtsam.noiseModel.Diagonal.Sigmas(sig)
            )
        )
    return g


def _failure(problem: Problem, err: Exception, where: str) -> tuple[int | None, str]:
    key = indeterminant_key(err)
    if key is None:
        return None, f"{where}: GTSAM failed: {str(err).strip().splitlines()[0]}"
    k = int(gtsam.Symbol(key).index())
    sym = gtsam.Symbol(key).string()
    if chr(gtsam.Symbol(key).chr()) == "f":
        return None, f"{where}: indeterminant system near foothold {sym}"
    if chr(gtsam.Symbol(key).chr()) == "o":
        return k, f"{where}: indeterminant system near {problem.describe_key(key)}"
    head = f"{where}: indeterminant system near {sym} ({problem.describe_keyframe(k)})"
    if problem.has_imu_factor(k):
        # The IMU factor constrains all 15 dof: the system is ill-conditioned, not unobserved.
        return k, f"{head}: numerically ill-conditioned (stiff IMU factor next to weak ones)"
    return k, f"{head}: keys x{k}, v{k}, b{k} are not constrained by the measurements"


def hold_linearization_point(
    smoother: gtsam.ISAM2 | gtsam.IncrementalFixedLagSmoother,
) -> gtsam.Values:
    """The Python wrapper of ``smoother``'s own linearization point; keep it alive as long as the
    smoother runs.

    A Python ``CustomFactor`` receives the Values it is linearized at through pybind11, which
    copies a C++ object unless a Python wrapper of that very object already exists.
    ``getLinearizationPoint`` returns a reference to the smoother's internal Values, so while
    this wrapper lives every leg-factor evaluation reads the n variables in place instead of
    copying them: O(1) instead of O(n) per evaluation, which made iSAM2 O(n²) per run (60-s
    rocks: 4.0 s -> 1.4 s of update CPU with relinearize skip 10, 21 s -> 5 s with skip 1).
    """
    return smoother.getLinearizationPoint()


def _isam2_params(cfg: BackendConfig, fixed_lag: bool = False) -> gtsam.ISAM2Params:
    """iSAM2 parameters; the fixed-lag smoother's have its own factorization, relinearize
    skip and threshold, and keep GTSAM's default wildfire threshold (1e-3), since its states
    are read as they leave the window."""
    p = gtsam.ISAM2Params()
    p.setRelinearizeThreshold(cfg.isam2.relinearize_threshold)
    pos = cfg.isam2.relinearize_threshold_position
    if pos is not None and not fixed_lag:
        p.setRelinearizeThreshold(_threshold_map(cfg.isam2.relinearize_threshold, pos))
    p.relinearizeSkip = cfg.isam2.relinearize_skip
    if fixed_lag:
        p.relinearizeSkip = cfg.fixed_lag_relinearize_skip
        pose = cfg.fixed_lag_relinearize_threshold_pose
        if pose is not None:
            p.setRelinearizeThreshold(
                _fixed_lag_threshold_map(cfg.isam2.relinearize_threshold, pose)
            )
        p.setFactorization(cfg.fixed_lag_factorization.upper())
    else:
        p.setFactorization(cfg.isam2.factorization.upper())
        p.setOptimizationParams(gtsam.ISAM2GaussNewtonParams(cfg.isam2.wildfire_threshold))
    return p


def _threshold_map(thr: float, pos: float) -> gtsam.ISAM2ThresholdMap:
    """Per-variable relinearization thresholds: ``thr`` on roll, pitch, velocity and the gyro
    bias, YAW_THRESHOLD_FACTOR·thr on yaw, ``pos`` m on the positions of X (Pose3: [rot,
    trans]), of camera anchors O and of footholds F, and ACC_BIAS_THRESHOLD m/s² on the
    accelerometer bias.

    A relinearization pays only where a factor is nonlinear in the variable, and costs a
    re-elimination from that variable's clique to the root, i.e. of every keyframe after it.
    Absolute yaw is observed only through the gyro, so a small heading correction late in a
    run moves every earlier position by (angle × distance from the start): on a 2-min
    long_trot, 1500 of 3600 variables exceeded 1e-3 m at each relinearization check and the
    per-keyframe cost grew 7.7× from the first to the last 20 s. The IMU, leg-velocity, bridge
    and camera factors are nearly linear in position for given rotations, and exactly linear
    in the accelerometer bias (preintegration corrects it to first order, its random walk is
    linear: its Jacobians do not depend on it), so re-linearizing them for a mm or mm/s² shift
    buys nothing. With the acceleration bias at 1e-3 m/s² (observed slowly, through the tilt)
    old keyframes' biases passed it at most checks of a 400-s long_trot, each re-eliminating
    the chain after it: 73–283 variables re-eliminated per update (mean by minute), 48–106
    with 0.05. Velocity
    keeps ``thr``: the leg factor's rotation Jacobian depends on it (10·thr moved the real
    iCub's isam2 ATE from 4.01 to 4.33 mm). Every key character the graph uses needs an entry
    (GTSAM looks each one up unchecked)."""
    m = gtsam.ISAM2ThresholdMap()
    pose = np.array([thr, thr, YAW_THRESHOLD_FACTOR * thr] + [pos] * 3)
    bias = np.array([ACC_BIAS_THRESHOLD] * 3 + [thr] * 3)
    vecs = (("x", pose), ("o", pose), ("f", np.full(3, pos)), ("v", np.full(3, thr)))
    # L: leg-velocity biases, m/s like V.
    for c, vec in (*vecs, ("l", np.full(3, thr)), ("b", bias)):
        m.insert((c, vec))
    return m


def _fixed_lag_threshold_map(thr: float, pose: float) -> gtsam.ISAM2ThresholdMap:
    """The fixed-lag smoother's relinearization thresholds: ``pose`` on every component of
    poses X and camera anchors O (rad, m) and of footholds F (m), ``thr`` on velocities, the
    legs' velocity biases L and the IMU biases (every key character the graph uses needs one).

    A keyframe leaving the window becomes a linear marginal on its neighbours at their
    linearization point then. Relinearizing those neighbours' rotations later pairs the
    marginal's Jacobians with the new ones of the factors it shares them with: inconsistent
    information, in which tilt and accelerometer bias (one combination is all that gravity
    and the legs observe between turns) drift together. The front end's initial poses are
    within a few degrees and centimetres, so the linear model holds without relinearizing
    them; velocities and biases, which bridged gaps start from constant velocity, still
    relinearize (the real iCub log: 4.05 mm with all at thr, 4.22 with all at ``pose``,
    4.00 with this)."""
    m = gtsam.ISAM2ThresholdMap()
    vecs = (("x", np.full(6, pose)), ("o", np.full(6, pose)), ("f", np.full(3, pose)))
    rest = (("v", np.full(3, thr)), ("l", np.full(3, thr)), ("b", np.full(6, thr)))
    for c, vec in (*vecs, *rest):
        m.insert((c, vec))
    return m


def with_recovery(
    problem: Problem,
    cfg: BackendConfig,
    where: str,
    attempt: Callable[[], T],
    add_priors: Callable[[int], str | None],
    warnings: list[str],
) -> T:
    """The one recovery loop: ``attempt()``; when GTSAM finds the system indeterminant at a
    keyframe k, ``add_priors(k)`` (weak priors, see :func:`weak_priors`, or another remedy,
    whose description it returns) and try again, at most MAX_RECOVERIES times. Other
    failures, or any with ``cfg.recover`` off, raise SmootherError naming the keyframe; an
    IndexError after a failure (the key already left a fixed-lag window, where it cannot be
    re-constrained) too."""
    msg = ""
    for n in range(MAX_RECOVERIES + 1):
        try:
            return attempt()
        except RuntimeError as err:
            k, msg = _failure(problem, err, where)
            if k is None or not cfg.recover:
                raise SmootherError(msg) from None
            if n == MAX_RECOVERIES:
                raise SmootherError(f"{msg} (after {MAX_RECOVERIES} recoveries)") from err
            how = add_priors(k)
            warnings.append(f"{msg}: {how or 'recovered with weak priors'}")
        except IndexError as err:
            if not msg:
                raise
            raise SmootherError(f"{msg}; recovery impossible ({err})") from None
    raise AssertionError("unreachable")  # the loop returns or raises


def _incremental_update(
    problem: Problem,
    cfg: BackendConfig,
    update: Callable[[gtsam.NonlinearFactorGraph, gtsam.Values], None],
    factors: gtsam.NonlinearFactorGraph,
    values: gtsam.Values,
    current: Callable[[], gtsam.Values],
    warnings: list[str],
    where: str,
) -> None:
    """One incremental update through :func:`with_recovery`. A failed update keeps its factors
    and values, so a retry feeds only the priors, at the current estimate of keyframe k (or its
    initial values when there is none yet)."""
    pending: list[gtsam.NonlinearFactorGraph] = []

    def attempt() -> None:
        if pending:
            update(pending.pop(), gtsam.Values())
        else:
            update(factors, values)

    def add_priors(k: int) -> str | None:
        try:
            lin = current()
            if not lin.exists(X(k)):
                lin = problem.steps[k].values
        except RuntimeError:
            lin = problem.steps[k].values
        pending.append(weak_priors(k, lin))
        return None

    with_recovery(problem, cfg, where, attempt, add_priors, warnings)


def _insert_anchors(values: gtsam.Values, step: Step) -> None:
    """Copy the step's other new values (a camera anchor, Pose3; footholds, Point3) into
    ``values``: they keep their initial value, while X, V and B come from the prediction."""
    _copy_missing(values, step.values, step.values.keys())  # gtsam.Values is not iterable


def _copy_missing(dst: gtsam.Values, src: gtsam.Values, keys: list[int]) -> None:
    """Copy ``keys`` that ``dst`` lacks from ``src``: footholds (F) as Point3, leg-velocity
    biases (L) as Vector3, the rest as Pose3 (camera anchors; X, V, B are copied by
    :func:`copy_state`)."""
    for key in keys:
        if dst.exists(key) or not src.exists(key):
            continue
        kind = chr(gtsam.Symbol(key).chr())
        if kind == "f":
            dst.insert(key, src.atPoint3(key))
        elif kind == "l":
            dst.insert(key, src.atVector(key))
        else:
            dst.insert(key, src.atPose3(key))


def _init_values(
    problem: Problem, cfg: BackendConfig, k: int, est: gtsam.Values | None
) -> gtsam.Values:
    """Initial values of step k; with initial_values="imu" predicted from the latest estimate."""
    step = problem.steps[k]
    if cfg.initial_values != "imu" or k == 0 or est is None or step.pim is None:
        return step.values
    nav = gtsam.NavState(est.atPose3(X(k - 1)), est.atVector(V(k - 1)))
    bias = est.atConstantBias(B(k - 1))
    pred = predict_state(step, nav, bias)
    v = insert_state(gtsam.Values(), k, pred.pose(), pred.velocity(), bias)
    _insert_anchors(v, step)
    return v


def solve_isam2(
    problem: Problem,
    cfg: BackendConfig,
    build_s: float = 0.0,
    clock: Callable[[], float] = time.perf_counter,
) -> tuple[SmootherResult, SmootherResult]:
    """iSAM2, one update per keyframe. Returns (isam2: final estimate after the last update,
    isam2_online: each keyframe as first estimated, with its covariance at that time).
    ``clock`` times each update (s; e.g. ``time.process_time`` for CPU time on a loaded
    machine).

    A failed update leaves iSAM2's Bayes tree incomplete, so recovery rebuilds it: a fresh
    iSAM2 gets every factor so far plus the weak priors, at the latest estimates."""
    params = _isam2_params(cfg)
    isam = gtsam.ISAM2(params)
    lin_point = hold_linearization_point(isam)
    warnings = list(problem.warnings)
    upd: list[float] = []
    online = gtsam.Values()
    online_cov: dict[int, tuple[F64, F64]] = {}
    est: gtsam.Values | None = None
    all_factors = gtsam.NonlinearFactorGraph()
    for k, step in enumerate(problem.steps):
        vals = _init_values(problem, cfg, k, est)
        t = clock()
        all_factors.push_back(step.factors)
        fresh = _isam2_update(problem, cfg, params, isam, all_factors, vals, k, warnings)
        if fresh is not isam:
            isam, lin_point = fresh, hold_linearization_point(fresh)
        # Only the newest keyframe is needed here (the next prediction and the online output).
        est = estimated_state(isam, k)
        copy_state(online, est, k)
        if cfg.covariances:
            online_cov[k] = _marginals(isam.marginalCovariance, k, warnings, "iSAM2")
        upd.append(clock() - t)
    assert est is not None
    # Extra relinearize-and-solve passes over the whole tree after the last keyframe: the final
    # isam2 estimate should be the converged smoothing solution (batch's), not one GN step per
    # update; each pass relinearizes regardless of relinearize_skip.
    t = clock()
    for _ in range(cfg.isam2.final_iterations):
        isam.update(force_relinearize=True)
    # A complete back-substitution: the per-update ones stop at the wildfire threshold.
    est = isam.calculateBestEstimate()
    upd[-1] += clock() - t
    covs = None
    if cfg.covariances:
        t = clock()
        covs = {
            k: _marginals(isam.marginalCovariance, k, warnings, "iSAM2")
            for k in range(len(problem.steps))
        }
        upd[-1] += clock() - t
    del lin_point
    final = make_result(
        "isam2", problem, states_from_values(problem, est, covs), upd, build_s, warnings
    )
    on_states = states_from_values(problem, online, online_cov if cfg.covariances else None)
    on = make_result("isam2_online", problem, on_states, upd, build_s, warnings)
    return final, on


def _isam2_update(
    problem: Problem,
    cfg: BackendConfig,
    params: gtsam.ISAM2Params,
    isam: gtsam.ISAM2,
    all_factors: gtsam.NonlinearFactorGraph,
    vals: gtsam.Values,
    k_now: int,
    warnings: list[str],
) -> gtsam.ISAM2:
    """Keyframe k_now's iSAM2 update (``all_factors`` already holds its factors). A failed
    update leaves the Bayes tree incomplete, so a retry rebuilds it: a fresh iSAM2 gets every
    factor so far at the latest estimates. The first rebuild of a Cholesky iSAM2 switches to
    QR, without priors: on a long run the absolute position and yaw, which only the first
    keyframe's prior holds, grow weak against the stiff IMU chain, and Cholesky, which squares
    the Jacobian's condition number, loses positive definiteness where QR does not (10-min
    long_trot with its stalls bridged: five rebuilds with weak priors at 337–394 s under
    Cholesky; one QR rebuild at 337 s and no further failure; the fixed lag's §D.7 in
    BENCHMARKS.md). Later retries add weak
    priors on the failing keyframe. Returns the iSAM2 in use (QR from then on; ``params`` is
    switched in place)."""
    box = [isam]
    lin = gtsam.Values()

    def attempt() -> None:
        if lin.size() == 0:
            box[0].update(problem.steps[k_now].factors, vals)
            return
        fresh = gtsam.ISAM2(params)
        fresh.update(all_factors, lin)
        box[0] = fresh

    def add_priors(k: int) -> str | None:
        if lin.size() == 0:
            lin.insert(_latest_states(problem, box[0], vals, k_now))
        if params.getFactorization() == "CHOLESKY":
            params.setFactorization("QR")  # this run's rebuilds only: solve_isam2 owns params
            return "rebuilt with QR factorization (Cholesky lost positive definiteness)"
        all_factors.push_back(weak_priors(k, lin))
        return None

    where = f"iSAM2 update at t={problem.time_s(k_now):.3f} s"
    with_recovery(problem, cfg, where, attempt, add_priors, warnings)
    return box[0]


def _latest_states(
    problem: Problem, isam: gtsam.ISAM2, vals: gtsam.Values, k_now: int
) -> gtsam.Values:
    """Keyframes 0..k_now at iSAM2's estimate where it has one, else their initial values
    (``vals`` for k_now)."""
    try:
        cur = isam.calculateEstimate()
    except RuntimeError:
        cur = gtsam.Values()
    lin = gtsam.Values()
    for j in range(k_now + 1):
        src = cur if cur.exists(X(j)) else (vals if j == k_now else problem.steps[j].values)
        copy_state(lin, src, j)
        # Anchors and footholds first seen at keyframe j.
        extra = vals if j == k_now else problem.steps[j].values
        _copy_missing(lin, cur, extra.keys())
        _copy_missing(lin, extra, extra.keys())
    return lin


def solve_batch(problem: Problem, cfg: BackendConfig, build_s: float = 0.0) -> SmootherResult:
    """Levenberg-Marquardt over the whole graph, then ``gtsam.Marginals`` (which raises on an
    indeterminant system that LM may have swallowed) for the keyframe covariances."""
    graph = problem.graph()
    initial = problem.initial()
    if cfg.initial_values == "imu":
        initial = _imu_chain(problem)
    warnings = list(problem.warnings)
    params = gtsam.LevenbergMarquardtParams()
    params.setMaxIterations(cfg.batch_max_iterations)
    params.setRelativeErrorTol(1e-8)
    params.setAbsoluteErrorTol(1e-10)
    t = time.perf_counter()

    def attempt() -> tuple[gtsam.Values, gtsam.Marginals]:
        result = _levenberg_marquardt(graph, initial, params)
        return result, gtsam.Marginals(graph, result)

    def add_priors(k: int) -> str | None:
        graph.push_back(weak_priors(k, initial))
        return None

    result, marg = with_recovery(problem, cfg, "batch LM", attempt, add_priors, warnings)
    covs = None
    if cfg.covariances:
        covs = {
            k: _marginals(marg.marginalCovariance, k, warnings, "batch")
            for k in range(len(problem.steps))
        }
    elapsed = time.perf_counter() - t
    return make_result(
        "batch", problem, states_from_values(problem, result, covs), [elapsed], build_s, warnings
    )


def _levenberg_marquardt(
    graph: gtsam.NonlinearFactorGraph, initial: gtsam.Values, params: gtsam.LevenbergMarquardtParams
) -> gtsam.Values:
    """``LevenbergMarquardtOptimizer.optimize()`` step by step, with the same stopping rules
    (GTSAM's checkConvergence, the iteration limit, the lambda upper bound), holding a Python
    wrapper of the optimizer's current values during each iteration: its linearization then
    hands them to the leg CustomFactors in place instead of copied (see
    :func:`hold_linearization_point`), which halves the batch time (60-s rocks: 5.0 -> 2.6 s)."""
    opt = gtsam.LevenbergMarquardtOptimizer(graph, initial, params)
    err = opt.error()
    upper = params.getlambdaUpperBound()
    while err > params.getErrorTol() and opt.iterations() < params.getMaxIterations():
        held = opt.values()
        opt.iterate()
        del held
        new = opt.error()
        if gtsam.checkConvergence(params, err, new) or opt.lambda_() >= upper:
            break
        err = new
    return opt.values()


def _imu_chain(problem: Problem) -> gtsam.Values:
    """Initial values by chaining pim.predict from the first keyframe's initial state."""
    out = gtsam.Values()
    first = problem.steps[0].values
    nav = gtsam.NavState(first.atPose3(X(0)), first.atVector(V(0)))
    bias = first.atConstantBias(B(0))
    out.insert(first)
    for step in problem.steps[1:]:
        nav = (
            predict_state(step, nav, bias)
            if step.pim is not None
            else gtsam.NavState(step.values.atPose3(X(step.k)), step.values.atVector(V(step.k)))
        )
        insert_state(out, step.k, nav.pose(), nav.velocity(), bias)
        _insert_anchors(out, step)
    return out


def solve_fixed_lag(
    problem: Problem,
    cfg: BackendConfig,
    build_s: float = 0.0,
    on_update: Callable[[int], None] | None = None,
) -> tuple[SmootherResult, SmootherResult]:
    """IncrementalFixedLagSmoother with a window of ``cfg.fixed_lag_s`` seconds. Returns
    (fixed_lag: each keyframe's estimate just before it leaves the window, the rest the final
    one: lagged smoothing; fixed_lag_online: each keyframe as first estimated, right after its
    own update, with its covariance at that time: causal). ``on_update(k)`` is called after
    each update (e.g. to sample memory in a benchmark).

    The window's linear system is solved by ``cfg.fixed_lag_factorization`` (QR by default):
    its marginal prior carries the absolute position and yaw, which no measurement observes, so
    their information falls as the run goes on while the IMU and bias links stay stiff; on the
    10-min long_trot the window's Hessian reaches a condition number ~1e14 and Cholesky (which
    squares the Jacobian's condition number) declares it indeterminant at 526 s. QR works on the
    Jacobian (condition ~1e7) and runs through."""
    lag = cfg.fixed_lag_s
    params = _isam2_params(cfg, fixed_lag=True)
    smoother = gtsam.IncrementalFixedLagSmoother(lag, params)
    lin_point = hold_linearization_point(smoother)
    warnings = list(problem.warnings)
    upd: list[float] = []
    kept = gtsam.Values()
    covs: dict[int, tuple[F64, F64]] = {}
    online = gtsam.Values()
    online_cov: dict[int, tuple[F64, F64]] = {}
    n_left = 0  # keyframes 0 .. n_left-1 have left the window
    K = len(problem.steps)
    est: gtsam.Values | None = None
    for k, step in enumerate(problem.steps):
        t_now = problem.time_s(k)
        t0 = time.perf_counter()
        # Keyframes older than t_now - lag are marginalized by this update: record them first.
        while n_left < k and problem.time_s(n_left) < t_now - lag:
            _keep(smoother, kept, covs, n_left, cfg.covariances, warnings)
            n_left += 1
        vals = _init_values(problem, cfg, k, est)
        stamps = {X(k): t_now, V(k): t_now, B(k): t_now}
        if step.anchor is not None:
            stamps[step.anchor] = t_now  # an anchor stays while its keyframes are in the window
        for key in step.footholds:
            stamps[key] = t_now  # a foothold stays while a keyframe that sees it is in the window
        if step.leg_bias is not None:
            stamps[step.leg_bias] = t_now
        _incremental_update(
            problem, cfg, _fl_update(smoother, stamps), step.factors, vals,
            smoother.calculateEstimate, warnings, f"fixed-lag update at t={t_now:.3f} s",
        )  # fmt: skip
        est = smoother.calculateEstimate()
        copy_state(online, est, k)
        if cfg.covariances:
            online_cov[k] = _marginals(smoother.marginalCovariance, k, warnings, "fixed-lag")
        upd.append(time.perf_counter() - t0)
        if on_update is not None:
            on_update(k)
    t0 = time.perf_counter()
    for k in range(n_left, K):
        _keep(smoother, kept, covs, k, cfg.covariances, warnings)
    upd[-1] += time.perf_counter() - t0
    del lin_point
    states = states_from_values(problem, kept, covs if cfg.covariances else None)
    on_states = states_from_values(problem, online, online_cov if cfg.covariances else None)
    return (
        make_result("fixed_lag", problem, states, upd, build_s, warnings),
        make_result("fixed_lag_online", problem, on_states, upd, build_s, warnings),
    )


def _marginals(
    marginal: Callable[[int], F64], k: int, warnings: list[str], who: str
) -> tuple[F64, F64]:
    """(pose, velocity) marginal covariances of keyframe k; NaN with one warning when GTSAM finds
    them numerically indeterminate (long IMU-only stretches) although the solve succeeded."""
    try:
        return marginal(X(k)), marginal(V(k))
    except RuntimeError as err:
        note = f"{who}: marginal covariance not computable from keyframe {k} on"
        if not any(w.startswith(f"{who}: marginal covariance") for w in warnings):
            warnings.append(f"{note} ({str(err).strip().splitlines()[1].strip()})")
        return np.full((6, 6), np.nan), np.full((3, 3), np.nan)


def _fl_update(
    smoother: gtsam.IncrementalFixedLagSmoother, stamps: dict[Any, float]
) -> Callable[[gtsam.NonlinearFactorGraph, gtsam.Values], None]:
    def update(f: gtsam.NonlinearFactorGraph, v: gtsam.Values) -> None:
        # Recovery priors carry no new keys, so they need no timestamps.
        none: dict[Any, float] = {}
        smoother.update(f, v, stamps if v.size() else none)

    return update


def _keep(
    smoother: gtsam.IncrementalFixedLagSmoother,
    kept: gtsam.Values,
    covs: dict[int, tuple[F64, F64]],
    k: int,
    with_cov: bool,
    warnings: list[str],
) -> None:
    estimated_state(smoother, k, kept)
    if with_cov:
        covs[k] = _marginals(smoother.marginalCovariance, k, warnings, "fixed-lag")


__all__ = [
    "KeyframeStates",
    "hold_linearization_point",
    "indeterminant_key",
    "solve_batch",
    "solve_fixed_lag",
    "solve_isam2",
    "weak_priors",
    "with_recovery",
]
