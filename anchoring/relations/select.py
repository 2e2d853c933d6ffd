"""Which object to detect (Section II-C of the relative-anchors paper), with fallback.

Given the objects the next task needs, every detectable object and technique is
scored by the Eq. 1 accuracy its detection would give the needed objects: the
technique's detection covariance is propagated through the relation net exactly as
re-anchoring would (the covariance does not depend on the detected value, only on the
geometry, taken from the object's last known pose). An option's score is its *worst*
needed object (every needed object must be accurate enough for the task); ties go to
the better average, then the symbol. If the best detection fails, the next best
option that still reaches the needed objects is tried.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from anchoring.accuracy import AccuracyRequirement
from anchoring.poses import GROUPS, PoseEstimate, Space, check_covariance
from anchoring.relations.errors import RelationError
from anchoring.relations.net import GroundReport, RelationNet
from anchoring.relations.reanchor import reanchor


@dataclass(frozen=True, slots=True, eq=False)
class DetectionTechnique:
    """A way to detect objects, with the covariance of its pose estimates.

    Attributes:
        name: e.g. ``"stereo-marker"`` or ``"colour-segmentation"``.
        cov: Detection covariance in the robot frame (3x3 SE(2) or 6x6 SE(3)).
    """

    name: str
    cov: np.ndarray

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("a detection technique needs a name")
        cov = np.asarray(self.cov, dtype=float)
        dims = {g.dim for g in GROUPS.values()}
        if cov.ndim != 2 or cov.shape[0] not in dims:
            raise ValueError(f"technique {self.name!r}: covariance must be 3x3 or 6x6")
        cov = check_covariance(cov, cov.shape[0], f"covariance of {self.name!r}")
        cov.setflags(write=False)
        object.__setattr__(self, "cov", cov)

    @property
    def space(self) -> Space:
        """Return the pose space the technique measures."""
        return Space.SE2 if self.cov.shape[0] == 3 else Space.SE3


@dataclass(frozen=True, slots=True)
class DetectionOption:
    """One candidate detection and the accuracy it would give the needed objects.

    Attributes:
        symbol: The object to detect.
        technique: The technique's name.
        accuracy: The worst Eq. 1 accuracy over the needed objects.
        accuracies: ``(needed symbol, accuracy)`` for each needed object.
        sufficient: Whether ``accuracy`` reaches the requirement's level.
    """

    symbol: str
    technique: str
    accuracy: float
    accuracies: tuple[tuple[str, float], ...]
    sufficient: bool


@dataclass(frozen=True, slots=True)
class FallbackOutcome:
    """The result of trying the options in order.

    Attributes:
        chosen: The option whose detection succeeded, or ``None`` if all failed.
        failed: The options tried first whose detection failed.
        report: What grounding the successful detection changed.
    """

    chosen: DetectionOption | None
    failed: tuple[DetectionOption, ...]
    report: GroundReport | None


def rank_detections(
    net: RelationNet,
    needed: Iterable[str],
    techniques: Mapping[str, Sequence[DetectionTechnique]],
    requirement: AccuracyRequirement | Mapping[str, AccuracyRequirement],
) -> tuple[DetectionOption, ...]:
    """Rank every possible detection by the accuracy it yields for ``needed``.

    Args:
        net: The relation net.
        needed: Symbols of the objects the next task needs.
        techniques: For each detectable object, the techniques that can detect it.
        requirement: The task's Eq. 1 tolerances and level, one for every needed
            object or one per needed object (symbol -> requirement).

    Returns:
        The options, best first.

    Raises:
        RelationError: If ``needed`` is empty.
    """
    needed = tuple(dict.fromkeys(needed))
    if not needed:
        raise RelationError("rank_detections needs at least one needed object")
    options = []
    for symbol, choices in techniques.items():
        for technique in choices:
            accs = _predicted_accuracies(net, symbol, technique, needed, requirement)
            worst = min(accs)
            options.append(
                DetectionOption(
                    symbol,
                    technique.name,
                    worst,
                    tuple(zip(needed, accs, strict=True)),
                    all(
                        a >= _of(requirement, s).level
                        for s, a in zip(needed, accs, strict=True)
                    ),
                )
            )
    options.sort(
        key=lambda o: (
            -o.accuracy,
            -np.mean([a for _, a in o.accuracies]),
            o.symbol,
            o.technique,
        )
    )
    return tuple(options)


def _predicted_accuracies(
    net: RelationNet,
    symbol: str,
    technique: DetectionTechnique,
    needed: tuple[str, ...],
    requirement: AccuracyRequirement | Mapping[str, AccuracyRequirement],
) -> list[float]:
    """Return the accuracy each needed object would have if ``symbol`` were detected."""
    last = net.last_known(symbol)
    group = GROUPS[technique.space]
    mean = last.mean if last is not None else group.identity()
    root = PoseEstimate(symbol, mean, technique.cov, net.epoch)
    covs = {symbol: technique.cov}
    if symbol in net.graph:
        derived = reanchor(net.table, {symbol: root}, gate_probability=None)
        covs.update(zip(derived.symbols, derived.covs, strict=True))
    return [
        _of(requirement, s).accuracy(_marginal(covs[s], _of(requirement, s)))
        if s in covs
        else 0.0
        for s in needed
    ]


def _of(
    requirement: AccuracyRequirement | Mapping[str, AccuracyRequirement], symbol: str
) -> AccuracyRequirement:
    """Return the requirement of one needed object."""
    if isinstance(requirement, AccuracyRequirement):
        return requirement
    return requirement[symbol]


def _marginal(cov: np.ndarray, requirement: AccuracyRequirement) -> np.ndarray:
    """Return the leading block of ``cov`` the requirement has tolerances for."""
    d = len(requirement.epsilon)
    return np.asarray(cov)[:d, :d]


def detect_with_fallback(
    net: RelationNet,
    options: Sequence[DetectionOption],
    detect: Callable[[DetectionOption], PoseEstimate | None],
) -> FallbackOutcome:
    """Try the options best first until a detection succeeds, then ground it.

    Options that reach none of the needed objects (accuracy 0) are not tried.

    Args:
        net: The relation net to ground the detection in.
        options: Ranked options from :func:`rank_detections`.
        detect: Runs one detection; returns its pose or ``None`` if it failed.

    Returns:
        Which option succeeded, which failed first, and the grounding report.

    Raises:
        RelationError: If ``detect`` returns a pose of another object.
    """
    failed = []
    for option in options:
        if option.accuracy <= 0.0:
            continue
        estimate = detect(option)
        if estimate is None:
            failed.append(option)
            continue
        if estimate.symbol != option.symbol:
            raise RelationError(
                f"asked to detect {option.symbol!r} but got a pose of "
                f"{estimate.symbol!r}"
            )
        return FallbackOutcome(option, tuple(failed), net.ground(estimate))
    return FallbackOutcome(None, tuple(failed), None)
