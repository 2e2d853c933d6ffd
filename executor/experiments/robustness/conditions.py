"""The sweep's conditions: settings of the four sensor-fault knobs.

With no knob given, the sweep runs :data:`PRESETS` (issue 13's list: each knob
on its own, then combined); with knob values given, the cartesian product of
them (:func:`product`), a knob not given staying at its default.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

#: The knobs, in the order of rows, tables and flags (``executor.scenario``'s
#: fault options).
KNOBS = ("noise_scale", "miss", "detection_failure", "false_positives")

#: Each knob's value when it is off (``worlds.SensorFaults``' defaults).
DEFAULTS: Mapping[str, float] = {
    "noise_scale": 1.0,
    "miss": 0.0,
    "detection_failure": 0.0,
    "false_positives": 0.0,
}

#: Short names of the knobs in a condition's label.
_SHORT = {
    "noise_scale": "noise ×",
    "miss": "miss ",
    "detection_failure": "failure ",
    "false_positives": "false positives ",
}


@dataclass(frozen=True, slots=True)
class Condition:
    """One setting of the four knobs.

    Attributes:
        noise_scale: Every sensor σ times K (>= 0).
        miss: Chance an object in view yields no percept, per image.
        detection_failure: Chance a head-camera acquisition fails.
        false_positives: Mean spurious percepts per head-camera image.

    Raises:
        ValueError: If a value is negative or not finite (the worlds check the
            rest of the range, see :func:`executor.runner.world_params`).

    >>> Condition(noise_scale=2.0, miss=0.3).label
    'noise ×2 + miss 0.3'
    >>> Condition().label
    'default'
    """

    noise_scale: float = 1.0
    miss: float = 0.0
    detection_failure: float = 0.0
    false_positives: float = 0.0

    def __post_init__(self) -> None:
        for name in KNOBS:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"{name} must be a number, got {value!r}")
            if not value >= 0.0 or value == float("inf"):
                raise ValueError(f"{name} must be finite and >= 0, got {value}")
            object.__setattr__(self, name, float(value))

    def knobs(self) -> dict[str, float]:
        """Return knob -> value, every knob (the row's columns)."""
        return {name: getattr(self, name) for name in KNOBS}

    def options(self) -> dict[str, float]:
        """Return the knobs off their default: the run options that set them."""
        return {k: v for k, v in self.knobs().items() if v != DEFAULTS[k]}

    @property
    def label(self) -> str:
        """Return a short name: the knobs set, or ``default``."""
        parts = [f"{_SHORT[k]}{_number(v)}" for k, v in self.options().items()]
        return " + ".join(parts) or "default"

    def flags(self) -> str:
        """Return the ``anchorplan run`` flags that set this condition.

        >>> Condition(miss=0.3, false_positives=1).flags()
        '--miss 0.3 --false-positives 1'
        """
        return " ".join(
            f"--{k.replace('_', '-')} {_number(v)}" for k, v in self.options().items()
        )


def _number(value: float) -> str:
    """Return a knob value without a needless ``.0``.

    >>> _number(2.0), _number(0.3)
    ('2', '0.3')
    """
    return f"{value:g}"


#: Issue 13's conditions, in report order: the seeds' settings, each knob on its
#: own, then combined, then all together.
PRESETS: tuple[Condition, ...] = (
    Condition(),
    Condition(noise_scale=2.0),
    Condition(noise_scale=3.0),
    Condition(miss=0.1),
    Condition(miss=0.3),
    Condition(detection_failure=0.2),
    Condition(false_positives=1.0),
    Condition(noise_scale=2.0, miss=0.3),
    Condition(noise_scale=2.0, miss=0.3, detection_failure=0.2),
    Condition(noise_scale=3.0, miss=0.3, detection_failure=0.2, false_positives=1.0),
)


def product(values: Mapping[str, Sequence[float] | None]) -> tuple[Condition, ...]:
    """Return the conditions of every combination of the knob values given.

    Args:
        values: Knob -> its values (None or empty: the knob stays at its
            default). Repeated values are run once.

    Returns:
        The combinations, the first knob of :data:`KNOBS` varying slowest; the
        presets when no knob has a value.

    Raises:
        ValueError: For an unknown knob or a value out of range.

    >>> [c.label for c in product({"miss": [0.1, 0.3], "noise_scale": [2]})]
    ['noise ×2 + miss 0.1', 'noise ×2 + miss 0.3']
    >>> len(product({}))
    10
    """
    unknown = sorted(set(values) - set(KNOBS))
    if unknown:
        raise ValueError(f"unknown knobs {unknown}; the knobs are {', '.join(KNOBS)}")
    if not any(values.get(k) for k in KNOBS):
        return PRESETS
    axes = [
        tuple(dict.fromkeys(float(v) for v in values.get(k) or ())) or (DEFAULTS[k],)
        for k in KNOBS
    ]
    return tuple(
        Condition(**dict(zip(KNOBS, combo, strict=True)))
        for combo in itertools.product(*axes)
    )
