"""Readers and writers of recordings: ROS 1 bags, ROS 2 bags (mcap, sqlite3) and CSV folders.

``load_recording(path)`` guesses the format from the path; ``save_recording(rec, path, format)``
writes atomically. ``data/README.md`` documents both file layouts.
"""

from muse_graph.io.loaded import LoadedRecording
from muse_graph.io.registry import (
    FORMATS,
    STORAGES,
    detect_format,
    load_recording,
    read_recording,
    save_recording,
)

__all__ = [
    "FORMATS",
    "STORAGES",
    "LoadedRecording",
    "detect_format",
    "load_recording",
    "read_recording",
    "save_recording",
]
