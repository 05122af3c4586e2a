"""Per-stream timing summary of a recording (what ``muse-graph inspect`` prints)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from muse_graph.io.loaded import LoadedRecording
from muse_graph.recording import STREAM_NAMES, FeetStream, JointStream, Stream


@dataclass(frozen=True)
class StreamSummary:
    """Timing of one stream. For an absent stream only ``name`` and ``source`` are set.

    count: samples. rate_hz: (count - 1) / duration. duration_s: last - first stamp, s.
    max_gap_s: largest step between stamps, s. n_gaps: steps longer than 2x the median step.
    jitter_ms: standard deviation of the steps between stamps that are not gaps, ms.
    fields: the optional fields that are present (e.g. "q, dq, tau").
    """

    name: str
    source: str
    present: bool
    count: int = 0
    rate_hz: float = float("nan")
    duration_s: float = float("nan")
    max_gap_s: float = float("nan")
    n_gaps: int = 0
    fields: str = ""
    jitter_ms: float = float("nan")


def timing(t_ns: NDArray[np.int64]) -> tuple[float, float, float, int]:
    """(rate_hz, duration_s, max_gap_s, n_gaps) of stamps ``t_ns`` (N,) int64 ns.

    A gap is a step longer than twice the median step. Fewer than 2 stamps give NaNs and 0.
    """
    if t_ns.size < 2:
        return float("nan"), 0.0 if t_ns.size else float("nan"), float("nan"), 0
    dt = np.diff(t_ns)
    duration = float(t_ns[-1] - t_ns[0]) * 1e-9
    rate = (t_ns.size - 1) / duration
    median = float(np.median(dt))
    return rate, duration, float(dt.max()) * 1e-9, int(np.count_nonzero(dt > 2.0 * median))


def jitter_ms(t_ns: NDArray[np.int64]) -> float:
    """Standard deviation of the steps of ``t_ns`` (N,) ns that are at most twice the median
    step (gaps excluded), ms; NaN for fewer than 3 stamps."""
    if t_ns.size < 3:
        return float("nan")
    dt = np.diff(t_ns).astype(np.float64)
    regular = dt[dt <= 2.0 * np.median(dt)]
    return float(regular.std()) * 1e-6


def _fields(s: Stream) -> str:
    present = [f for f in s._array_fields() if getattr(s, f) is not None]
    if isinstance(s, JointStream):
        return f"{len(s.names)} joints: " + ", ".join(present)
    if isinstance(s, FeetStream):
        return f"{len(s.legs)} legs ({', '.join(s.legs)}): " + ", ".join(present)
    return ", ".join(present)


def summarize(loaded: LoadedRecording) -> list[StreamSummary]:
    """One summary per stream name in docs/interfaces.md §1 order, absent streams included."""
    out = []
    for name in STREAM_NAMES:
        s = getattr(loaded.recording, name)
        source = loaded.sources.get(name, "")
        if s is None:
            out.append(StreamSummary(name, source, present=False))
            continue
        rate, duration, gap, n_gaps = timing(s.t_ns)
        out.append(
            StreamSummary(
                name,
                source,
                True,
                len(s),
                rate,
                duration,
                gap,
                n_gaps,
                _fields(s),
                jitter_ms(s.t_ns),
            )
        )
    return out
