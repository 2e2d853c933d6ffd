"""Which skill carries out a plan action, with which of its arguments.

A domain need not name its actions after the skills: an action table maps an
action name to a :class:`Binding`; an action not listed is the skill of its own
name.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from executor.skills.contract import SkillError


@dataclass(frozen=True, slots=True)
class Binding:
    """How a plan action is carried out: by which skill, with which arguments.

    A domain need not name its actions after the skills: ``(look-in ?r ?x)`` is
    ``Binding("observe", (1,))``, the ``observe`` skill on the action's second
    argument.

    Attributes:
        skill: Name of the skill in the skill table.
        args: Positions of the action's arguments passed to the skill, in order;
            None passes them all.

    Raises:
        ValueError: If the skill name is empty or a position is negative.

    >>> Binding("observe", (1,)).skill_args(("robot", "box2"))
    ('box2',)
    >>> Binding("gonear").skill_args(("box2",))
    ('box2',)
    """

    skill: str
    args: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if not self.skill:
            raise ValueError("a binding needs a skill name")
        if self.args is not None:
            args = tuple(self.args)
            if any(isinstance(a, bool) or int(a) != a or a < 0 for a in args):
                raise ValueError(f"argument positions must be ints >= 0, got {args}")
            object.__setattr__(self, "args", tuple(int(a) for a in args))

    def skill_args(self, args: tuple[str, ...]) -> tuple[str, ...]:
        """Return the skill's arguments from the action's.

        Raises:
            SkillError: If a position is beyond the action's arguments.
        """
        if self.args is None:
            return args
        if any(a >= len(args) for a in self.args):
            raise SkillError(
                f"the binding to {self.skill!r} uses argument positions {self.args} "
                f"but the action has {len(args)} argument(s)"
            )
        return tuple(args[a] for a in self.args)


def bindings(
    actions: Mapping[str, str | Binding | tuple[str, tuple[int, ...]]] | None,
) -> dict[str, Binding]:
    """Return action name -> :class:`Binding` from a table of a user's.

    An entry is a skill name (all the action's arguments), a ``(skill,
    positions)`` pair or a :class:`Binding`.

    Raises:
        ValueError: For an entry of another kind.

    >>> bindings({"look-in": ("observe", (1,)), "go": "gonear"})["look-in"]
    Binding(skill='observe', args=(1,))
    """
    out: dict[str, Binding] = {}
    for action, entry in (actions or {}).items():
        if isinstance(entry, Binding):
            out[action] = entry
        elif isinstance(entry, str):
            out[action] = Binding(entry)
        elif isinstance(entry, tuple) and len(entry) == 2:
            out[action] = Binding(entry[0], tuple(entry[1]))
        else:
            raise ValueError(
                f"action {action!r}: expected a skill name, (skill, positions) or "
                f"a Binding, got {entry!r}"
            )
    return out


def split_atom(atom: str) -> tuple[str, tuple[str, ...]]:
    """Return the predicate and arguments of an atom label.

    >>> split_atom("white-label b")
    ('white-label', ('b',))
    """
    name, *args = atom.split()
    return name, tuple(args)
