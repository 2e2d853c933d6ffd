"""The one table of fault knobs: each knob's meaning, range, flag and sweep values.

Everything about a knob comes from its entry in :data:`KNOBS`: the setting of
:class:`worlds.faults.Faults` (its default and its validation), the flags of
``anchorplan run`` and ``anchorplan experiment robustness``, the sweep's
conditions (each knob's ``sweep`` values, tried on their own) and the list of
knobs in ``worlds/README.md`` (:func:`markdown`, checked by a test). Adding a knob
is one entry here plus the world code that applies it.

The module is plain Python (no numpy, no pybullet), so the command line can read
the table without loading the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

#: A knob's value: a number, or a word for a knob with ``choices``.
Value = float | str


@dataclass(frozen=True, slots=True)
class Knob:
    """One fault knob.

    Attributes:
        name: Its name: the setting of :class:`worlds.faults.Faults` and, with
            dashes, the command-line flag (``noise_scale`` -> ``--noise-scale``).
        default: Its value when off: a world made with it changes nothing.
        help: One line for ``--help``.
        metavar: The flag's placeholder (``K``, ``P``, ``R``, ``KIND``).
        label: How a sweep condition names it, followed by the value
            (``"miss "`` -> ``miss 0.3``).
        acts_on: What it changes in a world (the docs' list).
        high: The largest value allowed (None: no bound); the smallest is 0.
        below_high: The bound ``high`` itself is excluded.
        choices: The words a word-valued knob takes (empty: a number).
        sweep: The values the default sweep tries, each on its own.
        needs: Another knob that must be off its default for this one to mean
            anything (a rate of events of a kind needs the kind).

    Raises:
        ValueError: If the name or help is empty, or the default is not a
            value the knob takes.

    >>> KNOB["miss"].flag, KNOB["miss"].check(0.3), KNOB["disturb"].check("swap")
    ('--miss', 0.3, 'swap')
    """

    name: str
    default: Value
    help: str
    metavar: str
    label: str
    acts_on: str
    high: float | None = None
    below_high: bool = False
    choices: tuple[str, ...] = ()
    sweep: tuple[Value, ...] = ()
    needs: str | None = None

    def __post_init__(self) -> None:
        if not self.name or not self.help or not self.acts_on:
            raise ValueError("a knob needs a name, a help line and what it acts on")
        if self.check(self.default) != self.default:
            raise ValueError(
                f"{self.name}: the default {self.default!r} is not a value"
            )
        for value in self.sweep:
            self.check(value)

    @property
    def flag(self) -> str:
        """Return the command-line flag (``--noise-scale``)."""
        return "--" + self.name.replace("_", "-")

    @property
    def type(self) -> type:
        """Return the type of the flag's value (``str`` or ``float``)."""
        return str if self.choices else float

    def check(self, value: object) -> Value:
        """Return ``value`` as this knob takes it (a float, or one of its words).

        Raises:
            ValueError: If it is not a value of this knob, naming the knob.

        >>> KNOB["detection_failure"].check(1.0)
        Traceback (most recent call last):
        ...
        ValueError: detection_failure must be in [0, 1), got 1.0
        """
        if self.choices:
            if value not in self.choices:
                raise ValueError(
                    f"{self.name} must be one of {', '.join(self.choices)}, "
                    f"got {value!r}"
                )
            return str(value)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{self.name} must be a number, got {value!r}")
        number = float(value)
        if not math.isfinite(number) or number < 0.0:
            raise ValueError(f"{self.name} must be finite and >= 0, got {value}")
        if self.high is not None and (
            number > self.high or (self.below_high and number == self.high)
        ):
            bracket = ")" if self.below_high else "]"
            raise ValueError(
                f"{self.name} must be in [0, {self.high:g}{bracket}, got {value}"
            )
        return number

    def bounds(self) -> str:
        """Return the values the knob takes, in words (for ``--help``).

        >>> KNOB["miss"].bounds(), KNOB["detection_failure"].bounds()
        ('in [0, 1]', 'in [0, 1)')
        >>> KNOB["disturb"].bounds()
        'one of none, swap, move, remove'
        """
        if self.choices:
            return f"one of {', '.join(self.choices)}"
        interval = self.interval()
        return ">= 0" if interval is None else f"in {interval}"

    def interval(self) -> str | None:
        """Return a bounded number knob's values as an interval, else None.

        >>> KNOB["detection_failure"].interval(), KNOB["disturb"].interval()
        ('[0, 1)', None)
        """
        if self.choices or self.high is None:
            return None
        return f"[0, {self.high:g}{')' if self.below_high else ']'}"

    def text(self, value: Value) -> str:
        """Return a value as flags and labels write it (no needless ``.0``).

        >>> KNOB["noise_scale"].text(2.0), KNOB["miss"].text(0.3)
        ('2', '0.3')
        """
        return value if isinstance(value, str) else f"{value:g}"


#: What a disturbance does, by kind (the ``disturb`` knob's words).
DISTURBANCES = ("none", "swap", "move", "remove")

#: Every fault knob, in the order of flags, rows and tables.
KNOBS: tuple[Knob, ...] = (
    Knob(
        "noise_scale",
        1.0,
        "every sensor's σ times K (cameras, odometry, nose)",
        "K",
        "noise ×",
        "head and hand camera attribute and position noise (the percept's "
        "`position_cov` says the scaled variance), odometry, the user's push, "
        "the nose (every deviation)",
        high=100.0,  # beyond it the nose's readings overflow
        sweep=(2.0, 3.0, 4.0),
    ),
    Knob(
        "miss",
        0.0,
        "chance that an object in view yields no percept, per image",
        "P",
        "miss ",
        "head camera: each object in view is missed with probability P",
        high=1.0,
        sweep=(0.1, 0.3),
    ),
    Knob(
        "detection_failure",
        0.0,
        "chance that a head-camera acquisition fails (retried)",
        "P",
        "failure ",
        "head camera: a whole acquisition returns nothing (counted in "
        "`counters.failed`)",
        high=1.0,
        below_high=True,
        sweep=(0.2,),
    ),
    Knob(
        "false_positives",
        0.0,
        "mean spurious percepts per head-camera image (Poisson)",
        "R",
        "false positives ",
        "head camera: a Poisson(R) number of spurious regions per image, of the "
        "requested class",
        high=100.0,  # beyond it an image takes seconds and holds nothing else
        sweep=(1.0,),
    ),
    Knob(
        "confusion",
        0.0,
        "chance that an object of another class fires the detector, per image",
        "P",
        "confusion ",
        "head camera segmentation: an object of another class is reported as "
        "one of the requested class",
        high=1.0,
    ),
    Knob(
        "merge",
        0.0,
        "chance that two adjacent look-alikes merge into one region, per image",
        "P",
        "merge ",
        "head camera segmentation: two look-alikes at most 3 px apart become "
        "one region",
        high=1.0,
    ),
    Knob(
        "split",
        0.0,
        "chance that an occluder splits an object's region in two, per image",
        "P",
        "split ",
        "head camera segmentation: a vertical strip hides part of an object "
        "and leaves two regions of it",
        high=1.0,
    ),
    Knob(
        "disturb",
        "none",
        "a person changes the world unseen: swap look-alikes, move or remove an object",
        "KIND",
        "disturb ",
        "the scene: a person swaps two look-alikes, moves an object (5 cm to "
        "1 m) or takes one away, while the robot's head camera does not see "
        "it (worlds/disturbances.py)",
        choices=DISTURBANCES,
        sweep=("swap", "move", "remove"),
    ),
    Knob(
        "disturb_rate",
        1.0,
        "mean disturbances per run (Poisson; needs --disturb)",
        "R",
        "rate ",
        "the scene: the mean number of disturbances in a run",
        high=100.0,
        needs="disturb",
    ),
)

#: Knob name -> its entry.
KNOB: Mapping[str, Knob] = {k.name: k for k in KNOBS}

#: Every knob's default.
DEFAULTS: Mapping[str, Value] = {k.name: k.default for k in KNOBS}


def check(values: Mapping[str, object]) -> dict[str, Value]:
    """Return every knob's value: the given ones checked, the others default.

    Raises:
        ValueError: For an unknown knob, a value out of range, or a knob set
            while the knob it needs is off.

    >>> check({"miss": 0.3})["miss"], check({})["disturb"]
    (0.3, 'none')
    >>> check({"disturb_rate": 2.0})
    Traceback (most recent call last):
    ...
    ValueError: disturb_rate (--disturb-rate) needs disturb (--disturb) to be set
    """
    unknown = sorted(set(values) - set(KNOB))
    if unknown:
        raise ValueError(
            f"unknown fault knobs {unknown}; the knobs are {', '.join(KNOB)}"
        )
    out = {k.name: k.check(values.get(k.name, k.default)) for k in KNOBS}
    for knob in KNOBS:
        if knob.needs is not None and out[knob.name] != knob.default:
            if out[knob.needs] == KNOB[knob.needs].default:
                raise ValueError(
                    f"{knob.name} ({knob.flag}) needs {knob.needs} "
                    f"({KNOB[knob.needs].flag}) to be set"
                )
    return out


S = TypeVar("S", bound="Settings")


class Settings:
    """A value of every knob (all at their defaults unless named); immutable.

    ``Settings(miss=0.3)`` sets the knobs named (checked by :func:`check`) and
    leaves the others at their defaults; a knob reads as an attribute
    (``settings.miss``). The worlds' :class:`worlds.faults.Faults` and the
    sweep's conditions are such values.

    Raises:
        ValueError: As :func:`check`.

    >>> Settings(noise_scale=2, disturb="swap")
    Settings(noise_scale=2.0, disturb='swap')
    >>> Settings(miss=0.3) == Settings(miss=0.3, disturb="none"), Settings().miss
    (True, 0.0)
    """

    __slots__ = ("_values",)
    _values: tuple[tuple[str, Value], ...]

    def __init__(self, **values: Any) -> None:
        object.__setattr__(self, "_values", tuple(check(values).items()))

    def __getattr__(self, name: str) -> Any:
        """Return the value of knob ``name``."""
        if name in KNOB:
            return dict(self._values)[name]
        raise AttributeError(f"{type(self).__name__} has no knob {name!r}")

    def __setattr__(self, name: str, value: object) -> None:
        """Refuse: settings are immutable (see :meth:`replace`)."""
        raise AttributeError(f"{type(self).__name__} is immutable; use replace()")

    def __eq__(self, other: object) -> bool:
        """Return True for the same class and the same value of every knob."""
        return (
            isinstance(other, Settings)
            and type(other) is type(self)
            and self._values == other._values
        )

    def __hash__(self) -> int:
        """Hash the knob values."""
        return hash(self._values)

    def __repr__(self) -> str:
        """Return the constructor call with the knobs off their defaults."""
        changed = ", ".join(f"{k}={v!r}" for k, v in self.changed().items())
        return f"{type(self).__name__}({changed})"

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as the class and the knobs off their defaults."""
        return (_rebuild, (type(self), self.changed()))

    def values(self) -> dict[str, Value]:
        """Return knob -> value, every knob in table order."""
        return dict(self._values)

    def changed(self) -> dict[str, Value]:
        """Return the knobs off their defaults."""
        return {k: v for k, v in self._values if v != DEFAULTS[k]}

    def replace(self: S, **changes: Any) -> S:
        """Return a copy with the knobs named set anew (checked again)."""
        return type(self)(**{**self.changed(), **changes})

    @property
    def default(self) -> bool:
        """Return True if every knob is at its default (nothing changes)."""
        return not self.changed()


def _rebuild(cls: type[S], changed: dict[str, Value]) -> S:
    """Return the settings of class ``cls`` with the knobs ``changed`` (pickling)."""
    return cls(**changed)


def markdown() -> str:
    """Return the docs' list of knobs: one table row each.

    >>> markdown().splitlines()[2].startswith("| `noise_scale` | `--noise-scale K`")
    True
    """
    lines = [
        "| knob | flag | default | values | what it changes |",
        "|---|---|---|---|---|",
    ]
    for k in KNOBS:
        values = " / ".join(k.choices) if k.choices else k.interval() or "≥ 0"
        lines.append(
            f"| `{k.name}` | `{k.flag} {k.metavar}` | {k.text(k.default)} | "
            f"{values} | {k.acts_on} |"
        )
    return "\n".join(lines)
