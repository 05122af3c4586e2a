"""The sweep file: a base config, overrides in ``--set`` form, recordings and metrics to collect.

A sweep YAML (see ``configs/sweeps/``)::

    name: slip_threshold                # default: the file's stem
    base: ../rocks_slippery.yaml        # run config, relative to this file (default: defaults)
    set:                                # fixed overrides for every run
      estimators: [filter, isam2]
    grid:                               # cartesian product of every key's values
      frontend.slip.v_slip: [0.1, 0.2, 0.4]
    variants:                           # and/or override maps whose keys change together
      - {frontend.slip.enabled: false}  # (one list, or named lists combined with each other)
    recordings:                         # default: the base config's own dataset
      - simulate: {scenario: rocks_slippery_trot, duration: 25}
        seeds: [0, 1, 2]
      - path: ../../data/standing_still
    metrics: [ate_trans_rmse_m, rpe_trans_rmse_m]
    estimators: [filter, isam2]         # rows to collect (default: every estimator that ran)
    figure: {x: frontend.slip.v_slip, band: std}

Every section is a :class:`~muse_graph.config.StrictModel`: an unknown key is a ConfigError that
names it and lists the allowed ones. Override keys are validated later, when each run's config
is built (:mod:`muse_graph.sweep.plan`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal, get_args

import yaml
from pydantic import BaseModel, Field, ValidationError, field_validator, model_validator

from muse_graph.config import ESTIMATORS, SimulateConfig, StrictModel, yaml_load
from muse_graph.errors import ConfigError
from muse_graph.run.results import ESTIMATOR_METRIC_KEYS

DEFAULT_METRICS = ("ate_trans_rmse_m", "ate_rot_rmse_deg", "rpe_trans_rmse_m", "drift_pct")


def _check_key(key: str) -> str:
    parts = key.split(".")
    if not key or any(not p.strip() for p in parts):
        raise ValueError(f"override key {key!r} must be a dotted key path such as a.b.c")
    return key


class RecordingSpec(StrictModel):
    """One recording: a file path, or a simulated scenario run once per seed."""

    path: Path | None = Field(
        None, description="recording path (bag, ROS 2 folder, CSV folder), relative to the sweep"
    )
    format: Literal["auto", "ros1", "ros2", "csv"] = Field("auto", description="reader to use")
    simulate: SimulateConfig | None = Field(
        None, description="a synthetic recording (dataset.simulate of the run config)"
    )
    seeds: list[int] | None = Field(
        None, min_length=1, description="simulate once per seed (replaces simulate.seed)"
    )
    label: str | None = Field(
        None, description="name in the table; default: the scenario or the path's name"
    )

    @model_validator(mode="after")
    def _one_source(self) -> RecordingSpec:
        if (self.path is None) == (self.simulate is None):
            raise ValueError("a recording needs exactly one of 'path' or 'simulate'")
        if self.seeds is not None and self.simulate is None:
            raise ValueError("'seeds' applies only to a 'simulate' recording")
        return self

    @property
    def name(self) -> str:
        """The recording's label in tables and figures."""
        if self.label:
            return self.label
        if self.simulate is not None:
            return self.simulate.scenario
        assert self.path is not None
        return self.path.name


class FigureSpec(StrictModel):
    """The sweep's figure: each metric against one swept parameter, spread over seeds."""

    x: str | None = Field(
        None, description="swept key on the x axis; default: the first grid key, else variant key"
    )
    band: Literal["std", "minmax"] = Field(
        "std", description="seed spread: mean ± std, or the min-max range around the mean"
    )
    log_x: bool = Field(False, description="logarithmic x axis")
    formats: list[Literal["png", "pdf"]] = Field(
        ["png", "pdf"], min_length=1, description="file formats of the figure"
    )
    dpi: int = Field(200, gt=0, description="resolution of the PNG, dots per inch")

    @field_validator("x")
    @classmethod
    def _x_key(cls, v: str | None) -> str | None:
        return None if v is None else _check_key(v)


class SweepSpec(StrictModel):
    """A whole sweep file. ``base_dir`` (not a YAML key) is the file's folder."""

    name: str | None = Field(None, description="sweep name; default: the file's stem")
    base: Path | None = Field(
        None, description="run config the overrides apply to, relative to this file"
    )
    set: dict[str, Any] = Field(
        default_factory=dict, description="overrides applied to every run, key.path: value"
    )
    grid: dict[str, list[Any]] = Field(
        default_factory=dict, description="key.path: [values]; every combination is run"
    )
    variants: list[dict[str, Any]] | dict[str, list[dict[str, Any]]] = Field(
        default_factory=list,
        description="override maps whose keys change together, each combined with every grid "
        "point: one list, or named lists (dimensions) combined with each other",
    )
    recordings: list[RecordingSpec] | None = Field(
        None, min_length=1, description="recordings to run on; default: the base's dataset"
    )
    metrics: list[str] = Field(
        list(DEFAULT_METRICS), min_length=1, description="metrics.json keys to collect"
    )
    estimators: list[str] | None = Field(
        None, description="estimators whose rows are collected; default: every one that ran"
    )
    run_figures: bool = Field(False, description="let each run write its own figures too")
    figure: FigureSpec = Field(default_factory=FigureSpec, description="the sweep figure")

    @field_validator("set", "grid")
    @classmethod
    def _keys(cls, v: dict[str, Any]) -> dict[str, Any]:
        for k in v:
            _check_key(k)
        return v

    @field_validator("variants")
    @classmethod
    def _variant_keys(cls, v: Any) -> Any:
        dims = list(v.items()) if isinstance(v, dict) else [("variants", v)]
        for name, maps in dims:
            if isinstance(v, dict) and not maps:
                raise ValueError(f"variant dimension {name!r} has no entries")
            for m in maps:
                if not m:
                    raise ValueError(f"an entry of {name!r} sets no key")
                for k in m:
                    _check_key(k)
        return v

    @field_validator("grid")
    @classmethod
    def _grid_values(cls, v: dict[str, list[Any]]) -> dict[str, list[Any]]:
        for k, values in v.items():
            if not values:
                raise ValueError(f"grid key {k!r} has no values")
        return v

    @field_validator("metrics")
    @classmethod
    def _metrics(cls, v: list[str]) -> list[str]:
        unknown = [m for m in v if m not in ESTIMATOR_METRIC_KEYS]
        if unknown:
            raise ValueError(
                f"unknown metric(s) {unknown} (known: {', '.join(ESTIMATOR_METRIC_KEYS)})"
            )
        return v

    @field_validator("estimators")
    @classmethod
    def _estimators(cls, v: list[str] | None) -> list[str] | None:
        unknown = [e for e in v or [] if e not in ESTIMATORS]
        if unknown:
            raise ValueError(f"unknown estimator(s) {unknown} (known: {', '.join(ESTIMATORS)})")
        return v

    @model_validator(mode="after")
    def _swept(self) -> SweepSpec:
        swept = self.swept_keys()
        if self.figure.x is not None and self.figure.x not in swept:
            raise ValueError(
                f"figure.x {self.figure.x!r} is not a swept key "
                f"(swept: {', '.join(swept) or 'nothing'})"
            )
        return self

    def variant_dims(self) -> list[list[dict[str, Any]]]:
        """The variant dimensions: each a list of override maps whose keys change together."""
        if isinstance(self.variants, dict):
            return [list(d) for d in self.variants.values()]
        return [list(self.variants)] if self.variants else []

    def swept_keys(self) -> list[str]:
        """Grid keys, then variant keys in order of first appearance."""
        keys = list(self.grid)
        for dim in self.variant_dims():
            for v in dim:
                keys.extend(k for k in v if k not in keys)
        return keys

    def label_keys(self, keys: list[str]) -> list[str]:
        """``keys`` with each variant dimension shown by its first key alone, where that key's
        values tell the dimension's entries apart (the others change along with it)."""
        out: list[str] = []
        for k in keys:
            tied = self.tied_keys(k)
            first = next(t for t in tied if t in keys)
            dim = next((d for d in self.variant_dims() if any(k in v for v in d)), None)
            values = [repr(v.get(first)) for v in dim] if dim is not None else []
            if k == first or len(set(values)) < len(values):
                out.append(k)
        return out

    def tied_keys(self, key: str) -> list[str]:
        """The keys that change together with ``key`` (its variant dimension; itself for a
        grid key)."""
        for dim in self.variant_dims():
            keys = list(dict.fromkeys(k for v in dim for k in v))
            if key in keys:
                return keys
        return [key]

    def x_key(self) -> str | None:
        """The figure's x-axis key (None when nothing is swept)."""
        if self.figure.x is not None:
            return self.figure.x
        keys = self.swept_keys()
        return keys[0] if keys else None


def load_sweep(path: Path) -> tuple[SweepSpec, Path]:
    """Read and validate a sweep file; returns (spec, the file's folder).

    Raises ConfigError for a missing file, bad YAML, an unknown key (named, with the allowed
    ones) or a bad value.
    """
    path = Path(path)
    try:
        loaded = yaml_load(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"sweep file not found: {path}") from None
    except IsADirectoryError:
        raise ConfigError(f"sweep file {path} is a folder") from None
    except yaml.YAMLError as exc:
        first = str(exc).splitlines()[0] if str(exc) else "parse error"
        raise ConfigError(f"sweep file {path} is not valid YAML: {first}") from None
    if not isinstance(loaded, dict):
        raise ConfigError(f"sweep file {path} must be a mapping at the top level")
    return sweep_from_dict(loaded, path.stem), path.parent


def sweep_from_dict(data: dict[str, Any], default_name: str = "sweep") -> SweepSpec:
    """Validate a raw dict into a :class:`SweepSpec` (ConfigError naming a bad key)."""
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as err:
        raise ConfigError(_describe(err)) from None
    if spec.name is None:
        spec = spec.model_copy(update={"name": default_name})
    return spec


def _model_at(loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The model whose field holds the last element of ``loc`` (list indexes are skipped)."""
    model: type[BaseModel] | None = SweepSpec
    for part in loc[:-1]:
        if isinstance(part, int) or model is None:
            continue
        fld = model.model_fields.get(str(part))
        ann = fld.annotation if fld is not None else None
        found: type[BaseModel] | None = None
        stack = [ann]
        while stack:  # unwrap X | None and list[X]
            a = stack.pop()
            if isinstance(a, type) and issubclass(a, BaseModel):
                found = a
                break
            stack.extend(get_args(a))
        model = found
    return model


def _describe(err: ValidationError) -> str:
    """One line for the first validation error: the key path and what is wrong."""
    e = err.errors()[0]
    loc = tuple(e["loc"])
    where = ".".join(f"[{p}]" if isinstance(p, int) else str(p) for p in loc).replace(".[", "[")
    if e["type"] == "extra_forbidden":
        model = _model_at(loc)
        allowed = ", ".join(model.model_fields) if model is not None else "?"
        return f"unknown sweep key '{where}' (allowed here: {allowed})"
    msg = str(e["msg"]).removeprefix("Value error, ")
    return f"bad sweep value at '{where}': {msg}" if where else f"bad sweep file: {msg}"
