"""The traffic scenario's parameter checks."""

from __future__ import annotations

import math


def require_positive(record: object, *names: str) -> None:
    """Raise if any named attribute of ``record`` is not a finite number > 0.

    Raises:
        ValueError: Naming the first attribute that is not.

    >>> from types import SimpleNamespace
    >>> require_positive(SimpleNamespace(a=1.0, b=-2.0), "a", "b")
    Traceback (most recent call last):
    ...
    ValueError: b must be finite and > 0, got -2.0
    """
    for name in names:
        value = getattr(record, name)
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be finite and > 0, got {value}")
