"""``muse-graph eval REF.tum EST.tum``: ATE and RPE of one TUM trajectory against another."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from muse_graph.metrics.alignment import ALIGN_METHODS
from muse_graph.metrics.ate import ate
from muse_graph.metrics.errors import MetricsError
from muse_graph.metrics.rpe import rpe
from muse_graph.metrics.stats import STAT_NAMES
from muse_graph.metrics.trajectory import Trajectory


def evaluate_tum(
    ref_path: Path,
    est_path: Path,
    *,
    align: str = "se3",
    delta: float = 1.0,
    delta_unit: str = "m",
    max_diff: float = 0.01,
    offset: float = 0.0,
    n_align: int | None = None,
) -> dict[str, dict[str, float]]:
    """{"ate_trans_m", "ate_rot_deg", "rpe_trans_m", "rpe_rot_deg"} -> {rmse, mean, ...}.

    The same alignment is applied before both metrics (as evo's ``-a`` / ``-as`` flags do).
    """
    if align not in ALIGN_METHODS:
        raise MetricsError(f"--align must be one of {'|'.join(ALIGN_METHODS)}, got {align!r}")
    if delta_unit not in ("f", "m", "s"):
        raise MetricsError(f"--delta-unit must be f, m or s, got {delta_unit!r}")
    ref = Trajectory.from_tum(ref_path)
    est = Trajectory.from_tum(est_path)
    a = ate(ref, est, align=align, n_align=n_align, max_diff=max_diff, offset=offset)
    r = rpe(
        ref,
        est,
        delta,
        delta_unit,
        align=align,
        n_align=n_align,
        max_diff=max_diff,
        offset=offset,
    )
    return {
        "ate_trans_m": a.stats,
        "ate_rot_deg": a.rot_stats,
        "rpe_trans_m": r.stats,
        "rpe_rot_deg": r.rot_stats,
    }


def eval_cmd(
    ref: Annotated[Path, typer.Argument(help="Reference trajectory (TUM: t x y z qx qy qz qw).")],
    est: Annotated[Path, typer.Argument(help="Estimated trajectory (TUM).")],
    align: Annotated[
        str, typer.Option(help="Alignment before both metrics: none|se3|sim3|posyaw|origin.")
    ] = "se3",
    delta: Annotated[float, typer.Option(help="RPE pair spacing, in --delta-unit.")] = 1.0,
    delta_unit: Annotated[
        str, typer.Option(help="RPE delta unit: f (frames), m (metres of path), s (seconds).")
    ] = "m",
    max_diff: Annotated[
        float, typer.Option(help="Largest stamp difference for association, s.")
    ] = 0.01,
    offset: Annotated[float, typer.Option(help="Time offset added to EST's stamps, s.")] = 0.0,
    n_align: Annotated[
        int | None, typer.Option(help="Align on the first N associated poses only.")
    ] = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print one JSON object instead of a table.")
    ] = False,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Also write top-down, xyz and error figures into this folder."),
    ] = None,
) -> None:
    """ATE and RPE statistics of EST against REF (the same numbers as evo_ape / evo_rpe)."""
    res = evaluate_tum(
        ref,
        est,
        align=align,
        delta=delta,
        delta_unit=delta_unit,
        max_diff=max_diff,
        offset=offset,
        n_align=n_align,
    )
    if plot is not None:
        from muse_graph.tum_figures import align_all, make_tum_figures

        ref_t = Trajectory.from_tum(ref, name="groundtruth")
        aligned = align_all(ref_t, {est.stem: Trajectory.from_tum(est)}, align, max_diff, offset)
        made = make_tum_figures(plot, ref_t, aligned)
        if not as_json:
            typer.echo(f"figures written to {plot} ({len(made)} files)")
    if as_json:
        typer.echo(json.dumps(res))
        return
    typer.echo(f"align={align}  rpe delta={delta} {delta_unit}  max_diff={max_diff} s")
    typer.echo(f"{'metric':<12}" + "".join(f"{s:>12}" for s in STAT_NAMES))
    for name, st in res.items():
        typer.echo(f"{name:<12}" + "".join(f"{st[s]:>12.6f}" for s in STAT_NAMES))
