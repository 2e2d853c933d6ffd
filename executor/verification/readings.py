"""How many readings of a noisy sensor decide a verdict, and skills that read so.

One reading of a noisy sensor is not evidence enough to ground a definite
description (a noisy nose reads chocolate as coffee now and then), nor to
exclude a candidate. :func:`sequential_verdict` decides once one verdict leads
the other by :data:`READINGS` readings (readings the sensor cannot judge count
for neither), at most :data:`MAX_READINGS`. :func:`agreeing` wraps a sensing
skill so that it decides only so (the sensing steps of a disambiguation
sub-plan); :func:`recording` wraps one so that every reading is also written to
a :class:`~executor.verification.comparison.ReadingLog`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import replace

from executor.skills.binding import split_atom
from executor.skills.contract import Skill, SkillCall, SkillContext, SkillResult
from executor.verification.comparison import ReadingLog, band_of, mean_agrees

#: The lead a verdict's readings must have over the other verdict's (a
#: sequential probability-ratio test under a symmetric error rate e: a wrong
#: verdict has odds (e / (1 - e))^READINGS, the bound of three agreeing
#: readings in a row; readings the sensor cannot judge count for neither).
READINGS = 3


#: Readings a sensing step takes at most before it gives up undecided.
MAX_READINGS = 3 * READINGS


def sequential_verdict(
    readings: Sequence[Hashable | None], lead: int = READINGS
) -> Hashable | None:
    """Return the verdict the readings decide, or None while they do not.

    Unknown readings (None) are ignored; a verdict is decided once its count
    exceeds every other verdict's by ``lead``.

    >>> sequential_verdict([None, True, True, None, True, True, None, None, True])
    True
    >>> sequential_verdict([True, False, True, True]) is None
    True
    >>> sequential_verdict([False, None, False, False])
    False
    """
    counts = Counter(r for r in readings if r is not None)
    if not counts:
        return None
    (best, n), *rest = counts.most_common()
    return best if n - (rest[0][1] if rest else 0) >= lead else None


def recording(skill: Skill, log: ReadingLog) -> Skill:
    """Return ``skill`` with every reading it takes also written to ``log``."""

    def run(ctx: SkillContext, call: SkillCall) -> SkillResult:
        result = skill.run(ctx, call)
        log.add(call.observes, result)
        return result

    return replace(skill, run=run)


def may_hold(votes: Sequence[bool | None]) -> bool:
    """Return True if the readings left could still decide that the predicate holds.

    >>> may_hold([False, False]), may_hold([False, False, False, False, None])
    (True, False)
    """
    left = MAX_READINGS - len(votes)
    return votes.count(True) + left - votes.count(False) >= READINGS


def agreeing(skill: Skill, log: ReadingLog | None = None) -> Skill:
    """Return ``skill`` deciding only when :func:`sequential_verdict` decides.

    For the sensing steps of a disambiguation sub-plan: one reading of a noisy
    sensor is not evidence enough to single out the referent of a definite
    description (one smell can pick the chocolate at noise x2), and neither is it
    enough to exclude a candidate (which singles out the other). The wrapped
    skill reads until one verdict leads the other by :data:`READINGS` readings,
    readings it cannot judge ignored, and the mean degree of the readings agrees
    (:func:`executor.verification.comparison.mean_agrees`), at most :data:`MAX_READINGS`
    times; readings
    that never decide fail the step, naming them. So do readings that smell
    nothing there (clean air) outnumbering the others by :data:`READINGS`: the
    result then says so (``nothing``). Every reading goes to ``log``, if given,
    and where the observed object's anchor placed it (``ReadingLog.places``).
    """

    def run(ctx: SkillContext, call: SkillCall) -> SkillResult:
        readings: list[Mapping[str, bool] | None] = []
        unmeasured = ""
        local = ReadingLog()
        if log is not None:
            for atom in call.observes:
                args = split_atom(atom)[1]
                anchor = call.anchors.get(args[-1]) if args else None
                log.sensed_at(
                    atom,
                    None if anchor is None else anchor.position,
                    ctx.world.time,
                )
        while len(readings) < MAX_READINGS:
            result = skill.run(ctx, call)
            if result.moved or result.manipulated or result.replaced:
                return result  # not a reading that can be repeated in place
            for record in (local, log):
                if record is not None:
                    record.add(call.observes, result)
            if not result.success:
                unmeasured = result.message
            readings.append(dict(result.observations) if result.success else None)
            verdict = sequential_verdict(
                [None if r is None else tuple(sorted(r.items())) for r in readings]
            )
            if isinstance(verdict, tuple) and all(
                mean_agrees(local.degrees.get(a, []), v, band_of(ctx.table, a))
                for a, v in verdict
            ):
                return replace(result, observations=dict(verdict))
            if call.observes and all(local.vacant(a) for a in call.observes):
                return SkillResult(
                    False,
                    f"{call.name} {' '.join(call.args)}: nothing to sense there in "
                    f"{len(readings)} readings ({seen_text(readings)})",
                    nothing=True,
                )
        why = f"; {unmeasured}" if unmeasured else ""
        return SkillResult(
            False,
            f"{call.name} {' '.join(call.args)}: no verdict ahead by {READINGS} "
            f"in {len(readings)} readings ({seen_text(readings)}){why}",
        )

    return replace(skill, run=run)


def seen_text(readings: Sequence[Mapping[str, bool] | None]) -> str:
    """Return readings as ``?, T, F`` (one letter per atom, ``?``: unknown).

    >>> seen_text([None, {"coffee k0": True}, {"coffee k0": False}])
    '?, T, F'
    """
    return ", ".join(
        "?" if r is None else "/".join("T" if v else "F" for v in r.values())
        for r in readings
    )
