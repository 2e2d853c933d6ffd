"""The constraint "a car seen whole from above shows a car's footprint".

A car is longer than it is wide (the traffic world's cars: 4.4 m by 1.8 m), and
the helicopter's camera looks straight down at roads that run along the image's
axes, so a car that nothing hides fills an elongated box in the image. A region
with a compact box is a car only when part of it is hidden, and the detectors
report the share of a region's outline that no nearer region and no image
border cuts off (the ``visible_fraction`` attribute). A compact region whose
whole outline shows is no car's top face: a patch of car colour on the road, or
such a patch fused with the edge of a car the image otherwise missed. One
hiding place goes unreported: the pixel detector does not see the deck's edge
as cutting a car off, so a car partly under the deck shows a compact region
with its whole outline and is refused too, until it is out by about half its
length. Where its region lies within the crossing the road topology refuses it
anyway, and Reacquire's bridge-exit prediction expects the car wholly out.

:class:`WholeFootprint` refuses such regions to the cars' anchors, in Track,
Reacquire and Find alike; a refused percept is reported as a veto, the anchor
is predicted through the frame, and the follow skill notes the sighting.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass

import anchoring
from executor.scenarios.traffic.checks import require_positive


@dataclass(frozen=True, slots=True)
class WholeFootprint:
    """Refuse a car's anchor a compact region whose outline shows whole.

    Called as ``constraint(predicted_anchor, percept)``: returns a reason to veto
    the percept for the anchor, or None. A percept without ``width``, ``height``
    and ``visible_fraction`` attributes, or of a symbol that is not one of
    ``cars``, is never vetoed.

    Attributes:
        cars: The symbols the constraint speaks for (the cars).
        min_elongation: Aspect ratio (longer image extent over the shorter) of a
            car seen whole; the road topology's threshold for trusting a
            region's axis.
        whole: Share of the outline that shows from which a region is whole.
    """

    cars: Collection[str]
    min_elongation: float = 1.5
    whole: float = 0.99

    def __post_init__(self) -> None:
        require_positive(self, "min_elongation", "whole")
        if self.min_elongation <= 1.0 or self.whole > 1.0:
            raise ValueError(
                "min_elongation must be > 1 and whole in (0, 1], got "
                f"{self.min_elongation} and {self.whole}"
            )
        object.__setattr__(self, "cars", frozenset(self.cars))

    def __call__(
        self, anchor: anchoring.Anchor, percept: anchoring.Percept
    ) -> str | None:
        """Return why ``percept`` cannot be ``anchor``'s car, or None if it may be.

        >>> from types import SimpleNamespace
        >>> rule = WholeFootprint({"car1"})
        >>> def region(width, height, visible):
        ...     return anchoring.Percept("camera:1", "camera", 0.0, {
        ...         "width": width, "height": height, "visible_fraction": visible})
        >>> car = SimpleNamespace(symbol="car1")
        >>> rule(car, region(4.6, 1.9, 1.0)) is None  # a whole car
        True
        >>> rule(car, region(1.6, 1.3, 0.7)) is None  # a car half under the deck
        True
        >>> print(rule(car, region(3.4, 3.6, 1.0)).split("; ")[1])
        this region shows its whole outline and is compact (3.4 m by 3.6 m)
        """
        if anchor.symbol not in self.cars:
            return None
        found = numbers(percept, ("width", "height", "visible_fraction"))
        if found is None:
            return None
        width, height, visible = found
        ratio = aspect(width, height)
        if visible < self.whole or ratio is None or ratio >= self.min_elongation:
            return None
        return (
            f"{anchor.symbol} seen whole is a car's elongated footprint; this region "
            f"shows its whole outline and is compact ({width:.1f} m by {height:.1f} m)"
        )


def numbers(percept: anchoring.Percept, names: Sequence[str]) -> list[float] | None:
    """Return the percept's numeric attributes ``names``, or None if one is missing.

    >>> p = anchoring.Percept("camera:1", "camera", 0.0, {"width": 4.0, "yaw": 3.0})
    >>> numbers(p, ("width", "yaw")), numbers(p, ("width", "height"))
    ([4.0, 3.0], None)
    """
    values = [percept.attributes.get(name) for name in names]
    if not all(isinstance(v, (int, float)) for v in values):
        return None
    return [float(v) for v in values]  # type: ignore[arg-type]


def aspect(width: float, height: float) -> float | None:
    """Return a region's longer extent over its shorter, None without a short one.

    >>> aspect(1.8, 4.4) > 2.4, aspect(3.0, 0.0)
    (True, None)
    """
    short, long = min(width, height), max(width, height)
    return None if short <= 0.0 else long / short
