"""A scenario as one frozen record, and the run options, defined once.

A :class:`Scenario` holds everything about one scenario: its world factory, its
PDDL, the descriptions its task adds, its skill table and action table, its
anchoring configuration (Find / Track / Reacquire parameters, retries and, via its
extension, constraints and prediction), its run options and its experiments.
Heavy parts are named by *entry points* (``"module:attribute"``, as Gymnasium's
``register(entry_point=...)``) and imported only when a run needs them, so listing
the scenarios loads neither the simulator nor the planner. The registry is
:data:`executor.scenarios.SCENARIOS`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from importlib.util import find_spec
from pathlib import Path
from types import MappingProxyType
from typing import Any

from executor.arguments import Checked, flag_of
from worlds.knobs import KNOBS

#: The default skill table (:data:`executor.skills.SKILLS`), as an entry point.
DEFAULT_SKILLS = "executor.skills:default_skill_set"


def load(entry: str) -> Any:
    """Return the object an entry point ``"package.module:attribute"`` names.

    Raises:
        ValueError: If ``entry`` is not of that form.
        ImportError: If the module does not exist.
        AttributeError: If the module has no such attribute.

    >>> load("executor.scenario:DEFAULT_SKILLS")
    'executor.skills:default_skill_set'
    """
    module, sep, attribute = entry.partition(":")
    if not sep or not module or not attribute:
        raise ValueError(f"an entry point is 'module:attribute', got {entry!r}")
    return getattr(importlib.import_module(module), attribute)


def _check_entry(entry: str | None, what: str) -> None:
    if entry is not None and entry.count(":") != 1:
        raise ValueError(
            f"{what} must be an entry point 'module:attribute', got {entry!r}"
        )


def _check_options(options: Mapping[str, RunOption], extension: str | None) -> None:
    """Refuse a scenario's options that clash with a knob or have no extension."""
    for name, option in options.items():
        if name in RUN_OPTIONS:
            raise ValueError(f"the option {name!r} is a fault knob: name it otherwise")
        if not isinstance(option, RunOption):
            raise ValueError(f"option {name!r} is not a RunOption: {option!r}")
        if option.extension_param is not None and extension is None:
            raise ValueError(
                f"option {name!r} sets the extension's {option.extension_param!r} "
                "but the scenario has no extension"
            )


def _check_binding(action: str, entry: object) -> None:
    """Refuse an action-table entry that is neither a skill name nor a pair.

    >>> _check_binding("pick-up", ("grasp", (1,)))
    >>> _check_binding("pick-up", ("grasp", 1))
    Traceback (most recent call last):
    ...
    ValueError: action 'pick-up': expected a skill name or (skill, positions), got ('grasp', 1)
    """
    if isinstance(entry, str) and entry:
        return
    if (
        isinstance(entry, tuple)
        and len(entry) == 2
        and isinstance(entry[0], str)
        and entry[0]
        and isinstance(entry[1], tuple)
        and all(
            isinstance(i, int) and not isinstance(i, bool) and i >= 0 for i in entry[1]
        )
    ):
        return
    raise ValueError(
        f"action {action!r}: expected a skill name or (skill, positions), got {entry!r}"
    )


def worlds_folder(name: str) -> Path:
    """Return ``worlds/<name>``, located without importing ``worlds`` (pybullet)."""
    spec = find_spec("worlds")
    assert spec is not None and spec.submodule_search_locations is not None
    return Path(next(iter(spec.submodule_search_locations))).resolve() / name


@dataclass(frozen=True, slots=True)
class RunOption:
    """A run option a scenario takes (``anchorplan run --NAME``, ``options=``).

    A scenario declares its own in its record (``Scenario.options``: name ->
    option); the fault knobs (:data:`RUN_OPTIONS`) are every scenario's whose
    world applies them. The CLI makes ``--NAME`` (``_`` as ``-``) of each.

    Attributes:
        help: One line for ``--help`` (its bounds included).
        type: Parses and checks the flag's text (an :mod:`executor.arguments`
            validator, e.g. ``count(1, 20)``; a fault knob's is its entry's own
            check): a value out of bounds is refused as the command line is
            read, and :func:`executor.runner.world_params` applies its ``check``
            to ``options=`` given in Python.
        world_param: The world parameter it sets; None when it sets
            ``extension_param``.
        camera_field: If set, the option sets this field of the world's default
            camera, and ``world_param`` names the camera parameter.
        metavar: Placeholder in ``--help``.
        fault_field: If set, the option is a fault knob
            (:data:`worlds.knobs.KNOBS`): it sets this knob of the world's
            ``worlds.Faults`` (``world_param`` ``faults``), and every scenario
            whose world applies it takes it.
        extension_param: The keyword of the scenario's extension it sets
            instead of a world parameter (traffic's ``constraint``).
        flag: The option takes no value (``--no-constraint``): given, it sets
            its parameter to ``constant``.
        constant: What a flag sets its parameter to.
        choices: The values it takes, if they are a fixed set.
        sweep: The value ``experiment robustness`` runs the scenario with, which
            then takes ``--NAME`` to change it (the library's books per cart);
            None: the sweep has no flag for it and leaves it at the world's
            default.

    Raises:
        ValueError: If it sets both or neither of a world parameter and an
            extension keyword, or a flag has a sweep value.

    >>> RunOption("books per cart", int, "n").flag
    False
    >>> RunOption("no roads", bool, extension_param="constraint", flag=True,
    ...           constant=False).value(True)
    False
    """

    help: str
    type: Callable[[str], Any]
    world_param: str | None = None
    camera_field: str | None = None
    metavar: str | None = None
    fault_field: str | None = None
    extension_param: str | None = None
    flag: bool = False
    constant: Any = True
    choices: tuple[str, ...] | None = None
    sweep: Any = None

    def __post_init__(self) -> None:
        if not self.help:
            raise ValueError("a run option needs a help line")
        if (self.world_param is None) == (self.extension_param is None):
            raise ValueError(
                "a run option sets either a world parameter or an extension keyword"
            )
        if self.flag and self.sweep is not None:
            raise ValueError("a flag has no sweep value")

    def value(self, given: Any) -> Any:
        """Return the value the option sets from the value given on the command line."""
        return self.constant if self.flag else given

    def world_value(self, value: Any, spec: Scenario) -> Any:
        """Return what the option sets ``world_param`` to in ``spec``'s world.

        Raises:
            ValueError: If the value is out of range for the world.
        """
        if self.camera_field is None:
            return value
        from dataclasses import replace

        camera = load(spec.world).default_camera()
        return replace(camera, **{self.camera_field: value})


#: The run options every scenario takes whose world applies them, the fault
#: knobs (from the knob table, :data:`worlds.knobs.KNOBS`): name -> what it
#: sets. A scenario's own are in its record.
RUN_OPTIONS: dict[str, RunOption] = {
    knob.name: RunOption(
        f"{knob.help}, {knob.bounds()}",
        Checked(knob.type, knob.check, knob.bounds()),
        "faults",
        metavar=knob.metavar,
        fault_field=knob.name,
    )
    for knob in KNOBS
}

#: The fault knobs (:data:`worlds.knobs.KNOBS`), taken by every scenario whose
#: world applies them (``Scenario.faults``).
FAULT_OPTIONS: tuple[str, ...] = tuple(knob.name for knob in KNOBS)

#: Run options every scenario takes: world parameters every world has.
WORLD_OPTIONS: dict[str, RunOption] = {
    "detector": RunOption(
        "the camera detector: pixels (colour and depth pixels only) or oracle "
        "(the renderer's id buffer and true classes); default: the world's "
        "(pixels in the scenario worlds, the oracle in a world no detector is "
        "trained for)",
        str,
        "detector",
        metavar="pixels|oracle",
        choices=("pixels", "oracle"),
    ),
}


@dataclass(frozen=True, slots=True)
class Command:
    """A sub-command of ``anchorplan experiment`` that a scenario brings.

    Attributes:
        name: ``anchorplan experiment NAME``.
        help: One line for ``--help``.
        arguments: Entry point of ``(parser) -> None``, adding its options.
        run: Entry point of ``(args) -> int``, the exit code; a bad input is
            an ``executor.errors.CliError``.

    Raises:
        ValueError: If the name or the help is empty, or an entry point is
            malformed.
    """

    name: str
    help: str
    arguments: str
    run: str

    def __post_init__(self) -> None:
        if not self.name or not self.help:
            raise ValueError("a command needs a name and a help line")
        _check_entry(self.arguments, "a command's arguments")
        _check_entry(self.run, "a command's run")


@dataclass(frozen=True, slots=True)
class SummaryLines:
    """The lines a scenario adds to the account ``anchorplan run`` prints.

    Attributes:
        record: ``(trace record) -> line or None``: the line of a record of the
            scenario's own kind (traffic's ``follow``), in the order of the trace.
        outcome: ``(report) -> lines``: lines after the outcome's (traffic's
            referential correctness), from the report's scenario keys.
    """

    record: Callable[[Mapping[str, Any]], str | None] = lambda record: None
    outcome: Callable[[Any], Sequence[str]] = lambda report: ()


@dataclass(frozen=True, slots=True)
class Experiment:
    """A seed paper's experiment a scenario reproduces.

    Attributes:
        name: Its name in ``anchorplan experiment report --only``.
        help: One line: the paper and section it reproduces.
        run: Entry point of ``(settings, plans) -> Result``
            (see :class:`executor.experiments.Result`).
    """

    name: str
    help: str
    run: str

    def __post_init__(self) -> None:
        if not self.name or not self.help:
            raise ValueError("an experiment needs a name and a help line")
        _check_entry(self.run, "an experiment's run")


@dataclass(frozen=True, slots=True)
class Scenario:
    """Everything about one scenario (plain data and entry points).

    Attributes:
        name: Its name in ``anchorplan run NAME``.
        help: One line for ``anchorplan scenarios``.
        world: Entry point of its world factory, called as ``(seed=, gui=,
            frame_sink=, **world_params)``: a ``worlds`` class
            (``"worlds.suitcase:SuitcaseWorld"``) or a function beside the
            record that makes one (a ``worlds.custom.CustomWorld``, say).
        pddl: Folder holding ``domain.pddl`` and ``problem.pddl``.
        task: Problem text over the domain replacing ``problem.pddl``, or None.
        descriptions: Extra symbol -> ``{"type", "predicates"}`` the task uses
            (the groundings and the other descriptions are the world's).
        standoff: Object type -> stand-off distance (m) of ``gonear``.
        label_side: Object type -> the map point (x, y) the face carrying its
            label turns toward (:attr:`executor.skills.SkillConfig.label_side`).
        skills: Entry point of a factory ``(robot) -> SkillSet``: a fresh skill
            table per run (skills may keep state over a run), given the spec the
            world publishes of its robot (``worlds.RobotConfig``: its arm's
            reach, its base's odometry error).
        actions: Action name -> the skill that carries it out: a skill name
            (the action's arguments passed as they are) or ``(skill, argument
            positions)``: ``{"pick-up": ("grasp", (1,))}`` runs ``(pick-up me
            cup)`` as ``grasp cup``. An action not listed runs the skill of its
            own name.
        anchoring: Entry point of its :class:`executor.configuration.AnchoringConfig`
            (Find / Track / Reacquire parameters, retries); None for the defaults.
        extension: Entry point of a class ``(world, mode=, constraint=)`` adding
            skills, map symbols, constraints and prediction that need the world,
            and figures to the report (see :class:`executor.runner.Extension`).
        figures: Entry point of ``(records, frames) -> [(caption, svg)]``: the
            scenario's figures in a run's HTML report (see
            :mod:`executor.report.figures`); None for none.
        options: Name -> :class:`RunOption`: the run options the scenario
            takes besides the fault knobs (``anchorplan run --NAME``).
        faults: The fault knobs (:data:`FAULT_OPTIONS`) its world applies; a
            knob not listed is refused with a message (never ignored).
        world_params: Parameters its world is made with unless an option says
            otherwise.
        experiments: The seed papers' experiments run on it, in report order.
        planner_benchmark: Whether ``anchorplan bench planner`` plans its PDDL.
        allow_fail: Plan with ``planner.solve(..., allow_fail=True)``: worlds of
            its problem where no plan exists end in ``(:fail)``, and a run that
            reaches that leaf fails naming what it observed on the way.
        commands: Sub-commands of ``anchorplan experiment`` it brings
            (coffee's ``nose``, which trains its smell grounding; the library's
            ``variance`` simulation).
        summary: Entry point of its :class:`SummaryLines`: what it adds to the
            account ``anchorplan run`` prints; None for nothing.
        truth: Entry point of ``(world, trace, report) -> Verdict``
            (:class:`executor.experiments.robustness.truth.Verdict`): whether
            what the run reports as done holds on the world's evaluator-only
            truth, called with the world still open. None: the scenario cannot
            be swept (``anchorplan experiment robustness``).

    Raises:
        ValueError: If a name, the help or the world is empty, an option has
            the name of a fault knob or sets an extension keyword without an
            extension, a command's name is repeated, or an entry point is
            malformed.
    """

    name: str
    help: str
    world: str
    pddl: Path
    task: str | None = None
    descriptions: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    standoff: Mapping[str, float] = field(default_factory=dict)
    label_side: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    skills: str = DEFAULT_SKILLS
    actions: Mapping[str, str | tuple[str, tuple[int, ...]]] = field(
        default_factory=dict
    )
    anchoring: str | None = None
    extension: str | None = None
    figures: str | None = None
    options: Mapping[str, RunOption] = field(default_factory=dict)
    faults: tuple[str, ...] = FAULT_OPTIONS
    world_params: Mapping[str, Any] = field(default_factory=dict)
    experiments: tuple[Experiment, ...] = ()
    planner_benchmark: bool = True
    allow_fail: bool = False
    commands: tuple[Command, ...] = ()
    summary: str | None = None
    truth: str | None = None

    def __post_init__(self) -> None:
        if not self.name or not self.world or not self.help:
            raise ValueError("a scenario needs a name, a world factory and a help line")
        _check_entry(self.world, "world")
        _check_options(self.options, self.extension)
        if set(self.faults) - set(FAULT_OPTIONS):
            bad = sorted(set(self.faults) - set(FAULT_OPTIONS))
            raise ValueError(f"unknown fault knobs {bad}")
        _check_entry(self.skills, "skills")
        for action, entry in self.actions.items():
            _check_binding(action, entry)
        _check_entry(self.anchoring, "anchoring")
        _check_entry(self.extension, "extension")
        commands = [c.name for c in self.commands]
        if len(set(commands)) != len(commands):
            raise ValueError(f"repeated command names {commands}")
        _check_entry(self.summary, "summary")
        _check_entry(self.figures, "figures")
        _check_entry(self.truth, "truth")
        names = (
            "world_params",
            "descriptions",
            "standoff",
            "label_side",
            "options",
            "actions",
        )
        for name in names:
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))
        object.__setattr__(self, "experiments", tuple(self.experiments))
        object.__setattr__(self, "commands", tuple(self.commands))

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as the constructor's arguments (a sweep's workers get records)."""
        values = {
            f.name: dict(v) if isinstance(v, MappingProxyType) else v
            for f in fields(self)
            for v in (getattr(self, f.name),)
        }
        return (_rebuild, (values,))

    def make_world(self, **params: Any) -> Any:
        """Make the scenario's world with ``params`` (``seed``, ``gui``, ...).

        Raises:
            ValueError: For parameters the world does not take or values it
                refuses (the message names the scenario).
        """
        factory = load(self.world)
        try:
            return factory(**params)
        except TypeError as error:
            # An unexpected keyword is bad input, reported as such.
            raise ValueError(
                f"invalid parameters for world {self.name!r}: {error}"
            ) from error

    def takes(self, option: str) -> bool:
        """Return True if the scenario takes run option ``option``."""
        return (
            option in self.options or option in self.faults or option in WORLD_OPTIONS
        )

    def untaken(self, options: Mapping[str, Any]) -> str | None:
        """Return why the scenario refuses one of ``options`` (None values aside).

        Returns:
            The first option it does not take, in words, or None if it takes
            them all.
        """
        for name, value in options.items():
            if value is None or self.takes(name):
                continue
            flag = flag_of(name)
            if name in FAULT_OPTIONS:
                applied = ", ".join(self.faults) or "none"
                return (
                    f"the {self.name} world cannot apply {flag} (it applies: {applied})"
                )
            takes = ", ".join(self.options) or "none"
            return f"this scenario takes no {flag} (its options: {takes})"
        return None

    def option(self, name: str) -> RunOption:
        """Return the run option ``name`` the scenario takes (its own or a knob).

        Raises:
            KeyError: If it does not take one of that name.
        """
        if name in self.options:
            return self.options[name]
        if name in self.faults:
            return RUN_OPTIONS[name]
        if name in WORLD_OPTIONS:
            return WORLD_OPTIONS[name]
        raise KeyError(name)

    def pddl_files(self) -> tuple[Path, Path]:
        """Return the paths of (domain, problem)."""
        return self.pddl / "domain.pddl", self.pddl / "problem.pddl"

    def texts(self, world: Any) -> tuple[str, str]:
        """Return the (domain, problem) text the scenario plans in ``world``.

        The problem is the task, or the world's own (the library's depends on
        its number of books).
        """
        domain_file, _ = world.pddl_files()
        domain = Path(domain_file).read_text(encoding="utf-8")
        return domain, self.task or world.problem_text()


def _rebuild(values: dict[str, Any]) -> Scenario:
    return Scenario(**values)
