"""The scenario's plain-data tables converted to anchoring's types, in one place.

A world ships its predicate grounding as ``type -> predicate -> {"attribute",
"membership", "params"[, "period"]}`` and its symbolic descriptions as ``symbol ->
{"type", "predicates"}`` (see ``worlds/README.md``). Membership kinds are registered
in :data:`MEMBERSHIPS`; an unknown kind is an error naming the predicate.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

import anchoring
from executor.percepts import VectorAttribute


class SymbolTableError(ValueError):
    """A grounding or description table that cannot be converted."""


@dataclass(frozen=True, slots=True)
class SymbolTable:
    """Everything the executor knows of the symbols of one scenario.

    Attributes:
        grounding: The predicate grounding relation g.
        descriptions: Symbol -> symbolic description.
        types: Symbol -> object type (also for symbols with an empty description).
        vectors: Vector attributes the percept adapter must assemble.
    """

    grounding: anchoring.Grounding
    descriptions: Mapping[str, anchoring.SymbolicDescription]
    types: Mapping[str, str]
    vectors: tuple[VectorAttribute, ...] = field(default=())

    def __post_init__(self) -> None:
        missing = sorted(set(self.descriptions) - set(self.types))
        if missing:
            raise SymbolTableError(f"symbols without a type: {', '.join(missing)}")

    def description(self, symbol: str) -> anchoring.SymbolicDescription:
        """Return the description of ``symbol``.

        Raises:
            SymbolTableError: If the symbol has no (non-empty) symbolic description.
        """
        found = self.descriptions.get(symbol)
        if found is None:
            raise SymbolTableError(f"object {symbol!r} has no symbolic description")
        return found

    def with_symbol(
        self, symbol: str, description: anchoring.SymbolicDescription
    ) -> SymbolTable:
        """Return a table that also describes ``symbol`` (a sub-problem's candidate)."""
        if description.object_type is None:
            raise SymbolTableError(f"description of {symbol!r} needs an object type")
        return SymbolTable(
            self.grounding,
            {**self.descriptions, symbol: description},
            {**self.types, symbol: description.object_type},
            self.vectors,
        )


def _trapezoid(predicate: str, params: object, entry: Mapping) -> anchoring.Trapezoid:
    a, b, c, d = _floats(predicate, params, 4)
    return anchoring.Trapezoid(a, b, c, d, entry.get("period"))


def _flag(predicate: str, params: object, entry: Mapping) -> anchoring.Trapezoid:
    # A 1/0 flag is true at and above the threshold: a step up to 1, flat after.
    (threshold,) = _floats(predicate, params, 1)
    return anchoring.Trapezoid(threshold, threshold, 1.0, 1.0)


def _prototype(predicate: str, params: object, entry: Mapping) -> anchoring.Gaussian:
    if not isinstance(params, Mapping) or not {"prototype", "sd"} <= set(params):
        raise SymbolTableError(
            f"predicate {predicate!r}: a prototype needs 'prototype' and 'sd'"
        )
    prototype = np.asarray(params["prototype"], dtype=float)
    norm = float(np.linalg.norm(prototype))
    if prototype.ndim != 1 or norm == 0.0:
        raise SymbolTableError(f"predicate {predicate!r}: prototype must be nonzero")
    # exp(-‖z‖p‖/‖z‖ - p‖² / 2sd²) = exp(-‖ẑ - p̂‖² / 2(sd/‖p‖)²): match the unit
    # reading ẑ to the unit prototype with the scaled width.
    return anchoring.Gaussian(tuple(prototype / norm), float(params["sd"]) / norm)


def _learned(
    predicate: str, params: object, entry: Mapping
) -> anchoring.SmellMembership:
    if not isinstance(params, Mapping) or not {"model", "class", "channels"} <= set(
        params
    ):
        raise SymbolTableError(
            f"predicate {predicate!r}: a learned grounding needs 'model', 'class' "
            "and 'channels'"
        )
    # A missing, corrupt or incompatible model raises, naming the file: never a
    # fall-back to a hand-written grounding.
    model = anchoring.load_smell_model(params["model"], tuple(params["channels"]))
    return anchoring.SmellMembership(model, str(params["class"]))


#: Membership kind -> builder(predicate, params, entry).
MEMBERSHIPS: dict[
    str, Callable[[str, object, Mapping], anchoring.predicates.Membership]
] = {
    "trapezoid": _trapezoid,
    "flag": _flag,
    "prototype": _prototype,
    "learned": _learned,
}

#: Membership kinds over a vector assembled from ``params["channels"]`` -> whether
#: the vector is scaled to unit length (a prototype compares profiles; a learned
#: model reads the raw reading).
VECTOR_KINDS: dict[str, bool] = {"prototype": True, "learned": False}


def _floats(predicate: str, params: object, n: int) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in params)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        values = ()
    if len(values) != n:
        raise SymbolTableError(
            f"predicate {predicate!r}: expected {n} numeric params, got {params!r}"
        )
    return values


def convert_grounding(
    table: Mapping[str, Mapping[str, Mapping[str, object]]],
) -> tuple[anchoring.Grounding, tuple[VectorAttribute, ...]]:
    """Return the grounding relation of a world's table, and its vector attributes.

    Each predicate is registered for its object type (context dependence: "small" for
    a suitcase is not "small" for a cup).

    Raises:
        SymbolTableError: On an unknown membership kind or malformed parameters.
    """
    grounding = anchoring.Grounding()
    vectors: dict[str, VectorAttribute] = {}
    for object_type, predicates in table.items():
        for predicate, entry in predicates.items():
            kind = entry.get("membership")
            builder = MEMBERSHIPS.get(str(kind))
            if builder is None:
                raise SymbolTableError(
                    f"predicate {predicate!r} of {object_type!r}: unknown membership "
                    f"{kind!r}; known: {sorted(MEMBERSHIPS)}"
                )
            attribute = entry.get("attribute")
            if not isinstance(attribute, str) or not attribute:
                raise SymbolTableError(
                    f"predicate {predicate!r} of {object_type!r} names no attribute"
                )
            params = entry.get("params")
            try:
                membership = builder(predicate, params, entry)
            except ValueError as error:
                raise SymbolTableError(
                    f"predicate {predicate!r} of {object_type!r}: {error}"
                ) from None
            if kind in VECTOR_KINDS:
                channels = tuple(params.get("channels", ()))  # type: ignore[attr-defined]
                vector = VectorAttribute(attribute, channels, VECTOR_KINDS[kind])
                if vectors.setdefault(attribute, vector) != vector:
                    raise SymbolTableError(
                        f"attribute {attribute!r} is built from different channels"
                    )
            grounding.register(
                predicate,
                anchoring.PredicateGrounding(attribute, membership),
                object_type,
            )
    return grounding, tuple(vectors.values())


def convert_descriptions(
    table: Mapping[str, Mapping[str, object]],
) -> tuple[dict[str, anchoring.SymbolicDescription], dict[str, str]]:
    """Return symbol -> description and symbol -> type of a world's table.

    A description shared word for word by several symbols cannot single one object
    out (the world model itself cannot tell them apart: suitcases b and c are both
    "small, black"), so it is indefinite: any matching object not anchored to another
    symbol will do. A unique description is definite. Symbols with no predicates
    get a type but no description.

    Raises:
        SymbolTableError: On an entry without a type or with a malformed predicate set.
    """
    types: dict[str, str] = {}
    predicates: dict[str, frozenset[str]] = {}
    for symbol, entry in table.items():
        object_type = entry.get("type")
        if not isinstance(object_type, str) or not object_type:
            raise SymbolTableError(f"symbol {symbol!r} has no type")
        types[symbol] = object_type
        names = entry.get("predicates", frozenset())
        if isinstance(names, str):
            raise SymbolTableError(f"predicates of {symbol!r} must be a set of names")
        if names:
            predicates[symbol] = frozenset(names)  # type: ignore[call-overload]
    shared = {
        s
        for s, p in predicates.items()
        if sum((q == p and types[t] == types[s]) for t, q in predicates.items()) > 1
    }
    descriptions = {
        s: anchoring.describe(p, definite=s not in shared, object_type=types[s])
        for s, p in predicates.items()
    }
    return descriptions, types


def symbol_table(
    grounding: Mapping[str, Mapping[str, Mapping[str, object]]],
    descriptions: Mapping[str, Mapping[str, object]],
) -> SymbolTable:
    """Return the :class:`SymbolTable` of a scenario's two plain-data tables.

    Raises:
        SymbolTableError: If a table is malformed or a description uses a predicate
            with no grounding for its type.
    """
    relation, vectors = convert_grounding(grounding)
    described, types = convert_descriptions(descriptions)
    for symbol, description in described.items():
        try:
            description.groundings(relation)
        except anchoring.UnknownPredicateError as error:
            raise SymbolTableError(f"description of {symbol!r}: {error}") from None
    return SymbolTable(relation, described, types, vectors)


def map_anchor(symbol: str, xy: tuple[float, float], now: float) -> anchoring.Anchor:
    """Return the anchor of a map symbol: grounded at ``xy``, exact, never perceived."""
    x, y = xy
    return anchoring.Anchor(
        symbol=symbol,
        description=anchoring.describe(("place",), object_type="node"),
        percept=None,
        signature={},
        state=anchoring.SpatialState(
            np.array([x, y, 0.0, 0.0, 0.0, 0.0]), np.zeros((6, 6))
        ),
        time=now,
        time_grounded=now,
        status=anchoring.AnchorStatus.GROUNDED,
        accuracy=1.0,
    )
