"""The sweep's conditions: settings of the fault knobs of :mod:`worlds.knobs`.

With no knob given, the sweep runs :data:`PRESETS`: the seeds' settings, each
knob's ``sweep`` values on their own (from the knob table), then the
combinations of :data:`COMBINED`. With knob values given, it runs the cartesian
product of them (:func:`product`), a knob not given staying at its default.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

from worlds.knobs import DEFAULTS, KNOB, Settings, Value

#: The knobs, in the order of rows, tables and flags (the knob table's).
KNOBS: tuple[str, ...] = tuple(KNOB)


class Condition(Settings):
    """One setting of every fault knob (the sweep's cell); immutable, hashable.

    ``Condition(miss=0.3)`` sets the knobs named, the others stay at their
    defaults; a knob reads as an attribute (``condition.miss``).

    Raises:
        ValueError: For an unknown knob or a value out of range (checked by
            the knob table, :func:`worlds.knobs.check`), naming it.

    >>> Condition(noise_scale=2.0, miss=0.3).label
    'noise ×2 + miss 0.3'
    >>> Condition().label, Condition(disturb="swap").label
    ('default', 'disturb swap')
    """

    __slots__ = ()

    def knobs(self) -> dict[str, Value]:
        """Return knob -> value, every knob (the row's columns)."""
        return self.values()

    def options(self) -> dict[str, Value]:
        """Return the knobs off their default: the run options that set them."""
        return self.changed()

    @property
    def label(self) -> str:
        """Return a short name: the knobs set, or ``default``."""
        parts = [f"{KNOB[k].label}{KNOB[k].text(v)}" for k, v in self.options().items()]
        return " + ".join(parts) or "default"

    def flags(self) -> str:
        """Return the ``anchorplan run`` flags that set this condition.

        >>> Condition(miss=0.3, false_positives=1).flags()
        '--miss 0.3 --false-positives 1'
        """
        return " ".join(
            f"{KNOB[k].flag} {KNOB[k].text(v)}" for k, v in self.options().items()
        )


#: The combined conditions of the default sweep, after each knob on its own:
#: noise and misses together, with failures, and every camera fault at once.
COMBINED: tuple[Condition, ...] = (
    Condition(noise_scale=2.0, miss=0.3),
    Condition(noise_scale=2.0, miss=0.3, detection_failure=0.2),
    Condition(noise_scale=3.0, miss=0.3, detection_failure=0.2, false_positives=1.0),
)

#: The default sweep, in report order: the seeds' settings, each knob's sweep
#: values on their own (the knob table's order), then :data:`COMBINED`.
PRESETS: tuple[Condition, ...] = (
    Condition(),
    *(Condition(**{name: value}) for name in KNOBS for value in KNOB[name].sweep),
    *COMBINED,
)


def product(values: Mapping[str, Sequence[Value] | None]) -> tuple[Condition, ...]:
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
    14
    """
    unknown = sorted(set(values) - set(KNOBS))
    if unknown:
        raise ValueError(f"unknown knobs {unknown}; the knobs are {', '.join(KNOBS)}")
    if not any(values.get(k) for k in KNOBS):
        return PRESETS
    axes = [
        tuple(dict.fromkeys(KNOB[k].check(v) for v in values.get(k) or ()))
        or (DEFAULTS[k],)
        for k in KNOBS
    ]
    return tuple(
        Condition(**dict(zip(KNOBS, combo, strict=True)))
        for combo in itertools.product(*axes)
    )
