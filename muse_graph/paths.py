"""Output paths of the commands: every file option may name a folder that does not exist yet."""

from __future__ import annotations

from pathlib import Path

from muse_graph.errors import ConfigError


def ensure_parent(path: Path) -> Path:
    """Create the folder that will hold ``path`` (and its parents); returns ``path``.

    A parent that cannot be made (it is a file, or permission is denied) is a one-line
    ConfigError naming it.
    """
    path = Path(path)
    parent = path.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise ConfigError(f"cannot create folder {parent}: a file is in the way") from None
    except OSError as exc:
        raise ConfigError(f"cannot create folder {parent} for {path}: {exc.strerror}") from None
    return path
