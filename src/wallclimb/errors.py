"""Exception hierarchy: every error wallclimb raises on purpose derives from :class:`WallclimbError`."""

from __future__ import annotations


class WallclimbError(Exception):
    """Root of wallclimb's exceptions. The CLI turns any of these into one line and exit status 2."""


class InvalidParameterError(WallclimbError, ValueError):
    """A numeric parameter (height, mass, time step, duration, ...) is outside its allowed range."""


class StrategyError(WallclimbError):
    """A strategy file or strategy object is malformed."""


class RouteError(WallclimbError):
    """A route file or route object is malformed (holds, kinds, wall, start)."""


class OutputDirectoryError(WallclimbError):
    """The requested output directory cannot be used (not ours, not writable, ...)."""


class OutputWriteError(WallclimbError):
    """An output file cannot be written (a full disk, a quota, a read-only or failing device).

    The file is absent (atomic writes leave no partial file); the files written before it are complete.
    """


class TrajectoryFileError(WallclimbError):
    """A trajectory file is missing, unreadable or not a wallclimb trajectory."""


class ExportError(WallclimbError):
    """A motion export cannot be written (a missing optional library, a trajectory it cannot express)."""
