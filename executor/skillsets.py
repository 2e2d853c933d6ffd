"""The skill sets a scenario can name, registered explicitly (plain mapping).

A scenario's ``skills`` names one entry; each run makes a fresh set, so skills that
keep state over a run (the library's cart layout and relation) start clean.
"""

from __future__ import annotations

from collections.abc import Callable

from executor.library import LibrarySkills
from executor.skills import SKILLS, SkillSet

#: Skill-set name -> a factory of a fresh set for one run.
SKILL_SETS: dict[str, Callable[[], SkillSet]] = {
    "default": lambda: SkillSet(SKILLS),
    "library": lambda: LibrarySkills().skill_set(),
}
