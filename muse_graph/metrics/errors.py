"""The one exception type of the metrics package."""

from muse_graph.errors import MuseGraphError


class MetricsError(MuseGraphError, ValueError):
    """Trajectories cannot be evaluated: bad TUM file, no time overlap, degenerate alignment."""
