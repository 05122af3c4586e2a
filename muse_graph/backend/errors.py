"""Errors of the back end that come from the data (the CLI prints them as one line)."""

from muse_graph.errors import MuseGraphError


class SmootherError(MuseGraphError):
    """The factor graph cannot be solved from this data (message names the time and keys)."""
