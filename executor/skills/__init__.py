"""Skills: what each plan action does in the world, registered explicitly by name.

The contract (:mod:`.contract`: :class:`Skill`, :class:`SkillCall`,
:class:`SkillResult`, :class:`SkillContext`, :class:`Needs`), the action table
(:mod:`.binding`), the default skills :data:`SKILLS` (:mod:`.defaults`), what a
reading says beyond its truth value (:mod:`.evidence`) and the hand camera as a
skill uses it (:mod:`.hand_camera`). A custom domain passes its own mapping of
skills; the names below are the package's public API.
"""

from executor.skills.binding import Binding, bindings, split_atom
from executor.skills.contract import (
    OBSTACLE,
    TARGET,
    Needs,
    Skill,
    SkillCall,
    SkillConfig,
    SkillContext,
    SkillError,
    SkillFn,
    SkillResult,
    SkillSet,
)
from executor.skills.defaults import (
    SKILLS,
    TRUTH_THRESHOLD,
    default_skill_set,
    gonear,
    grasp,
    observe,
    position_of,
    release,
    smell,
    standoff_pose,
    truth_of,
)

__all__ = [
    "OBSTACLE",
    "SKILLS",
    "TARGET",
    "TRUTH_THRESHOLD",
    "Binding",
    "Needs",
    "Skill",
    "SkillCall",
    "SkillConfig",
    "SkillContext",
    "SkillError",
    "SkillFn",
    "SkillResult",
    "SkillSet",
    "bindings",
    "default_skill_set",
    "gonear",
    "grasp",
    "observe",
    "position_of",
    "release",
    "smell",
    "split_atom",
    "standoff_pose",
    "truth_of",
]
