"""Vectorised (de)serialization of the messages of one topic, with rosbags as the layout authority.

rosbags serializes one message at a time, which costs tens of microseconds per message. Within
one topic of a recording every message has the same layout: the same frame ids, joint names and
array lengths. So the byte offset of each numeric leaf (float64, 4-byte int, bool) is found once,
by serializing a template message with rosbags and changing one leaf at a time. All N messages
are then written or read as one (N, size) byte array. The probe also checks that the bytes are
the little-endian encoding of the value. When anything does not fit (other widths, nested message
arrays, big-endian CDR, or messages that differ in layout), the caller falls back to rosbags
message by message.
"""

from __future__ import annotations

import copy
import dataclasses
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

Leaf = tuple[str | int, ...]  # attribute names and array indices from the message root
Serialize = Callable[[Any], bytes | memoryview]

# Two probe values per kind whose encodings differ in every byte, so the changed bytes are exactly
# the leaf's bytes whatever the template held.
_PROBES: dict[str, tuple[Any, Any]] = {
    "f64": (
        struct.unpack("<d", bytes([0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x3F]))[0],
        struct.unpack("<d", bytes([0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x11, 0x40]))[0],
    ),
    "u32": (0x01020304, 0x10203040),
    "bool": (True, False),
}
_DTYPE: dict[str, np.dtype[Any]] = {
    "f64": np.dtype("<f8"),
    "u32": np.dtype("<u4"),
    "i32": np.dtype("<i4"),
    "bool": np.dtype("?"),
}
_WIDTH = {"f64": 8, "u32": 4, "i32": 4, "bool": 1}


def _encode(kind: str, value: Any) -> bytes:
    if kind == "f64":
        return struct.pack("<d", value)
    if kind == "u32":
        return struct.pack("<I", value)
    return bytes([1 if value else 0])


def get_leaf(msg: Any, path: Leaf) -> Any:
    """The value at ``path`` inside a message."""
    for p in path:
        msg = msg[p] if isinstance(p, int) else getattr(msg, p)
    return msg


def _set_leaf(msg: Any, path: Leaf, value: Any) -> None:
    parent = get_leaf(msg, path[:-1])
    last = path[-1]
    if isinstance(last, int):
        parent[last] = value
    else:
        setattr(parent, last, value)


def _leaves(msg: Any, prefix: Leaf = ()) -> list[tuple[Leaf, str]] | None:
    """Numeric leaves of a message with their kind; None when a field is not supported."""
    out: list[tuple[Leaf, str]] = []
    for f in dataclasses.fields(msg):
        if f.name == "__msgtype__":
            continue
        v = getattr(msg, f.name)
        path = (*prefix, f.name)
        if dataclasses.is_dataclass(v):
            sub = _leaves(v, path)
            if sub is None:
                return None
            out += sub
        elif isinstance(v, bool):
            out.append((path, "bool"))
        elif isinstance(v, float):
            out.append((path, "f64"))
        elif isinstance(v, int):
            out.append((path, "u32"))
        elif isinstance(v, str):
            continue  # constant within a topic (checked on decode)
        elif isinstance(v, np.ndarray):
            kind = {np.dtype(np.float64): "f64", np.dtype(np.bool_): "bool"}.get(v.dtype)
            if kind is None or v.ndim != 1:
                return None
            out += [((*path, i), kind) for i in range(v.size)]
        elif isinstance(v, list) and all(isinstance(x, str) for x in v):
            continue  # string arrays (joint names, leg names): constant within a topic
        else:
            return None
    return out


@dataclass(frozen=True)
class Layout:
    """Where each numeric leaf sits in the serialized message.

    template: (size,) uint8, the serialized template message. offsets: leaf -> (byte offset,
    kind). value_mask: (size,) bool, True on the bytes of any numeric leaf.
    """

    template: NDArray[np.uint8]
    offsets: dict[Leaf, tuple[int, str]]
    value_mask: NDArray[np.bool_]

    @property
    def size(self) -> int:
        return int(self.template.size)


def probe(msg: Any, serialize: Serialize) -> Layout | None:
    """The layout of ``msg``'s type with its current strings and array lengths, or None."""
    leaves = _leaves(msg)
    if leaves is None:
        return None
    m = copy.deepcopy(msg)
    try:
        template = np.frombuffer(bytes(serialize(m)), dtype=np.uint8)
        offsets: dict[Leaf, tuple[int, str]] = {}
        mask = np.zeros(template.size, dtype=np.bool_)
        for path, kind in leaves:
            original = get_leaf(m, path)
            p1, p2 = _PROBES[kind]
            _set_leaf(m, path, p1)
            b1 = np.frombuffer(bytes(serialize(m)), dtype=np.uint8)
            _set_leaf(m, path, p2)
            b2 = np.frombuffer(bytes(serialize(m)), dtype=np.uint8)
            _set_leaf(m, path, original)
            if b1.size != template.size or b2.size != template.size:
                return None
            diff = np.flatnonzero(b1 != b2)
            w = _WIDTH[kind]
            if diff.size != w or int(diff[-1] - diff[0]) != w - 1:
                return None
            off = int(diff[0])
            if bytes(b1[off : off + w]) != _encode(kind, p1) or mask[off : off + w].any():
                return None
            offsets[path] = (off, kind)
            mask[off : off + w] = True
    except (struct.error, OverflowError, TypeError, ValueError):
        return None
    return Layout(template, offsets, mask)


def encode(layout: Layout, columns: dict[Leaf, tuple[str, np.ndarray]]) -> NDArray[np.uint8]:
    """(N, size) bytes of N messages: the template with each listed leaf set per message.

    columns: leaf -> (kind, values (N,)); kind "f64", "u32", "i32" or "bool". Every leaf must be
    in ``layout.offsets`` (KeyError otherwise).
    """
    n = len(next(iter(columns.values()))[1]) if columns else 0
    out = np.tile(layout.template, (n, 1))
    for path, (kind, values) in columns.items():
        off, _ = layout.offsets[path]
        w = _WIDTH[kind]
        col = np.ascontiguousarray(np.asarray(values).astype(_DTYPE[kind]))
        out[:, off : off + w] = col.view(np.uint8).reshape(n, w)
    return out


def decode(
    layout: Layout, raws: Sequence[bytes | memoryview], columns: dict[Leaf, str]
) -> dict[Leaf, np.ndarray] | None:
    """The listed leaves of N serialized messages, or None when a message's length or any
    non-numeric byte (strings, lengths, padding) differs from the template.

    columns: leaf -> kind ("f64", "u32", "i32" or "bool"). Returns leaf -> (N,) array.
    """
    size = layout.size
    if any(len(r) != size for r in raws) or any(p not in layout.offsets for p in columns):
        return None
    data = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(len(raws), size)
    fixed = ~layout.value_mask
    if not (data[:, fixed] == layout.template[fixed]).all():
        return None
    out: dict[Leaf, np.ndarray] = {}
    for path, kind in columns.items():
        off, _ = layout.offsets[path]
        w = _WIDTH[kind]
        out[path] = np.ascontiguousarray(data[:, off : off + w]).view(_DTYPE[kind]).reshape(-1)
    return out
