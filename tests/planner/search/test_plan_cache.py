from planner.belief.factored import Belief, initial_worlds
from planner.grounding.ground import ground
from planner.reading.pddl import read_problem
from planner.search.plan_cache import SuffixCache

from ..cases import WORLDS


def coffee():
    task = ground(
        read_problem(WORLDS / "coffee/domain.pddl", WORLDS / "coffee/problem.pddl")
    )
    visible = ((1 << len(task.atoms)) - 1) & ~sum(1 << a for a in task.hidden)
    return task, visible, initial_worlds(task)


def labels(task, plan):
    return [task.actions[i].label for i in plan]


def test_a_suffix_serves_states_that_differ_only_in_what_it_never_reads():
    task, visible, worlds = coffee()
    cache = SuffixCache(task, visible)
    world = next(w for w in worlds if w >> task.atoms.index(("coffee", ("cup2",))) & 1)
    plan = tuple(task.by_label[x] for x in ("gonear cup2", "grasp cup2"))
    cache.add(world, plan)
    near_cup1 = task.actions[task.by_label["gonear cup1"]].apply(world)
    [(state, suffix)] = cache.find(Belief.of_states([near_cup1]), limit=1)
    assert state == near_cup1 and labels(task, suffix.actions) == [
        "gonear cup2",
        "grasp cup2",
    ]


def test_a_suffix_does_not_serve_a_world_that_differs_in_what_it_reads():
    task, visible, worlds = coffee()
    cache = SuffixCache(task, visible)
    coffee2 = task.atoms.index(("coffee", ("cup2",)))
    world = next(w for w in worlds if w >> coffee2 & 1)
    other = next(w for w in worlds if not w >> coffee2 & 1)
    cache.add(world, tuple(task.by_label[x] for x in ("gonear cup2", "grasp cup2")))
    assert cache.find(Belief.of_states([other]), limit=3) == []
