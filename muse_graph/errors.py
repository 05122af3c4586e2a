"""Exceptions that the CLI turns into one clear line and exit code 2."""


class MuseGraphError(Exception):
    """Base class of every error caused by the user's input rather than by a bug."""


class RecordingError(MuseGraphError, ValueError):
    """A stream failed validation: non-increasing time, NaN, bad quaternion, length mismatch."""


class DataError(MuseGraphError):
    """A file or bag cannot be read: missing topic, truncated file, unknown format."""


class ConfigError(MuseGraphError):
    """A config key or value is wrong."""


class RobotError(MuseGraphError):
    """A robot model cannot be built or does not match the recording's joints."""


class EstimatorError(MuseGraphError):
    """An estimator failed on this data in a way its own module did not name (e.g. a raw GTSAM
    RuntimeError): the message says which estimator and GTSAM's first line."""
