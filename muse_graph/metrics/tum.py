"""TUM trajectory files: one pose per line, ``t x y z qx qy qz qw``, t in float seconds.

Times are parsed from their decimal text straight into integer nanoseconds, so a file written
with nine decimals round-trips every ns exactly. Tools that parse the stamp as a float64 (evo
does) keep only about 16 significant digits: at a 1.7e9 s Unix epoch that is ~0.2 µs.
"""

from __future__ import annotations

from decimal import ROUND_HALF_EVEN, Decimal, InvalidOperation
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from muse_graph.metrics.errors import MetricsError

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

_NS = Decimal(1_000_000_000)


def seconds_text_to_ns(text: str) -> int:
    """Decimal seconds (``"1403636579.763555584"``, ``"1.5e9"``) -> int ns, half-even rounding."""
    return int((Decimal(text) * _NS).to_integral_value(rounding=ROUND_HALF_EVEN))


def ns_to_seconds_text(t_ns: int) -> str:
    """Int ns -> seconds text with exactly nine decimals, no float rounding (-1 -> -0.000000001)."""
    sign = "-" if t_ns < 0 else ""
    whole, frac = divmod(abs(int(t_ns)), 1_000_000_000)
    return f"{sign}{whole}.{frac:09d}"


def read_tum(path: Path) -> tuple[I64, F64, F64]:
    """Parse a TUM file into (t_ns (N,) int64, positions (N, 3) m, quats (N, 4) wxyz, unnormalized).

    Blank lines and lines starting with ``#`` are skipped. Raises MetricsError naming the file
    and line for a wrong column count or an unparsable number.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise MetricsError(f"cannot read TUM file {path}: {exc.strerror or exc}") from None
    stamps: list[int] = []
    rows: list[list[float]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        cols = line.replace(",", " ").split()
        if len(cols) != 8:
            raise MetricsError(
                f"{path}:{lineno}: a TUM line needs 8 values 't x y z qx qy qz qw', got {len(cols)}"
            )
        try:
            stamps.append(seconds_text_to_ns(cols[0]))
            rows.append([float(c) for c in cols[1:]])
        except (InvalidOperation, ValueError):
            raise MetricsError(f"{path}:{lineno}: not a number in {line!r}") from None
    if not rows:
        raise MetricsError(f"{path}: no poses (empty TUM file)")
    mat = np.asarray(rows, dtype=np.float64)
    if not np.isfinite(mat).all():
        i = int(np.flatnonzero(~np.isfinite(mat).all(axis=1))[0])
        raise MetricsError(f"{path}: non-finite value in pose {i}")
    t_ns = np.asarray(stamps, dtype=np.int64)
    quats = mat[:, [6, 3, 4, 5]]  # file order qx qy qz qw -> wxyz
    return t_ns, mat[:, 0:3].copy(), quats


def write_tum(path: Path, t_ns: I64, positions: F64, quats: F64) -> None:
    """Write poses as TUM: stamps with nine decimals, floats with 17 significant digits (exact)."""
    path = Path(path)
    xyzw = np.asarray(quats)[:, [1, 2, 3, 0]]
    lines = ["# t x y z qx qy qz qw"]
    for t, p, q in zip(np.asarray(t_ns).tolist(), np.asarray(positions), xyzw, strict=True):
        vals = " ".join(repr(float(v)) for v in (*p, *q))
        lines.append(f"{ns_to_seconds_text(t)} {vals}")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
