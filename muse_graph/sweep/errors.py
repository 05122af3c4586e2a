"""Sweep errors beyond a bad sweep file (which is a ConfigError)."""

from muse_graph.errors import MuseGraphError


class SweepError(MuseGraphError):
    """A sweep cannot run (missing Dask, unreachable scheduler) or some of its runs failed."""
