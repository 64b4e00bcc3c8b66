"""The exceptions of :mod:`tbus`."""

from __future__ import annotations


class TbusError(Exception):
    """Base class of the errors of :mod:`tbus`.

    ``field`` names what was wrong: a keyword argument (``"speed"``), a file, a
    vehicle parameter path (``"bodies.car_body.mass"``), a grid entry
    (``"grid[3].speed"``), or the model element; ``None`` when there is none.
    """

    def __init__(self, message: str, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field


class InputError(TbusError, ValueError):
    """Bad input: a wrong type, a number out of range or not finite, a missing or
    malformed file, an unknown parameter path, an executor that is not one."""


class SolverError(TbusError, RuntimeError):
    """A run failed: the simulation or response could not be computed (``field``:
    the model and, where the engine says it, the element and time)."""
