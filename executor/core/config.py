"""The configuration of a run, given to the executor once, when it is built.

:class:`ExecutorConfig` is everything that stays fixed while a plan runs: the
skills and which skill carries out each action, the anchoring mode and
parameters, the priors and map symbols, the planner for sub-problems and replans.
What changes while it runs is :class:`executor.core.state.RunState`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import planner
from executor.configuration import AnchoringConfig
from executor.context import MODES
from executor.errors import SetupError
from executor.knowledge import DEFAULT_MAX_REPLANS
from executor.resolution.priors import expected_all
from executor.skills.binding import Binding, bindings
from executor.skills.contract import Skill, SkillConfig
from executor.skills.defaults import SKILLS

#: Plans a contingent problem given as (domain text, problem text).
Solver = Callable[[str, str], "planner.Node | None"]

#: An entry of an action table: a skill name, ``(skill, argument positions)`` or
#: a :class:`~executor.skills.Binding`.
ActionEntry = str | Binding | tuple[str, tuple[int, ...]]


@dataclass(frozen=True, slots=True)
class ExecutorConfig:
    """How a run is carried out (plain configuration, validated once).

    Attributes:
        skills: Skill name -> skill (default :data:`executor.skills.SKILLS`).
        actions: Action name -> the skill that carries it out (a skill name, a
            ``(skill, argument positions)`` pair or a
            :class:`~executor.skills.Binding`; kept as bindings); an action not
            listed is the skill of its own name.
        mode: One of :data:`executor.context.MODES`.
        skill_config: Parameters of the default skills.
        expected: Where symbols are expected: ``(x, y)`` (σ
            :data:`~executor.resolution.priors.PRIOR_STD`), ``((x, y), sigma)``
            or a :class:`~executor.resolution.priors.Region`, kept as
            :class:`~executor.resolution.priors.Expected`; a hint for Find, never
            a gate. A symbol without one that is not in view is searched for.
        solver: Plans contingent problems (the ambiguity sub-problems and the
            replans); None disables both.
        max_replans: Replans allowed before the run gives up.
        anchoring_config: Find / Track / Reacquire parameters, constraints,
            prediction, retries and event observers.
        map_symbols: Symbol -> (x, y) of symbols anchored to map coordinates,
            never perceived (traffic's road nodes).

    Raises:
        SetupError: For a bad mode, ``max_replans`` or action table.

    >>> ExecutorConfig(actions={"look-in": ("observe", (1,))}).binding("look-in")
    Binding(skill='observe', args=(1,))
    >>> ExecutorConfig().binding("gonear")
    Binding(skill='gonear', args=None)
    """

    skills: Mapping[str, Skill] = field(default_factory=lambda: SKILLS)
    actions: Mapping[str, ActionEntry] = field(default_factory=dict)
    mode: str = "absolute"
    skill_config: SkillConfig = field(default_factory=SkillConfig)
    expected: Mapping[str, object] = field(default_factory=dict)
    solver: Solver | None = None
    max_replans: int = DEFAULT_MAX_REPLANS
    anchoring_config: AnchoringConfig = field(default_factory=AnchoringConfig)
    map_symbols: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.max_replans < 0:
            raise SetupError(f"max_replans must be >= 0, got {self.max_replans}")
        if self.mode not in MODES:
            raise SetupError(
                f"unknown mode {self.mode!r}; choose from {', '.join(MODES)}"
            )
        try:
            actions = bindings(self.actions)
        except ValueError as error:
            raise SetupError(str(error)) from None
        object.__setattr__(self, "actions", MappingProxyType(actions))
        try:
            expected = expected_all(self.expected)
        except ValueError as error:
            raise SetupError(str(error)) from None
        object.__setattr__(self, "expected", expected)
        for name in ("skills", "expected", "map_symbols"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    def binding(self, action: str) -> Binding:
        """Return how the action named ``action`` is carried out."""
        found = self.actions.get(action)
        return found if isinstance(found, Binding) else Binding(action)

    def needs_description(self, symbol: str) -> bool:
        """Return whether ``symbol`` must have a perceptual description to be anchored.

        Every anchored symbol but the map symbols (anchored to coordinates).
        """
        return symbol not in self.map_symbols
