"""Drop stale numba caches of the front-end kernels.

numba's on-disk cache checks only the source file of the cached function itself, not the files
of the functions it inlines (``kernel.run_filter`` inlines ``attitude.nlo_step`` and friends).
After an edit to any compiled module, every cached kernel of this package is discarded once, so
a stale kernel can never run. Caches under ``NUMBA_CACHE_DIR`` are left to the user.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

_HERE = Path(__file__).parent
_MODULES = ("_so3", "_timer", "attitude", "contact", "fusion", "kernel", "leg_odometry", "slip")


def invalidate_stale_caches() -> None:
    """Delete this package's ``__pycache__/*.nbi|*.nbc`` when any compiled module changed."""
    digest = hashlib.sha256()
    for name in _MODULES:
        path = _HERE / f"{name}.py"
        digest.update(path.read_bytes() if path.exists() else b"")
    stamp = digest.hexdigest()
    cache = _HERE / "__pycache__"
    marker = cache / "numba_sources.sha256"
    try:
        if marker.exists() and marker.read_text().strip() == stamp:
            return
        cache.mkdir(exist_ok=True)
        for f in [*cache.glob("*.nbi"), *cache.glob("*.nbc")]:
            f.unlink(missing_ok=True)
        marker.write_text(stamp)
    except OSError:
        pass  # read-only install: numba then compiles in memory or uses its own cache dir
