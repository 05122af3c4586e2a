"""Find a bag's streams by message type when the topic map's default names are absent.

A bag recorded on a real robot rarely uses our default topic names (``/imu``,
``/feet/{leg}/wrench``...). When a default topic is missing and the user did not name one:

- a stream with one message type (IMU, joint states, camera odometry) takes the bag's only
  topic of that type;
- foot wrenches take one ``geometry_msgs/WrenchStamped`` topic per leg whose name holds the leg
  name as a word (``/FL_force``, ``/feet/FL/wrench``, ``/lf_foot/wrench``...), the legs being
  ``meta.legs`` or one of the usual quadruped namings (FL/FR/RL/RR, FL/FR/HL/HR, LF/RF/LH/RH).

Several candidates for a required stream, or for one leg, are an error that lists them.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence

from muse_graph.errors import DataError

# Quadruped leg namings, as the bundled and example-robot-data models spell them.
LEG_NAMINGS: tuple[tuple[str, ...], ...] = (
    ("FL", "FR", "RL", "RR"),
    ("FL", "FR", "HL", "HR"),
    ("LF", "RF", "LH", "RH"),
)


def candidates(
    available: Mapping[str, str], types: Sequence[str], taken: Iterable[str] = ()
) -> list[str]:
    """Topics of ``available`` (topic -> message type) whose type is one of ``types``, minus the
    ``taken`` ones, sorted."""
    skip = set(taken)
    return sorted(t for t, typ in available.items() if typ in types and t not in skip)


def ambiguous(key: str, msgtype: str, found: Sequence[str]) -> DataError:
    """The one-line error for several topics that could be stream ``key``."""
    return DataError(
        f"{len(found)} {msgtype} topics could be the {key} stream: {', '.join(found)}; "
        f"pick one with dataset.topics.{key} (or --topic {key}=TOPIC)"
    )


def _words(topic: str) -> list[str]:
    return [w for w in re.split(r"[^A-Za-z0-9]+", topic) if w]


def leg_topics(
    wrench_topics: Sequence[str], legs: Sequence[str] | None = None
) -> dict[str, str] | None:
    """Leg name -> wrench topic: each leg's name is a word of exactly one topic (case-
    insensitive). ``legs``: the leg names to look for; None tries :data:`LEG_NAMINGS`.

    Returns None when no naming covers every leg; raises DataError when a leg matches several
    topics (the message lists them).
    """
    namings = [tuple(legs)] if legs else list(LEG_NAMINGS)
    words = {t: {w.lower() for w in _words(t)} for t in wrench_topics}
    for naming in namings:
        found = {leg: [t for t in wrench_topics if leg.lower() in words[t]] for leg in naming}
        if not all(found.values()):
            continue
        many = {leg: ts for leg, ts in found.items() if len(ts) > 1}
        if many:
            leg, ts = next(iter(many.items()))
            raise DataError(
                f"{len(ts)} geometry_msgs/msg/WrenchStamped topics name leg {leg}: "
                f"{', '.join(ts)}; "
                "pick them with dataset.topics.feet_wrench (a pattern with {leg})"
            )
        picked = {leg: ts[0] for leg, ts in found.items()}
        if len(set(picked.values())) == len(picked):
            return picked
    return None
