"""What the command line accepts: bounded values checked as they are parsed.

A flag's ``type=`` is a :class:`Number` (or one of the helpers below): it turns the
text into an ``int`` or a ``float``, refuses a value outside its documented bounds at
once, before anything is imported or simulated (argparse then says ``argument
--carts: must be in 1..10, got 0`` and the CLI exits 2), and describes its bounds
for ``--help`` (:meth:`Number.bounds`). A run option a scenario declares names one,
and :func:`executor.runner.world_params` applies the same check to ``options=``
given in Python (:meth:`Number.check`).

:class:`Parser` is the CLI's argument parser: every usage error is one line.

>>> Number(int, 1, 10)("3")
3
>>> Number(int, 1, 10).bounds()
'in 1..10'
>>> seconds("2.5")
2.5
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NoReturn

from executor.errors import one_line
from planner.deadline import MAX_TIMEOUT


def flag_of(name: str) -> str:
    """Return the command-line flag of an option or knob name (``_`` as ``-``).

    >>> flag_of("noise_scale")
    '--noise-scale'
    """
    return "--" + name.replace("_", "-")

#: The longest time limit a flag accepts (s): the planner's, about 11.6 days.
MAX_SECONDS = MAX_TIMEOUT

#: The largest seed a flag accepts (the simulators' and NumPy's 32-bit range).
MAX_SEED = 2**32 - 1


class BadValue(argparse.ArgumentTypeError, ValueError):
    """A value out of its flag's bounds (argparse prints it; the API gets a ValueError)."""


@dataclass(frozen=True, slots=True)
class Number:
    """A number within bounds, as a flag's ``type=``.

    Attributes:
        kind: ``int`` or ``float``; a float is always finite (no ``nan``, ``inf``).
        low: The smallest value allowed, or None.
        high: The largest value allowed, or None.
        low_open: ``low`` itself is refused (``> low`` rather than ``>= low``).
        high_open: ``high`` itself is refused.

    Raises:
        ValueError: For another kind, or ``low`` above ``high``.

    >>> Number(float, 0, 1, high_open=True).bounds()
    'in [0, 1)'
    >>> Number(float, 0, low_open=True).bounds()
    '> 0'
    >>> Number(int, 1, 10).check(11)
    Traceback (most recent call last):
    ...
    executor.arguments.BadValue: must be in 1..10, got 11
    """

    kind: type = float
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def __post_init__(self) -> None:
        if self.kind not in (int, float):
            raise ValueError(f"a Number is an int or a float, got {self.kind!r}")
        if self.low is not None and self.high is not None and self.low > self.high:
            raise ValueError(f"low {self.low} is above high {self.high}")

    def __call__(self, text: str) -> int | float:
        """Parse ``text`` and check it (a flag's ``type=``).

        Raises:
            BadValue: If it is not a number of the kind, or out of bounds.
        """
        try:
            value = self.kind(text)
        except (TypeError, ValueError):
            what = "an integer" if self.kind is int else "a number"
            raise BadValue(f"expected {what}, got {_short(text)!r}") from None
        if isinstance(value, float) and not math.isfinite(value):  # 1e400 too
            raise BadValue(
                f"must be a finite number {self.bounds()}, got {_short(text)}"
            )
        return self.check(value)

    def check(self, value: int | float) -> int | float:
        """Return ``value`` if it is of the kind and within bounds.

        Raises:
            BadValue: Otherwise, saying the bounds.
        """
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise BadValue(f"expected a number, got {value!r}")
        if self.kind is int and not isinstance(value, int):
            raise BadValue(f"expected an integer, got {value!r}")
        if not math.isfinite(value):
            raise BadValue(f"must be a finite number {self.bounds()}, got {value}")
        low_ok = self.low is None or (
            value > self.low if self.low_open else value >= self.low
        )
        high_ok = self.high is None or (
            value < self.high if self.high_open else value <= self.high
        )
        if not (low_ok and high_ok):
            raise BadValue(f"must be {self.bounds()}, got {_plain(value)}")
        return self.kind(value)  # type: ignore[no-any-return]

    def bounds(self) -> str:
        """Return the bounds in words, for ``--help`` and messages."""
        low, high = self.low, self.high
        if low is not None and high is not None:
            if self.kind is int and not (self.low_open or self.high_open):
                return f"in {_plain(low)}..{_plain(high)}"
            left = "(" if self.low_open else "["
            right = ")" if self.high_open else "]"
            return f"in {left}{_plain(low)}, {_plain(high)}{right}"
        if low is not None:
            return f"{'>' if self.low_open else '>='} {_plain(low)}"
        if high is not None:
            return f"{'<' if self.high_open else '<='} {_plain(high)}"
        return "any number" if self.kind is float else "any integer"


def _plain(value: float) -> str:
    """Return a number as plain text (no ``np.float64``, no ``.0`` on integers).

    >>> _plain(20.0), _plain(0.25), _plain(1e300)
    ('20', '0.25', '1e+300')
    """
    value = float(value)
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return f"{value:g}"


def _short(text: str, limit: int = 40) -> str:
    """Return ``text`` cut to ``limit`` characters (a message stays one short line)."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


def count(low: int = 1, high: int | None = None) -> Number:
    """Return the type of a count flag: an integer in ``low..high``.

    >>> count(1, 20).bounds()
    'in 1..20'
    """
    return Number(int, low, high)


#: A time limit in seconds: > 0 and at most :data:`MAX_SECONDS`.
seconds = Number(float, 0.0, MAX_SECONDS, low_open=True)

#: A seed: an integer in 0..2**32-1.
seed = count(0, MAX_SEED)

#: A probability in [0, 1].
probability = Number(float, 0.0, 1.0)


def add_number(
    parser: argparse.ArgumentParser,
    flag: str,
    kind: Number,
    default: int | float | None,
    what: str,
    *,
    metavar: str = "N",
    shown_default: str | None = None,
    **more: object,
) -> None:
    """Add a bounded number flag whose ``--help`` says its bounds and default.

    Args:
        parser: The command's parser.
        flag: ``--seeds``.
        kind: Its type, whose bounds the help states.
        default: Its default (said in the help unless None).
        what: What it is, for the help (``seeds per cell``).
        metavar: Its placeholder.
        shown_default: The default in words, where ``default`` is None (``by
            size``).
        **more: Further ``add_argument`` keywords (``nargs``, ``dest``).

    >>> p = Parser(prog="x")
    >>> add_number(p, "--seeds", count(1, 9), 5, "seeds per cell")
    >>> p.parse_args(["--seeds", "3"]).seeds, p._actions[-1].help
    (3, 'seeds per cell, in 1..9 (default 5)')
    """
    if shown_default is None and default is not None:
        shown_default = _plain(default)
    said = "" if shown_default is None else f" (default {shown_default})"
    parser.add_argument(
        flag,
        type=kind,
        default=default,
        metavar=metavar,
        help=f"{what}, {kind.bounds()}{said}",
        **more,  # type: ignore[arg-type]
    )


def add_seed(parser: argparse.ArgumentParser, what: str = "seed") -> None:
    """Add ``--seed`` (default 0) whose ``--help`` says its bounds."""
    add_number(parser, "--seed", seed, 0, what)


def file_name(text: str) -> str:
    """Return ``text`` if it can name a file (a flag's ``type=``).

    >>> file_name("run.html")
    'run.html'

    Raises:
        BadValue: For an empty name or one with a NUL character.
    """
    if not text:
        raise BadValue("expected a file name, got ''")
    if "\0" in text:
        raise BadValue(f"a file name has no NUL character, got {_short(text)!r}")
    return text


@dataclass(frozen=True, slots=True)
class Choice:
    """One of a few names, as a flag's ``type=``.

    For options declared apart from their flag, where argparse's ``choices=``
    cannot be given.

    >>> Choice(("default", "seed"))("seed")
    'seed'
    >>> Choice(("default", "seed"))("x")
    Traceback (most recent call last):
    ...
    executor.arguments.BadValue: must be one of default, seed, got 'x'
    """

    names: tuple[str, ...]

    def __call__(self, text: str) -> str:
        """Return ``text`` if it is one of the names.

        Raises:
            BadValue: Otherwise, listing them.
        """
        return self.check(text)

    def check(self, value: object) -> str:
        """Return ``value`` if it is one of the names.

        Raises:
            BadValue: Otherwise, listing them.
        """
        if not isinstance(value, str) or value not in self.names:
            shown = _short(value) if isinstance(value, str) else value
            raise BadValue(f"must be one of {', '.join(self.names)}, got {shown!r}")
        return value

    def bounds(self) -> str:
        """Return the names, in words."""
        return f"one of {', '.join(self.names)}"


@dataclass(frozen=True, slots=True)
class Checked:
    """A value parsed as ``kind`` and checked by a function that owns its bounds.

    For a value whose rules live with its own record (a fault knob's
    ``worlds.knobs.Knob.check``): the check's ``ValueError`` is the flag's error.

    Attributes:
        kind: Parses the text (``float``, ``str``).
        check: Returns the value or raises ``ValueError`` saying why not.
        said: The bounds in words, for ``--help`` (``in [0, 1]``).

    >>> def rate(v):
    ...     if not 0 <= v <= 1:
    ...         raise ValueError(f"rate must be in [0, 1], got {v}")
    ...     return v
    >>> Checked(float, rate, "in [0, 1]")("0.5")
    0.5
    >>> Checked(float, rate, "in [0, 1]")("2")
    Traceback (most recent call last):
    ...
    executor.arguments.BadValue: rate must be in [0, 1], got 2.0
    """

    kind: Callable[[str], Any]
    check: Callable[[Any], Any]
    said: str

    def __call__(self, text: str) -> Any:
        """Parse and check ``text``.

        Raises:
            BadValue: If it does not parse, or the check refuses it.
        """
        try:
            value = self.kind(text)
        except (TypeError, ValueError):
            raise BadValue(
                f"expected a value {self.said}, got {_short(text)!r}"
            ) from None
        try:
            return self.check(value)
        except ValueError as error:
            raise BadValue(str(error)) from None

    def bounds(self) -> str:
        """Return the bounds in words."""
        return self.said


class Parser(argparse.ArgumentParser):
    """The CLI's argument parser: a usage error is one line on stderr, exit 2.

    The line names the command and the flag and points at ``--help``; the
    usage summary is left to ``--help``. A command or target left out beside
    a word that is none of the parser's options names that word too.
    """

    _words: list[str] = []

    def parse_known_args(  # type: ignore[override]
        self, args: Any = None, namespace: Any = None
    ) -> tuple[argparse.Namespace, list[str]]:
        """Parse as argparse does, keeping the words for :meth:`error`."""
        self._words = list(sys.argv[1:] if args is None else args)
        return super().parse_known_args(args, namespace)

    def parse_args(  # type: ignore[override]
        self, args: Any = None, namespace: Any = None
    ) -> argparse.Namespace:
        """Parse as argparse does; words left over are named, an empty one quoted."""
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            shown = " ".join(w if w and " " not in w else repr(w) for w in extras)
            self.error(f"unrecognized arguments: {shown}")
        return parsed

    def error(self, message: str) -> NoReturn:
        """Print ``PROG: error: MESSAGE (see PROG --help)`` and exit 2."""
        if message.startswith("the following arguments are required"):
            known = self._option_string_actions
            strange = [w for w in self._words if w.startswith("-") and w not in known]
            if strange:
                message += f" ({strange[0]} is no option of {self.prog})"
        message = one_line(message)
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")
