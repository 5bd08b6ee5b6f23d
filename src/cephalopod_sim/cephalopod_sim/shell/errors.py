"""The shell model's own error (a bad parameter raises the parameter kit's ParameterError, the one of every package)."""
from __future__ import annotations


class ShellDivergenceError(RuntimeError):
    """The integration left the physically meaningful state space.

    ``time`` (s) is the model time of the last accepted state, ``field`` names
    what went wrong (``"r"`` for the shell crossing the axis, ``"nan"``,
    ``"velocity"``, ``"step size"``, ...).
    """

    def __init__(self, time: float, field: str, message: str) -> None:
        super().__init__(f"shell diverged at t = {time:.6f} s ({field}): {message}")
        self.time = float(time)
        self.field = field
