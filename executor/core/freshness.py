"""Beliefs about identity and place have an age: when to establish them again.

An identity sensed (the cup that smelled of coffee) is evidence of the object
at that place, at that time. :class:`Freshness` keeps, through the robot's own
images (:class:`executor.resolution.unseen.Unseen`, fed by a watched
world port), when each anchored object may have changed unseen, and says when
evidence no longer holds:

* a symbol whose identity was sensed, and that was out of the robot's sight
  together with a look-alike since, may have been swapped (:meth:`stale`);
* a target a committing skill found not there (a grasp that saw nothing), not
  seen in a fresh image since, may have been moved or taken away.

Either way the executor establishes the identity again before it acts on it
(:meth:`forget`: the next resolution runs Find and the grounding phases, as the
first did), instead of acting on the old evidence or repeating a failed call.
Each such re-check is counted (``verification.rechecks``); its images and steps
are verification's, counted apart from the plan's.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping

import numpy as np

import anchoring
from executor.core.state import RunState
from executor.port import WorldPort
from executor.resolution.places import SAME_PLACE
from executor.resolution.priors import Expected
from executor.resolution.resolver import Resolver
from executor.resolution.unseen import Unseen, Watch, glance, look_alikes
from executor.skills.binding import split_atom
from executor.skills.contract import Skill
from executor.trace import Trace


class Freshness:
    """The age of one run's identities, and their re-establishing.

    Args:
        state: The run's state (its evidence times, verification, missing).
        trace: Where each re-check is recorded.
        skills: The run's skills (what they sense tells look-alikes apart).
        map_symbols: Symbols anchored to map coordinates (never perceived).
        resolver: Returns the run's resolver (built after the watched port).
    """

    def __init__(
        self,
        state: RunState,
        trace: Trace,
        skills: Mapping[str, Skill],
        map_symbols: Mapping[str, object],
        resolver: Callable[[], Resolver],
    ) -> None:
        self.unseen = Unseen()
        self._state = state
        self._trace = trace
        self._sensed = frozenset().union(*(s.senses for s in skills.values()))
        self._map_symbols = map_symbols
        self._resolver = resolver

    def watch(self, world: WorldPort) -> Watch:
        """Return ``world`` watched: what each image showed, each boundary."""
        return Watch(world, self.unseen, self.anchored, self.alike, self.unfound)

    def anchored(self) -> dict[str, tuple[str, np.ndarray | None]]:
        """Return symbol -> (class, believed planar position) of the objects placed.

        Every anchor at its estimate, and every symbol not anchored yet that
        the world model places on a place of its own (:func:`own_places`): a
        look-alike the robot has not found yet may be swapped with one it has.
        """
        resolver = self._resolver()
        types = resolver.table.types
        placed = {
            s: (
                types.get(s, ""),
                None if a.position is None else np.asarray(a.position[:2], float),
            )
            for s, a in resolver.manager.anchors.items()
            if s not in self._map_symbols
        }
        expected = {
            s: (types.get(s, ""), e)
            for s, e in resolver.expected.items()
            if s not in self._map_symbols
        }
        placed.update(own_places(expected, placed))
        return placed

    def unfound(
        self, anchored: Mapping[str, tuple[str, np.ndarray | None]]
    ) -> dict[str, int]:
        """Return symbol -> how many look-alikes of it no anchor places yet.

        The world model's objects of a class, less the places its anchored
        symbols stand on (symbols within
        :data:`~executor.resolution.places.SAME_PLACE` of each other are one
        object), are objects the robot has not found yet; as many of them as
        share a symbol's glance predicates (:func:`glance`) with no place of
        their own (two cups expected on one table) may stand anywhere unseen.
        """
        resolver = self._resolver()
        table = resolver.table
        objects = [s for s in resolver.expected if s not in self._map_symbols]
        known = Counter(table.types.get(s, "") for s in objects)
        unplaced = Counter(
            (table.types.get(s, ""), glance(table, s, self._sensed))
            for s in objects
            if s not in anchored
        )
        places: dict[str, list[np.ndarray]] = {}
        for category, where in anchored.values():
            seen = places.setdefault(category, [])
            if where is not None and all(
                float(np.hypot(*(where - q))) >= SAME_PLACE for q in seen
            ):
                seen.append(where)
        out: dict[str, int] = {}
        for symbol, (category, where) in anchored.items():
            if where is None:
                continue
            alike = unplaced[(category, glance(table, symbol, self._sensed))]
            count = min(known[category] - len(places[category]), alike)
            if count > 0:
                out[symbol] = count
        return out

    def alike(self, first: str, second: str) -> bool:
        """Return True if two anchored symbols are look-alikes on two places."""
        test = look_alikes(self._resolver().table, self._sensed, self.anchored())
        return test(first, second)

    def identified(self, symbol: str, began: float) -> None:
        """Note that sensing from ``began`` on established ``symbol``'s identity.

        The candidates it was told from share its times: a swap among them
        since then is a swap of the object ``symbol`` denotes.
        """
        self._state.evidence[symbol] = began
        for other in self._candidates_of(symbol):
            self.unseen.alias(symbol, other)

    def _candidates_of(self, symbol: str) -> list[str]:
        """Return the candidate symbols anchored while ``symbol`` was told apart."""
        return [
            other
            for other in self._resolver().manager.anchors
            if other.startswith((f"{symbol}-k", f"{symbol}-h"))
        ]

    def stale(self, symbol: str) -> bool:
        """Return True if ``symbol``'s identity may have changed since it was sensed."""
        since = self._state.evidence.get(symbol)
        return since is not None and self.unseen.identity_unsure_since(symbol, since)

    def lost(self, symbol: str, anchor: anchoring.Anchor) -> str | None:
        """Return why ``symbol``'s anchor may not be acted on, or None if it may."""
        if self.stale(symbol):
            return (
                f"{symbol} and a look-alike were out of sight together since its "
                "identity was sensed"
            )
        missing = self._state.missing
        if symbol in missing and anchor.status is anchoring.AnchorStatus.PREDICTED:
            return f"{symbol} was not where a skill looked for it, nor seen since"
        missing.discard(symbol)
        return None

    def not_there(
        self, anchors: Mapping[str, anchoring.Anchor], time: float, why: str
    ) -> None:
        """After a failed skill that acted on its targets: look for them anew.

        The targets are not where their anchors say (the grasp closed on
        nothing): each is made obsolete and may have moved, so the next use
        reacquires it from a fresh image, at the place where it was sensed, and
        finds it anew if it is not seen.
        """
        resolver = self._resolver()
        for symbol in anchors:
            if symbol in self._state.held:
                continue
            self.unseen.moved_now(symbol, time)
            self._state.missing.add(symbol)
            resolver.invalidate(symbol, f"a skill found it not there: {why}")

    def forget(self, symbol: str, time: float, why: str) -> None:
        """Find ``symbol`` anew: what established its identity no longer holds.

        Its verification, the atoms sensed or inferred of it and its sensed
        place go; the next resolution runs Find (and the phases) as the first
        did. The candidates it was told from claim no place any more (their
        objects may have moved as well), so that Find sees every object in view
        again. Counted in ``verification.rechecks``.
        """
        verification = self._state.verification
        verification.verified.discard(symbol)
        verification.failed.pop(symbol, None)
        for atoms in (
            verification.inferred,
            verification.compared,
            verification.assumed,
        ):
            atoms -= {a for a in atoms if split_atom(a)[1] == (symbol,)}
        observations = self._state.observations
        for atom in [a for a in observations if split_atom(a)[1] == (symbol,)]:
            observations.pop(atom, None)
        self._state.evidence.pop(symbol, None)
        resolver = self._resolver()
        for candidate in self._candidates_of(symbol):
            resolver.release(candidate)
        resolver.refind(symbol)
        verification.recheck()
        self._trace.emit("recheck", time, symbol=symbol, why=why)


#: An anchor this many standard deviations of a symbol's expected position from
#: it may be that symbol's object (found under another name).
OCCUPIED_SIGMAS = 3.0


def own_places(
    expected: Mapping[str, tuple[str, Expected]],
    anchored: Mapping[str, tuple[str, np.ndarray | None]],
) -> dict[str, tuple[str, np.ndarray]]:
    """Return the symbols not anchored yet that stand on a place of their own.

    A symbol qualifies when the world model expects it where it expects no
    other object of its class (within
    :data:`~executor.resolution.places.SAME_PLACE`: two cups expected on one
    table are not told apart by it), and no anchor of its class lies within
    :data:`OCCUPIED_SIGMAS` of that place (it may be that anchor's object).

    >>> cup = lambda x: ("cup", Expected.of((x, 0.0)))
    >>> seen = {"k": ("cup", np.array([5.0, 0.1]))}
    >>> sorted(own_places({"a": cup(1.0), "b": cup(3.0), "c": cup(3.05), "d": cup(5.0)}, seen))
    ['a']
    """
    out: dict[str, tuple[str, np.ndarray]] = {}
    for symbol, (category, place) in expected.items():
        if symbol in anchored:
            continue
        mean = np.asarray(place.mean, float)
        shared = any(
            other != symbol
            and c == category
            and float(np.hypot(*(np.asarray(e.mean, float) - mean))) < SAME_PLACE
            for other, (c, e) in expected.items()
        )
        occupied = any(
            c == category
            and where is not None
            and float(np.hypot(*(where - mean))) < OCCUPIED_SIGMAS * place.sigma
            for c, where in anchored.values()
        )
        if not shared and not occupied:
            out[symbol] = (category, mean)
    return out
