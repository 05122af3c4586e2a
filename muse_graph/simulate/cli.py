"""The ``simulate`` command (registered on the app in :mod:`muse_graph.cli`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape

from muse_graph.config import parse_override
from muse_graph.errors import ConfigError, DataError
from muse_graph.simulate.config import SECTIONS, option_index
from muse_graph.simulate.scenarios import SCENARIOS


def _help() -> str:
    """Command help listing every scenario and every --set option (kept in sync by code)."""
    parts = [
        "Simulate a synthetic quadruped recording (Aliengo) with exact ground truth and write it "
        "as a ROS 1 bag (default), a ROS 2 bag or a CSV folder.",
        "Scenarios (each starts with 2 s of standing still; deterministic per --seed): "
        + "; ".join(f"{k}: {v}" for k, v in SCENARIOS.items())
        + ".",
        "--noise off makes every sensor ideal: no white noise, no bias, no camera drift, "
        "no dropouts.",
        "--realism off|nominal|harsh (default nominal, issue 16) makes the simulated robot differ "
        "from the estimators' model: link lengths, encoder offsets, rolling feet, separate "
        "jittered clocks with latency, gaps and stale bursts, IMU scale and misalignment, "
        "force bias, correlated camera errors, wrong extrinsics. It is independent of --noise: "
        "--noise off --realism nominal keeps every realism effect; --realism off is the "
        "estimators' own model (the recordings before issue 16, bit for bit). Each effect is a "
        "key of the (realism) section below, settable alone with --set; its value per level and "
        "its source are in its description.",
        "Options for --set KEY=VALUE (SI units; VALUE is YAML, e.g. lever_arm=[0.1,0,0] or "
        "camera_dropouts=[[10,12]]):",
    ]
    index = option_index()
    for sec in (None, *SECTIONS):
        names = [k for k, (s, _) in index.items() if s == sec]
        title = "general" if sec is None else sec
        parts.append(f"({title}) " + "; ".join(f"{k}: {index[k][1]}" for k in names) + ".")
    # typer renders help with rich markup: escape the brackets of "[start, end]" and titles
    return "\n\n".join(escape(x) for x in parts)


def simulate_cmd(
    scenario: Annotated[str, typer.Argument(help=f"one of: {', '.join(SCENARIOS)}")],
    out: Annotated[Path, typer.Option("--out", help="New path to write (*.bag for ros1)")],
    duration: Annotated[
        float | None, typer.Option("--duration", help="length, s (default: the scenario's)")
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="seed of terrain, slips and noise")] = 0,
    format: Annotated[str, typer.Option("--format", help="ros1, ros2 or csv")] = "ros1",
    storage: Annotated[
        str, typer.Option("--storage", help="ROS 2 storage: mcap or sqlite3")
    ] = "mcap",
    noise: Annotated[str, typer.Option("--noise", help="on, or off for ideal sensors")] = "on",
    realism: Annotated[
        str, typer.Option("--realism", help="off, nominal or harsh (see below)")
    ] = "nominal",
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="override a simulator option, KEY=VALUE (repeatable)"),
    ] = None,
) -> None:
    from muse_graph.io import save_recording
    from muse_graph.paths import ensure_parent
    from muse_graph.simulate.core import simulate

    if noise not in ("on", "off"):
        raise ConfigError(f"--noise must be on or off, got {noise!r}")
    if realism not in ("off", "nominal", "harsh"):
        raise ConfigError(f"--realism must be off, nominal or harsh, got {realism!r}")
    options: dict[str, Any] = {"realism": realism}
    for item in set_ or []:
        keys, value = parse_override(item)
        if len(keys) != 1:
            raise ConfigError(f"--set takes a plain option name (see --help), got {item!r}")
        options[keys[0]] = value
    if out.exists() or out.is_symlink():
        raise DataError(f"{out} already exists; refusing to overwrite it")
    rec = simulate(scenario, duration=duration, seed=seed, noise=noise == "on", **options)
    save_recording(rec, ensure_parent(out), format, storage)
    typer.echo(
        f"wrote {out} ({format}{', ' + storage if format == 'ros2' else ''}): {scenario}, "
        f"{rec.duration_s:.2f} s, seed {seed}, noise {noise}, realism {options['realism']}"
    )


simulate_cmd.__doc__ = _help()
