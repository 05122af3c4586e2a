"""The sweep figure: each metric against the swept parameter, one line per estimator (and per
other swept setting), with the spread over seeds as a band (mean ± std or min-max)."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import NullLocator

from muse_graph.sweep.aggregate import metric_heading, short_names, value_text

MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
# A unit at the end of a config key's description: "..., m/s" or "..., m/s (note)".
_UNIT = re.compile(r",\s([A-Za-zµ°%][\w/²³√°%·^-]{0,11})(?=\s*[(;]|\s*$)")


def key_unit(key: str) -> str | None:
    """The unit of a dotted config key, read from its field description (None if none)."""
    from pydantic import BaseModel

    from muse_graph.config import Config

    model: type[BaseModel] | None = Config
    desc = None
    for part in key.split("."):
        fld = model.model_fields.get(part) if model is not None else None
        if fld is None:
            return None
        desc = fld.description
        ann = fld.annotation
        candidates = (ann, *getattr(ann, "__args__", ()))
        model = next(
            (a for a in candidates if isinstance(a, type) and issubclass(a, BaseModel)), None
        )
    found = _UNIT.findall(desc or "")
    return found[-1] if found else None


def x_label(key: str | None, short: str) -> str:
    """The x axis label: the key's short name with its unit, e.g. ``v_slip [m/s]``."""
    if key is None:
        return "recording"
    unit = key_unit(key)
    return f"{short} [{unit}]" if unit else short


def _numeric(values: Sequence[Any]) -> bool:
    return all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)


def line_keys(swept: Sequence[str], x: str | None, tied: Sequence[str] = ()) -> list[str]:
    """Swept keys that split lines: all but x and the keys ``tied`` to it (they change
    together with x, e.g. the other keys of its variant dimension)."""
    return [k for k in swept if k != x and k not in tied]


def plot_sweep(
    fig: Figure,
    summary: Sequence[Mapping[str, Any]],
    metrics: Sequence[str],
    x: str | None,
    lines_by: Sequence[str],
    band: str = "std",
    log_x: bool = False,
) -> list[Axes]:
    """Draw one Axes per metric into ``fig`` from :func:`~muse_graph.sweep.aggregate.summarize`
    rows. x: the swept key on the axis (None: the recordings side by side). lines_by: swept
    keys that split lines besides estimator and recording. Returns the Axes."""
    from muse_graph.plots import label_of, style_of

    recordings = list(dict.fromkeys(str(r["recording"]) for r in summary))
    if x is None:
        xs_all: list[Any] = recordings
    else:
        xs_all = list(dict.fromkeys(value_text(r["params"].get(x)) for r in summary))
    raw_x = {value_text(r["params"].get(x)): r["params"].get(x) for r in summary} if x else {}
    numeric = x is not None and _numeric(list(raw_x.values()))
    names = short_names([*(k for k in [x] if k), *lines_by])

    multi_rec = x is not None and len(recordings) > 1
    # line label -> (estimator, rows); the label names what tells the lines apart
    groups: dict[str, tuple[str, list[Mapping[str, Any]]]] = {}
    for r in summary:
        est = str(r["estimator"])
        parts = [label_of(est)] + ([str(r["recording"])] if multi_rec else [])
        parts += [f"{names[k]}={value_text(r['params'].get(k))}" for k in lines_by]
        groups.setdefault(", ".join(parts), (est, []))[1].append(r)

    multi_seed = max(int(r.get("n", 1)) for r in summary) >= 2
    axes = fig.subplots(len(metrics), 1, sharex=True, squeeze=False)[:, 0]
    for ax, metric in zip(axes, metrics, strict=True):
        for gi, (label, (est, members)) in enumerate(groups.items()):
            pts = []
            for r in members:
                mean = r.get(f"{metric}_mean")
                if mean is None:
                    continue
                xv = str(r["recording"]) if x is None else value_text(r["params"].get(x))
                pos = float(raw_x[xv]) if numeric else float(xs_all.index(xv))
                if band == "minmax":
                    lo, hi = r[f"{metric}_min"], r[f"{metric}_max"]
                else:
                    std = r.get(f"{metric}_std") or 0.0
                    lo, hi = mean - std, mean + std
                pts.append((pos, mean, lo, hi))
            if not pts:
                continue
            pts.sort()
            px, py, plo, phi = (list(c) for c in zip(*pts, strict=True))
            style = style_of(est, gi)
            ax.plot(
                px,
                py,
                color=style["color"],
                linestyle=style["linestyle"],
                marker=MARKERS[gi % len(MARKERS)],
                markersize=3,
                label=label,
            )
            if multi_seed:
                ax.fill_between(px, plo, phi, color=style["color"], alpha=0.2, linewidth=0)
        ax.set_ylabel(metric_heading(metric))
        ax.grid(True)
        if log_x and numeric:
            ax.set_xscale("log")
    if numeric:
        # ticks at the swept values themselves (log axes' default ticks name none of them)
        ticks = sorted({float(v) for v in raw_x.values()})
        for ax in axes:
            ax.xaxis.set_minor_locator(NullLocator())
        axes[-1].set_xticks(ticks, [f"{t:g}" for t in ticks])
    else:
        axes[-1].set_xticks(range(len(xs_all)), [str(v) for v in xs_all])
    axes[-1].set_xlabel(x_label(x, names.get(x, x) if x else ""))
    if not multi_seed:
        axes[0].set_title("one seed per point: no spread band")
    else:
        spread = "min-max" if band == "minmax" else "± 1 std"
        axes[0].set_title(f"mean over seeds, band {spread}")
    handles, labels = axes[0].get_legend_handles_labels()
    if len(groups) <= 3:
        axes[0].legend(handles, labels, loc="best")
    else:  # many lines: below the plots, where they hide no data
        fig.legend(handles, labels, loc="outside lower center", ncols=2)
    return list(axes)


def write_sweep_figure(
    stem: Path,
    summary: Sequence[Mapping[str, Any]],
    metrics: Sequence[str],
    x: str | None,
    lines_by: Sequence[str],
    band: str = "std",
    log_x: bool = False,
    formats: Sequence[str] = ("png", "pdf"),
    dpi: int = 200,
) -> list[Path]:
    """Save the sweep figure as ``stem.<format>``; returns the written paths."""
    from muse_graph.plots import COLUMN_WIDTH_IN, new_figure, paper_style, save_figure

    with paper_style():
        n_lines = len({(r["estimator"], *map(str, r["params"].values())) for r in summary})
        legend_h = 0.0 if n_lines <= 3 else 0.15 * ((n_lines + 1) // 2) + 0.1
        fig = new_figure(COLUMN_WIDTH_IN, 0.4 + 1.6 * len(metrics) + legend_h)
        plot_sweep(fig, summary, metrics, x, lines_by, band, log_x)
        return save_figure(fig, Path(stem), formats, dpi)
