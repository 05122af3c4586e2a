"""What a reader returns besides the Recording: where each stream came from."""

from __future__ import annotations

from dataclasses import dataclass, field

from muse_graph.recording import Recording


@dataclass(frozen=True)
class LoadedRecording:
    """A Recording plus its provenance, for ``inspect`` and error messages.

    format: "ros1", "ros2" or "csv". sources: stream name -> topic(s) or file it was read from,
    for every stream in STREAM_NAMES (absent streams give the topic or file that was looked for).
    notes: remarks about the reading (e.g. feet resampled to a common clock).
    """

    recording: Recording
    format: str
    sources: dict[str, str]
    notes: list[str] = field(default_factory=list)
