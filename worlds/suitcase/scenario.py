"""Three suitcases: A large and green, B and C small and black, one labelled (or none)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from worlds.geometry import Pose2D
from worlds.layout import LaidOutWorld, Layout, Placed, Scenery
from worlds.percepts import Technique
from worlds.robot import RobotConfig
from worlds.scene import ObjectSpec

#: Predicate grounding per object type: predicate -> measured attribute, membership
#: kind and its parameters. Trapezoids are (a, b, c, d): 0 below a, 1 on [b, c], 0
#: above d. A ``period`` (hue: 360°) means the attribute is an angle: evaluate the
#: trapezoid at the value shifted by whole periods and take the best. Hue in
#: degrees, value in [0, 1], sizes in metres (the region's larger metric extent;
#: an oblique small suitcase measures up to ~0.56 m, the large one from ~0.75 m),
#: ``label`` is the close-range reader's flag (1 = white label seen).
GROUNDING: dict[str, dict[str, dict[str, object]]] = {
    "suitcase": {
        "large": {
            "attribute": "size",
            "membership": "trapezoid",
            "params": (0.6, 0.72, 3.0, 3.0),
        },
        "small": {
            "attribute": "size",
            "membership": "trapezoid",
            "params": (0.0, 0.0, 0.58, 0.7),
        },
        "green": {
            "attribute": "hue",
            "membership": "trapezoid",
            "params": (80.0, 100.0, 150.0, 170.0),
            "period": 360.0,
        },
        "black": {
            "attribute": "value",
            "membership": "trapezoid",
            "params": (0.0, 0.0, 0.2, 0.3),
        },
        "white-label": {"attribute": "label", "membership": "flag", "params": (0.5,)},
    },
}

#: What the world model knows of each PDDL object: its type and predicates. It
#: knows nothing about labels (seed 001, Sec. 4.1).
DESCRIPTIONS: dict[str, dict[str, object]] = {
    "a": {"type": "suitcase", "predicates": frozenset({"large", "green"})},
    "b": {"type": "suitcase", "predicates": frozenset({"small", "black"})},
    "c": {"type": "suitcase", "predicates": frozenset({"small", "black"})},
}

_LARGE = (0.12, 0.36, 0.32)  # half extents: depth, width, height (m)
_SMALL = (0.1, 0.22, 0.2)
_GREEN = (0.1, 0.55, 0.15, 1.0)
_BLACK = (0.06, 0.06, 0.07, 1.0)
_WHITE = (0.97, 0.97, 0.97, 1.0)

#: The distractor: a black board the size of a small case's front, standing on
#: the floor 4 m out at a bearing of 31°, beyond the cases (``distractors=True``).
_POSTER = Scenery(
    (0.02, 0.22, 0.2),
    (4.0 * math.cos(math.radians(31.0)), 4.0 * math.sin(math.radians(31.0)), 0.2),
    _BLACK,
    yaw=math.radians(31.0),
)

#: The problem formulations: variant -> problem file beside ``domain.pddl``.
#: ``default`` states that exactly one of b and c is labelled (``oneof``);
#: ``seed`` is the seed paper's (labels unknown on every case, none may have one).
VARIANTS: dict[str, str] = {"default": "problem.pddl", "seed": "problem-seed.pddl"}

#: Where the label may be put: on b, on c, on neither, or drawn (``random``).
LABELS: tuple[str, ...] = ("b", "c", "none", "random")


class SuitcaseWorld(LaidOutWorld):
    """A room with suitcases a, b, c whose positions and label vary with the seed.

    The label is on the suitcase's front face, which faces the robot's start. Each
    reset makes one uniform draw *u* for the label, whatever ``label`` says (so the
    positions of a seed do not depend on it): ``random`` puts it on b when *u* <
    1/2 and on c otherwise in the default variant (whose problem says one of them
    has it), and on b, c or neither by thirds of *u* in the ``seed`` variant.

    Args:
        prior_sd: Error of the world model's expected positions (m).
        variant: The problem the world states (a key of :data:`VARIANTS`).
        label: Where the label is (one of :data:`LABELS`).
        distractors: Add persistent scenery that looks like a suitcase: a
            black poster-sized board standing on the floor beside the cases.
            It is scenery (no PDDL object): the oracle never detects it, a
            detector that sees pixels does.
        **kwargs: Passed to :class:`~worlds.world.BulletWorld`.

    Raises:
        ValueError: If ``prior_sd`` is negative or not finite, the variant or
            label is unknown, or ``label`` is ``none`` in the default variant
            (its problem says that b or c has the label).
    """

    name = "suitcase"
    #: A detector is trained for this world (worlds/detector_model.json).
    default_detector = "pixels"

    #: About a run's world time less its last second (s).
    disturbance_horizon = 3.5

    def __init__(
        self,
        *,
        prior_sd: float = 0.15,
        variant: str = "default",
        label: str = "random",
        distractors: bool = False,
        **kwargs,
    ) -> None:
        self.distractors = bool(distractors)
        if not math.isfinite(prior_sd) or prior_sd < 0.0:
            raise ValueError(f"prior_sd must be finite and >= 0, got {prior_sd}")
        if variant not in VARIANTS:
            raise ValueError(
                f"unknown suitcase variant {variant!r}; known: {', '.join(VARIANTS)}"
            )
        if label not in LABELS:
            raise ValueError(
                f"unknown suitcase label {label!r}; choose from {', '.join(LABELS)}"
            )
        if label == "none" and variant == "default":
            raise ValueError(
                "the default suitcase problem says b or c has the label: "
                "label 'none' needs variant 'seed'"
            )
        self.prior_sd = prior_sd
        self.variant = variant
        self.label = label
        self.labelled: str | None = None
        super().__init__(**kwargs)

    def _draw_label(self, u: float) -> str | None:
        """Return the case the label is on for the draw ``u`` in [0, 1), or None."""
        if self.label != "random":
            return None if self.label == "none" else self.label
        if self.variant == "default":
            return "b" if u < 0.5 else "c"
        return "b" if u < 1.0 / 3.0 else "c" if u < 2.0 / 3.0 else None

    @classmethod
    def default_robot(cls) -> RobotConfig:
        """Return the Nomad-like base with a camera looking slightly down."""
        return RobotConfig(camera_pitch_deg=-25.0, nose_offset=None)

    def layout(self, rng: np.random.Generator) -> Layout:
        """Return the room for this reset: bearings, distances, label and prior."""
        floor = Scenery((2.5, 2.5, 0.01), (2.0, 0.0, -0.01), (0.72, 0.68, 0.6, 1.0))
        bearings = rng.permutation(np.radians([-22.0, 0.0, 22.0])) + rng.uniform(
            -0.05, 0.05, 3
        )
        labelled = self._draw_label(float(rng.random()))
        self.labelled = labelled
        objects: list[Placed] = []
        expected: dict[str, tuple[float, float]] = {}
        for name, bearing in zip("abc", bearings, strict=True):
            dist = float(rng.uniform(2.6, 3.4))
            x, y = dist * math.cos(bearing), dist * math.sin(bearing)
            spec = ObjectSpec(
                name=name,
                category="suitcase",
                shape="box",
                half_extents=_LARGE if name == "a" else _SMALL,
                rgba=_GREEN if name == "a" else _BLACK,
                technique=Technique.COLOUR_SEGMENTATION,
                label_rgba=_WHITE if name == labelled else None,
                readable_front=True,
            )
            yaw = math.atan2(-y, -x)  # front face toward the start
            objects.append(Placed(spec, x, y, yaw))
            e = rng.normal(0.0, self.prior_sd, 2)
            expected[name] = (x + float(e[0]), y + float(e[1]))
        scenery = (floor, _POSTER) if self.distractors else (floor,)
        return Layout(tuple(objects), scenery, Pose2D(0.0, 0.0, 0.0), expected)

    def pddl_files(self) -> tuple[Path, Path]:
        """Return ``domain.pddl`` and the variant's problem file."""
        domain, problem = super().pddl_files()
        return domain, problem.with_name(VARIANTS[self.variant])

    def grounding(self) -> dict[str, dict[str, dict[str, object]]]:
        """Return :data:`GROUNDING`."""
        return GROUNDING

    def descriptions(self) -> dict[str, dict[str, object]]:
        """Return :data:`DESCRIPTIONS`."""
        return DESCRIPTIONS

    def expected_positions(self) -> dict[str, tuple[float, float]]:
        """Return the world model's expected (x, y) of each suitcase (world frame).

        These are the prior the robot turns toward before anchoring; they are off
        the truth by ``prior_sd``.
        """
        return super().expected_positions()

    def overview_camera(self) -> tuple[np.ndarray, np.ndarray]:
        """Return an eye behind and above the robot."""
        return np.array([-1.5, -2.0, 3.0]), np.array([2.5, 0.0, 0.0])
