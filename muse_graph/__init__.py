"""muse-graph: the MUSE legged-robot state estimator and a GTSAM smoother on identical data."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("muse-graph")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0"

__all__ = ["__version__"]
