"""Bring your own world: a pybullet scene of one's own, without a scenario module.

Objects are made from primitive shapes (:func:`box`, :func:`cylinder`,
:func:`sphere`) or URDF files (:func:`urdf`), each with what the sensors
measure: colour (hue, saturation, value), size, an optional white label on the
front face (read from close by) and an optional odour (smelt by the nose). Put
them in a :class:`~worlds.layout.Layout` and give it to :class:`CustomWorld`,
with the robot (:class:`~worlds.robot.RobotConfig`: base, head camera, arm with
the hand camera, nose) and the head camera (:class:`~worlds.camera.CameraConfig`)
of ``worlds``. The scene is built by the same code as the suitcase and coffee
scenarios (:class:`~worlds.layout.LaidOutWorld`); percepts carry measured
attributes only, with each technique's noise on by default.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from worlds.layout import LaidOutWorld, Layout
from worlds.noise import NoiseModel
from worlds.percepts import Technique
from worlds.scene import ObjectSpec, urdf_half_extents

#: The colour of the white label the close-range reader looks for.
WHITE_LABEL = (0.97, 0.97, 0.97, 1.0)

Colour = tuple[float, float, float, float]


def _spec(
    name: str,
    category: str,
    shape: str,
    half_extents: tuple[float, float, float],
    colour: Colour,
    *,
    label: bool,
    readable_front: bool,
    odour: tuple[float, ...] | None,
    graspable: bool,
    surface: bool,
    technique: Technique,
    noise: NoiseModel | None,
    urdf_file: str | None = None,
) -> ObjectSpec:
    return ObjectSpec(
        name=name,
        category=category,
        shape=shape,
        half_extents=half_extents,
        rgba=colour,
        technique=technique,
        noise=noise,
        graspable=graspable,
        surface=surface,
        label_rgba=WHITE_LABEL if label else None,
        readable_front=label or readable_front,
        odour=odour,
        urdf=urdf_file,
    )


def box(
    name: str,
    category: str,
    size: tuple[float, float, float],
    colour: Colour,
    *,
    label: bool = False,
    readable_front: bool = False,
    odour: tuple[float, ...] | None = None,
    graspable: bool = False,
    surface: bool = False,
    technique: Technique = Technique.COLOUR_SEGMENTATION,
    noise: NoiseModel | None = None,
) -> ObjectSpec:
    """Return a box of full ``size`` (x depth, y width, z height; m).

    Args:
        name: The PDDL symbol (kept inside ``worlds``, never on a percept).
        category: The detector class that sees it (``CameraRequest(category)``).
        size: Full sizes along x, y, z (m).
        colour: RGBA in [0, 1].
        label: Whether a white label is on its front (+x) face; the camera reads
            it (attribute ``label`` 1.0) within ``label_range`` when facing it.
        readable_front: Whether the camera reads the front face of an object
            without a label too (attribute ``label`` 0.0 there), so that "no
            label" can be observed; a labelled object's front is always read.
            Give it to every object a sensing action may look at.
        odour: What it emits over ``worlds.nose.COMPOUNDS`` (furans, pyrazines,
            aldehydes, acids, alcohols, water), or ``None``.
        graspable: Whether the arm can pick it up (no grasp succeeds otherwise).
        surface: Whether things may be placed on it (and stand on it in a layout).
        technique: How the head camera detects its class.
        noise: Override of the technique's default noise (``None``: the default).

    Raises:
        ValueError: On non-positive sizes or colours outside [0, 1].

    >>> box("crate", "crate", (0.4, 0.3, 0.2), (0.8, 0.1, 0.1, 1.0)).half_extents
    (0.2, 0.15, 0.1)
    >>> box("crate", "crate", (0.4, 0.3, 0.2), (0.8, 0.1, 0.1, 1.0),
    ...     readable_front=True).readable_front
    True
    """
    x, y, z = size
    return _spec(
        name,
        category,
        "box",
        (x / 2.0, y / 2.0, z / 2.0),
        colour,
        label=label,
        readable_front=readable_front,
        odour=odour,
        graspable=graspable,
        surface=surface,
        technique=technique,
        noise=noise,
    )


def cylinder(
    name: str,
    category: str,
    radius: float,
    height: float,
    colour: Colour,
    *,
    label: bool = False,
    readable_front: bool = False,
    odour: tuple[float, ...] | None = None,
    graspable: bool = False,
    surface: bool = False,
    technique: Technique = Technique.COLOUR_SEGMENTATION,
    noise: NoiseModel | None = None,
) -> ObjectSpec:
    """Return an upright cylinder (a cup, a can); arguments as :func:`box`.

    >>> cylinder("mug", "cup", 0.04, 0.1, (1, 1, 1, 1), graspable=True).half_extents
    (0.04, 0.04, 0.05)
    """
    return _spec(
        name,
        category,
        "cylinder",
        (radius, radius, height / 2.0),
        colour,
        label=label,
        readable_front=readable_front,
        odour=odour,
        graspable=graspable,
        surface=surface,
        technique=technique,
        noise=noise,
    )


def sphere(
    name: str,
    category: str,
    radius: float,
    colour: Colour,
    *,
    label: bool = False,
    readable_front: bool = False,
    odour: tuple[float, ...] | None = None,
    graspable: bool = False,
    technique: Technique = Technique.COLOUR_SEGMENTATION,
    noise: NoiseModel | None = None,
) -> ObjectSpec:
    """Return a ball; arguments as :func:`box`.

    >>> sphere("ball", "ball", 0.05, (0.1, 0.2, 0.9, 1.0)).shape
    'sphere'
    """
    return _spec(
        name,
        category,
        "sphere",
        (radius, radius, radius),
        colour,
        label=label,
        readable_front=readable_front,
        odour=odour,
        graspable=graspable,
        surface=False,
        technique=technique,
        noise=noise,
    )


def urdf(
    name: str,
    category: str,
    path: str | Path,
    colour: Colour,
    *,
    half_extents: tuple[float, float, float] | None = None,
    label: bool = False,
    readable_front: bool = False,
    odour: tuple[float, ...] | None = None,
    graspable: bool = False,
    surface: bool = False,
    technique: Technique = Technique.COLOUR_SEGMENTATION,
    noise: NoiseModel | None = None,
) -> ObjectSpec:
    """Return an object loaded from a URDF file, every link drawn in ``colour``.

    The model's base frame origin is the object's centre: it stands with its
    origin ``half_extents[2]`` above what it stands on, and its silhouette (for
    ``visible_fraction``) and grasp height are those of the box
    ``±half_extents``.

    Args:
        name: As :func:`box`.
        category: As :func:`box`.
        path: The URDF file (meshes it names are found relative to it).
        colour: As :func:`box`.
        half_extents: The model's half sizes about its origin; measured from the
            file (:func:`~worlds.scene.urdf_half_extents`) when ``None``.
        label: As :func:`box`.
        readable_front: As :func:`box`.
        odour: As :func:`box`.
        graspable: As :func:`box`.
        surface: As :func:`box`.
        technique: As :func:`box`.
        noise: As :func:`box`.

    Raises:
        ValueError: If the file is missing or pybullet cannot load it (naming it).
    """
    if half_extents is None:
        half_extents = urdf_half_extents(path)
    elif not Path(path).is_file():
        raise ValueError(f"{path}: object {name!r} has no such URDF file")
    return _spec(
        name,
        category,
        "urdf",
        half_extents,
        colour,
        label=label,
        readable_front=readable_front,
        odour=odour,
        graspable=graspable,
        surface=surface,
        technique=technique,
        noise=noise,
        urdf_file=str(path),
    )


class CustomWorld(LaidOutWorld):
    """A world built from a user's :class:`~worlds.layout.Layout`.

    It satisfies the world contract (:func:`~worlds.check.check_world` passes) and
    the scenario protocol (grounding, descriptions, prior, PDDL).

    Args:
        layout: The scene, or a function of the reset's generator returning it
            (to vary the scene with the seed).
        name: The world's name (in messages and traces).
        grounding: type -> predicate -> entry (the format of
            ``worlds.suitcase.GROUNDING``); a category not in it has no predicates.
        descriptions: symbol -> ``{"type", "predicates"}``; an object not in it
            has its category as type and no predicates.
        pddl: The ``(domain, problem)`` files, or ``None`` (then
            :meth:`pddl_files` raises ``FileNotFoundError``).
        **kwargs: ``seed``, ``camera``, ``robot``, ``gui``, ``faults``,
            ``frame_sink`` and ``detector`` of :class:`~worlds.world.BulletWorld`.
            The detector defaults to the oracle: no pixel detector is trained on
            a user's scene. ``detector="pixels"`` runs the trained detector of the
            scenario world the world is named after (its classes and colours). A scenario's
            world factory is called with ``seed=``, ``gui=`` and, for a report
            or a recording, ``frame_sink=`` (every camera image goes to it), and
            with ``faults=`` under the fault knobs: pass them all on here.

    Raises:
        ValueError: If a PDDL file does not exist (naming it), or the layout is
            invalid.
    """

    def __init__(
        self,
        layout: Layout | Callable[[np.random.Generator], Layout],
        *,
        name: str = "custom",
        grounding: Mapping[str, Mapping[str, Mapping[str, object]]] | None = None,
        descriptions: Mapping[str, Mapping[str, object]] | None = None,
        pddl: tuple[str | Path, str | Path] | None = None,
        **kwargs,
    ) -> None:
        if not name:
            raise ValueError("a world needs a name")
        self.name = name
        self._layout = layout
        self._grounding = grounding
        self._descriptions = descriptions
        self._pddl = None if pddl is None else (Path(pddl[0]), Path(pddl[1]))
        for path in self._pddl or ():
            if not path.is_file():
                raise ValueError(f"{path}: world {name!r} has no such PDDL file")
        super().__init__(**kwargs)

    def layout(self, rng: np.random.Generator) -> Layout:
        """Return the layout given (or made by the function given from ``rng``)."""
        if isinstance(self._layout, Layout):
            return self._layout
        layout = self._layout(rng)
        if not isinstance(layout, Layout):
            raise TypeError(f"the layout function returned {type(layout).__name__}")
        return layout

    def grounding(self) -> dict[str, dict[str, dict[str, object]]]:
        """Return the grounding table given, with an empty entry for other categories."""
        table: dict[str, dict[str, dict[str, object]]] = {c: {} for c in self.categories}
        for object_type, predicates in (self._grounding or {}).items():
            table[object_type] = {p: dict(e) for p, e in predicates.items()}
        return table

    def descriptions(self) -> dict[str, dict[str, object]]:
        """Return the descriptions given; other objects get their category as type."""
        table: dict[str, dict[str, object]] = {
            name: {"type": obj.spec.category, "predicates": frozenset()}
            for name, obj in self._objects.items()
        }
        for symbol, entry in (self._descriptions or {}).items():
            table[symbol] = dict(entry)
        return table

    def pddl_files(self) -> tuple[Path, Path]:
        """Return the ``(domain, problem)`` files given.

        Raises:
            FileNotFoundError: If none were given.
        """
        if self._pddl is None:
            raise FileNotFoundError(f"world {self.name!r} was given no PDDL files")
        return self._pddl
