"""The opening scenario of seed 001: fetch the cup of coffee, not the chocolate."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from worlds.geometry import Pose2D, nearest_within
from worlds.layout import LaidOutWorld, Layout, Placed, Scenery
from worlds.nose import ATTRIBUTES
from worlds.percepts import Percept, Technique
from worlds.robot import RobotConfig
from worlds.scene import ObjectSpec

#: What each drink emits, over the nose's compound classes ``worlds.nose.COMPOUNDS``
#: (furans, pyrazines, aldehydes, acids, alcohols, water; concentration at the cup).
#: Both are hot (water vapour) and roasted (pyrazines); coffee is rich in furans and
#: acids, cocoa in Strecker aldehydes. Through the channels' cross-sensitivity the
#: two readings overlap on every channel.
ODOURS: dict[str, tuple[float, float, float, float, float, float]] = {
    "coffee": (1.5, 0.5, 0.2, 1.0, 0.2, 1.0),
    "chocolate": (0.1, 0.8, 1.2, 0.1, 0.3, 1.0),
}

#: The learned smell model the ``coffee`` and ``chocolate`` predicates read (JSON,
#: written by ``anchorplan experiment nose``; format in ``anchoring/README.md``).
SMELL_MODEL = str(Path(__file__).with_name("smell_model.json"))


def _smell(drink: str) -> dict[str, object]:
    """Return the grounding entry of a smell predicate: the model's probability."""
    return {
        "attribute": "odour",
        "membership": "learned",
        "params": {"model": SMELL_MODEL, "class": drink, "channels": ATTRIBUTES},
    }


#: Predicate grounding per object type (see ``worlds.suitcase.GROUNDING`` for the
#: format). The smell predicates are learned (seed 001, Sec. 5.2: "there is no
#: well-established numerical model of the sensor"): their degree is the
#: classifier's calibrated probability on the raw reading ``odour_0..7``, unknown
#: for a reading unlike any it was trained on.
GROUNDING: dict[str, dict[str, dict[str, object]]] = {
    "cup": {
        "coffee": _smell("coffee"),
        "chocolate": _smell("chocolate"),
        "white": {
            "attribute": "saturation",
            "membership": "trapezoid",
            "params": (0.0, 0.0, 0.15, 0.3),
        },
    },
    "table": {},
}

#: The world model: two cups it cannot tell apart by sight, and the table.
DESCRIPTIONS: dict[str, dict[str, object]] = {
    "cup1": {"type": "cup", "predicates": frozenset({"white"})},
    "cup2": {"type": "cup", "predicates": frozenset({"white"})},
    "table": {"type": "table", "predicates": frozenset()},
}

_CUP = (0.04, 0.04, 0.05)

#: How far (m) beyond a cup's radius, across, a head-camera percept of a cup
#: may lie and still be taken for that cup by the evaluator: a third of the
#: closest the two cups stand apart, centre to centre (0.34 m).
_PERCEPT_MARGIN = 0.07
_TABLE = (0.4, 0.6, 0.36)


#: The distractor scenery: a shelf beside the table and a third white mug on it,
#: which no PDDL symbol names (``distractors=True``).
_SHELF = Scenery((0.15, 0.25, 0.36), (1.35, 0.95, 0.36), (0.45, 0.3, 0.2, 1.0))
_THIRD_MUG = Scenery((0.04, 0.04, 0.05), (1.3, 0.9, 0.77), (0.92, 0.92, 0.9, 1.0))


class CoffeeWorld(LaidOutWorld):
    """A kitchen table with cup1 and cup2; which holds coffee varies with the seed.

    Args:
        distractors: Add persistent scenery that looks like a cup: a shelf
            beside the table with a third white mug on it, in view from the
            start. The mug is scenery (no PDDL object, no odour): the oracle
            never detects it, a detector that sees pixels does.
        **kwargs: Passed to :class:`~worlds.world.BulletWorld`.
    """

    name = "coffee"
    #: A detector is trained for this world (worlds/detector_model.json).
    default_detector = "pixels"

    #: About a run's world time (1.1-1.4 s) less its last moments (s).
    disturbance_horizon = 1.0

    def __init__(self, *, distractors: bool = False, **kwargs) -> None:
        self.distractors = bool(distractors)
        super().__init__(**kwargs)

    @classmethod
    def default_robot(cls) -> RobotConfig:
        """Return a base with a nose at table height and a camera on the table."""
        return RobotConfig(camera_pitch_deg=-35.0, nose_offset=(0.45, 0.0, 0.8))

    def layout(self, rng: np.random.Generator) -> Layout:
        """Return the kitchen for this reset: which cup holds coffee, where cups are."""
        floor = Scenery((1.5, 1.5, 0.01), (0.8, 0.0, -0.01), (0.6, 0.55, 0.5, 1.0))
        table = ObjectSpec(
            "table", "table", "box", _TABLE, (0.55, 0.35, 0.2, 1.0), surface=True
        )
        objects = [Placed(table, 1.2, 0.0)]
        #: Evaluator only: the cups each head-camera image of cups had a
        #: percept of, in the order taken (one entry per image, failed ones
        #: empty; :meth:`_head_detected`).
        self.head_detected: list[frozenset[str]] = []
        self.coffee_in = "cup1" if rng.random() < 0.5 else "cup2"
        expected: dict[str, tuple[float, float]] = {"table": (1.2, 0.0)}
        for name, side in (("cup1", 1.0), ("cup2", -1.0)):
            odour = ODOURS["coffee" if name == self.coffee_in else "chocolate"]
            spec = ObjectSpec(
                name,
                "cup",
                "cylinder",
                _CUP,
                (0.92, 0.92, 0.9, 1.0),
                technique=Technique.COLOUR_SEGMENTATION,
                graspable=True,
                odour=odour,
            )
            x = 0.95 + float(rng.uniform(-0.05, 0.05))
            y = side * 0.22 + float(rng.uniform(-0.05, 0.05))
            objects.append(Placed(spec, x, y, on="table"))
            expected[name] = (1.0, 0.0)  # "on the kitchen table"
        scenery = (floor, _SHELF, _THIRD_MUG) if self.distractors else (floor,)
        return Layout(tuple(objects), scenery, Pose2D(0.0, 0.0, 0.0), expected)

    def grounding(self) -> dict[str, dict[str, dict[str, object]]]:
        """Return :data:`GROUNDING`."""
        return GROUNDING

    def descriptions(self) -> dict[str, dict[str, object]]:
        """Return :data:`DESCRIPTIONS`."""
        return DESCRIPTIONS

    def expected_positions(self) -> dict[str, tuple[float, float]]:
        """Return the world model's expected (x, y) per object ("on the table")."""
        return super().expected_positions()

    def overview_camera(self) -> tuple[np.ndarray, np.ndarray]:
        """Return an eye beside and above the table."""
        return np.array([-0.5, -1.5, 2.0]), np.array([1.0, 0.0, 0.6])

    def _camera(self, category: str) -> tuple[Percept, ...]:
        """Take a head-camera image; the evaluator records the cups its percepts are."""
        percepts = super()._camera(category)
        if category == "cup":
            self._head_detected(percepts)
        return percepts

    def _head_detected(self, percepts: tuple[Percept, ...]) -> None:
        """Record the cups a head-camera image's percepts are. EVALUATOR ONLY.

        A percept is the cup (not taken away) whose true centre lies nearest
        it across, within the cup's radius plus :data:`_PERCEPT_MARGIN`, and
        within the cup's height up or down (:attr:`head_detected`).
        """
        cups = {
            n: o.position
            for n, o in self._objects.items()
            if o.spec.category == "cup" and n not in self.removed
        }
        detected: set[str] = set()
        if cups and percepts:
            names = list(cups)
            centres = np.array([cups[n] for n in names], dtype=float)
            points = self._truth.from_frame(np.array([q.position for q in percepts]))
            across, up = _CUP[0] + _PERCEPT_MARGIN, 2.0 * _CUP[2]
            detected = {names[i] for i in nearest_within(points, centres, across, up)}
        self.head_detected.append(frozenset(detected))
