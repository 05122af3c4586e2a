"""Expand a sweep into runs: one validated config per (recording, seed, grid point, variant).

Each run's folder is ``<sweep>/runs/<run_id>``, where ``run_id`` is the first 12 hex digits of
the SHA-256 of the run's config in canonical JSON (keys sorted, no spaces, floats as Python's
shortest repr) after pydantic validation, so every default is explicit and ``0.1``/``0.10`` or
``1``/``1.0`` give the same hash. Recording paths enter the hash as written in the sweep file
(relative to it), so moving the project folder keeps the ids; the config that is run holds the
absolute path. The same config reached twice (e.g. a grid value equal to the default of a
variant) is one run shared by both table rows.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from muse_graph.config import Config, config_from_dict, yaml_load
from muse_graph.errors import ConfigError
from muse_graph.sweep.spec import RecordingSpec, SweepSpec

RUNS_DIR = "runs"
ID_LENGTH = 12


@dataclass(frozen=True)
class RunPoint:
    """One row group of the sweep: a recording (and seed) under one set of swept values.

    params: every swept key -> its value in the run's config (the value the point sets, or the
    default it leaves; None for a simulator option left at the scenario's value). config: the
    validated config dict that is run (absolute dataset path). run_id: hash of the config (see
    the module docstring).
    """

    run_id: str
    recording: str
    seed: int | None
    params: dict[str, Any]
    config: dict[str, Any]

    def run_dir(self, sweep_dir: Path) -> Path:
        """The run's results folder inside ``sweep_dir``."""
        return Path(sweep_dir) / RUNS_DIR / self.run_id


@dataclass
class SweepPlan:
    """Every point of a sweep, in table order (recording, seed, grid, variant).

    name: the sweep's name. swept: the swept keys (grid keys, then variant keys).
    """

    name: str
    spec: SweepSpec
    swept: list[str]
    points: list[RunPoint] = field(default_factory=list)

    def runs(self) -> dict[str, RunPoint]:
        """run_id -> the first point that needs that run (each config runs once)."""
        out: dict[str, RunPoint] = {}
        for p in self.points:
            out.setdefault(p.run_id, p)
        return out


def canonical_json(data: Any) -> str:
    """Key-sorted, space-free JSON; NaN or infinity is an error (they have no canonical form)."""
    try:
        return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)
    except ValueError:
        raise ConfigError("a sweep config holds NaN or infinity, which cannot be hashed") from None


def config_hash(config: Mapping[str, Any]) -> str:
    """First ``ID_LENGTH`` hex digits of the SHA-256 of the config's canonical JSON."""
    return hashlib.sha256(canonical_json(config).encode()).hexdigest()[:ID_LENGTH]


def set_key(data: dict[str, Any], key: str, value: Any) -> None:
    """Set ``a.b.c`` in a nested dict (``--set`` semantics: missing sections are created)."""
    parts = key.split(".")
    node = data
    for p in parts[:-1]:
        nxt = node.get(p)
        if nxt is None:
            nxt = node[p] = {}
        if not isinstance(nxt, dict):
            raise ConfigError(f"sweep key {key}: '{p}' is not a section")
        node = nxt
    node[parts[-1]] = copy.deepcopy(value)


def get_key(data: Mapping[str, Any], key: str, default: Any = None) -> Any:
    """The value at ``a.b.c`` in a nested dict, or ``default`` where the path does not exist."""
    node: Any = data
    for p in key.split("."):
        if not isinstance(node, Mapping) or p not in node:
            return default
        node = node[p]
    return node


def _base_config(spec: SweepSpec, sweep_dir: Path) -> tuple[dict[str, Any], Path | None]:
    """The base config as a raw dict, and its folder (for its own relative dataset path)."""
    if spec.base is None:
        return {}, None
    path = spec.base if spec.base.is_absolute() else sweep_dir / spec.base
    try:
        loaded = yaml_load(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"sweep base config not found: {path}") from None
    except Exception as exc:  # yaml errors: one line
        raise ConfigError(f"sweep base config {path} is not valid YAML: {exc}") from None
    if loaded is not None and not isinstance(loaded, dict):
        raise ConfigError(f"sweep base config {path} must be a mapping at the top level")
    return loaded or {}, path.parent


def _datasets(
    spec: SweepSpec, base: dict[str, Any], sweep_dir: Path, base_dir: Path | None
) -> list[tuple[str, int | None, dict[str, Any], str | None]]:
    """(label, seed, dataset section, path as written or None) per recording and seed."""
    base_ds = dict(base.get("dataset") or {})
    if spec.recordings is None:
        raw = base_ds.get("path")
        if raw is not None:  # relative to the base config, as `muse-graph run` reads it
            rel = Path(raw)
            absolute = rel if rel.is_absolute() or base_dir is None else base_dir / rel
            ds = {**base_ds, "path": str(absolute.resolve())}
            return [(rel.name, None, ds, str(raw))]
        sim = base_ds.get("simulate")
        if sim is None:
            raise ConfigError(
                "the sweep names no recording: add 'recordings' or use a base config whose "
                "dataset has a path or simulate section"
            )
        return [(str(sim.get("scenario", "flat_trot")), sim.get("seed", 0), base_ds, None)]
    out: list[tuple[str, int | None, dict[str, Any], str | None]] = []
    for rec in spec.recordings:
        out.extend(_recording_datasets(rec, base_ds, sweep_dir))
    return out


def _recording_datasets(
    rec: RecordingSpec, base_ds: dict[str, Any], sweep_dir: Path
) -> list[tuple[str, int | None, dict[str, Any], str | None]]:
    topics = base_ds.get("topics")
    common: dict[str, Any] = {} if topics is None else {"topics": topics}
    if rec.path is not None:
        absolute = rec.path if rec.path.is_absolute() else sweep_dir / rec.path
        ds = {**common, "path": str(absolute.resolve()), "format": rec.format, "simulate": None}
        return [(rec.name, None, ds, rec.path.as_posix())]
    assert rec.simulate is not None
    sim = rec.simulate.model_dump(mode="json")
    seeds = rec.seeds if rec.seeds is not None else [rec.simulate.seed]
    return [
        (rec.name, s, {**common, "path": None, "simulate": {**sim, "seed": s}}, None) for s in seeds
    ]


def _points(spec: SweepSpec) -> list[dict[str, Any]]:
    """Override maps: the cartesian product of the grid's values and the variant dimensions."""
    keys = list(spec.grid)
    axes: list[list[dict[str, Any]]] = [[{k: v} for v in spec.grid[k]] for k in keys]
    axes += spec.variant_dims()
    points = []
    for combo in itertools.product(*axes):
        point: dict[str, Any] = {}
        for part in combo:
            point.update(part)
        points.append(point)
    return points


def _check_simulate(cfg: Config, where: str) -> None:
    """Validate simulator options now, so a typo fails before any run starts."""
    sim = cfg.dataset.simulate
    if sim is None or cfg.dataset.path is not None:
        return
    from muse_graph.simulate import apply_options, scenario_config

    try:
        options = {"realism": sim.realism, **sim.options}
        apply_options(scenario_config(sim.scenario, sim.seed), options)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _where(label: str, seed: int | None, params: Mapping[str, Any]) -> str:
    bits = [label] + ([f"seed {seed}"] if seed is not None else [])
    bits += [f"{k}={v!r}" for k, v in params.items()]
    return "sweep run (" + ", ".join(bits) + ")"


def plan_sweep(spec: SweepSpec, sweep_dir: Path) -> SweepPlan:
    """Every run of ``spec`` (whose file lives in ``sweep_dir``), each config validated.

    Raises ConfigError naming the run whose overrides give a bad key or value, or that sets
    dataset.simulate on a recording read from a path (it would be silently ignored).
    """
    base, base_dir = _base_config(spec, Path(sweep_dir))
    common = copy.deepcopy(base)
    for key, value in spec.set.items():
        set_key(common, key, value)
    plan = SweepPlan(spec.name or "sweep", spec, spec.swept_keys())
    checked: set[str] = set()
    for label, seed, dataset, written in _datasets(spec, common, Path(sweep_dir), base_dir):
        for params in _points(spec):
            raw = copy.deepcopy(common)
            raw["dataset"] = copy.deepcopy(dataset)
            for key, value in params.items():
                set_key(raw, key, value)
            set_key(raw, "outputs.progress", False)
            set_key(raw, "outputs.figures", spec.run_figures)
            where = _where(label, seed, params)
            if raw["dataset"].get("path") is not None and raw["dataset"].get("simulate"):
                raise ConfigError(f"{where}: sets dataset.simulate on a recording read from a path")
            try:
                cfg = config_from_dict(raw)
            except ConfigError as exc:
                raise ConfigError(f"{where}: {exc}") from None
            run_cfg = cfg.model_dump(mode="json")
            key_cfg = copy.deepcopy(run_cfg)
            if written is not None:
                key_cfg["dataset"]["path"] = written
            run_id = config_hash(key_cfg)
            if run_id not in checked:
                _check_simulate(cfg, where)
                checked.add(run_id)
            # Table values as run: a key a point leaves at its default shows that default.
            shown = {k: get_key(run_cfg, k, params.get(k)) for k in plan.swept}
            plan.points.append(RunPoint(run_id, label, seed, shown, run_cfg))
    return plan
