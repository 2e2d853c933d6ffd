"""Symbolic descriptions: the predicates the symbol system predicates of a symbol.

Seed 001, Section 3.1: "the symbolic description σ of a symbol is a set of predicates",
e.g. ``{suitcase, small, black}``. Section 5.2 distinguishes *definite* descriptions
("the cup of coffee": exactly one object is meant, two plausible candidates are an
ambiguity to resolve) from *indefinite* ones ("a cup": any good candidate will do).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from anchoring.predicates import Grounding, PredicateGrounding


@dataclass(frozen=True, slots=True)
class SymbolicDescription:
    """A set of unary predicates, definite or indefinite, for one object type.

    Attributes:
        predicates: The predicates, e.g. ``frozenset({"suitcase", "small", "black"})``.
        definite: True for "the ...", False for "a ...".
        object_type: The context used to pick context-dependent groundings (e.g.
            ``"wine"`` for ``red``), or None for the default groundings.
    """

    predicates: frozenset[str]
    definite: bool = True
    object_type: str | None = None

    def __post_init__(self) -> None:
        if isinstance(self.predicates, str):
            raise TypeError("predicates must be a collection of names, not one string")
        predicates = frozenset(self.predicates)
        if not predicates:
            raise ValueError("a symbolic description needs at least one predicate")
        bad = sorted(repr(p) for p in predicates if not isinstance(p, str) or not p)
        if bad:
            raise ValueError(
                f"predicate names must be non-empty strings: {', '.join(bad)}"
            )
        if not isinstance(self.definite, bool):
            raise TypeError("definite must be a bool")
        if self.object_type is not None and not (
            isinstance(self.object_type, str) and self.object_type
        ):
            raise ValueError("object_type must be a non-empty name or None")
        object.__setattr__(self, "predicates", predicates)

    def groundings(self, grounding: Grounding) -> dict[str, PredicateGrounding]:
        """Return the grounding of every predicate, in sorted predicate order.

        Raises:
            UnknownPredicateError: Naming the first predicate with no grounding.
        """
        return {
            p: grounding.lookup(p, self.object_type) for p in sorted(self.predicates)
        }

    def attributes(self, grounding: Grounding) -> frozenset[str]:
        """Return the attributes a percept must carry to decide every predicate."""
        return frozenset(g.attribute for g in self.groundings(grounding).values())

    def with_predicates(self, *added: str) -> SymbolicDescription:
        """Return a description with more predicates (after hypothetical reasoning)."""
        return SymbolicDescription(
            self.predicates | set(added), self.definite, self.object_type
        )

    def __str__(self) -> str:
        article = "the" if self.definite else "a"
        return f"{article} {{{', '.join(sorted(self.predicates))}}}"


def the(*predicates: str, object_type: str | None = None) -> SymbolicDescription:
    """Return a definite description.

    >>> str(the("cup", "coffee"))
    'the {coffee, cup}'
    """
    return SymbolicDescription(frozenset(predicates), True, object_type)


def a(*predicates: str, object_type: str | None = None) -> SymbolicDescription:
    """Return an indefinite description.

    >>> a("cup").definite
    False
    """
    return SymbolicDescription(frozenset(predicates), False, object_type)


def describe(
    predicates: Iterable[str], *, definite: bool = True, object_type: str | None = None
) -> SymbolicDescription:
    """Return a description from any iterable of predicate names."""
    return SymbolicDescription(frozenset(predicates), definite, object_type)
