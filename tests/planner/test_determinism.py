"""The same input gives the same plan, byte for byte, whatever the run or the string hashing."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from planner import node_to_json
from planner.belief.factored import initial_worlds
from planner.classical.calls import PRODUCT_ACTIONS, PRODUCT_ATOMS, product_size
from planner.classical.script import ScriptedEngine, breadth_first
from planner.grounding.ground import ground
from planner.reading.pddl import read_problem_text
from planner.search.conditional import ConditionalSearch, SearchLimits

ROOT = Path(__file__).resolve().parents[2]

# A key in one of five boxes, a lamp nobody needs, two rooms: several worlds, sensing on the
# way, products of many worlds per call: a plan whose node count would vary with any
# choice made by the clock or by hashing.
DOMAIN = """
(define (domain keybox)
  (:requirements :strips :typing)
  (:types box room)
  (:constants hall - room)
  (:predicates (in ?r - room) (box-in ?b - box ?r - room) (key-in ?b - box)
               (near ?b - box) (door ?a ?b - room) (have-key) (lamp) (opened))
  (:action go
    :parameters (?a ?b - room)
    :precondition (and (in ?a) (door ?a ?b))
    :effect (and (not (in ?a)) (in ?b)))
  (:action approach
    :parameters (?b - box ?r - room)
    :precondition (and (in ?r) (box-in ?b ?r))
    :effect (near ?b))
  (:action look
    :parameters (?b - box)
    :precondition (near ?b)
    :observe (key-in ?b))
  (:action check-lamp
    :parameters ()
    :observe (lamp))
  (:action take
    :parameters (?b - box)
    :precondition (and (near ?b) (key-in ?b))
    :effect (have-key))
  (:action open-door
    :parameters ()
    :precondition (and (have-key) (in hall))
    :effect (opened)))
"""

PROBLEM = """
(define (problem keybox-5)
  (:domain keybox)
  (:objects b1 b2 b3 b4 b5 - box store - room)
  (:init (in hall) (door hall store) (door store hall)
    (box-in b1 hall) (box-in b2 store) (box-in b3 hall) (box-in b4 store) (box-in b5 store)
    (unknown (lamp))
    (oneof (key-in b1) (key-in b2) (key-in b3) (key-in b4) (key-in b5)))
  (:goal (opened)))
"""

SOLVE = """
import json, sys
import planner
from planner import node_to_json
result = planner.solve_files(sys.argv[1], sys.argv[2], engine=sys.argv[3], timeout=120)
assert result.status is planner.Status.SOLVED, result.message
print(json.dumps(node_to_json(result.plan), sort_keys=False))
"""


@pytest.fixture
def keybox(tmp_path):
    (tmp_path / "d.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(PROBLEM)
    return tmp_path / "d.pddl", tmp_path / "p.pddl"


def _plan_bytes(domain: Path, problem: Path, engine: str, hash_seed: int) -> bytes:
    env = {**os.environ, "PYTHONHASHSEED": str(hash_seed)}
    done = subprocess.run(
        [sys.executable, "-c", SOLVE, str(domain), str(problem), engine],
        capture_output=True,
        cwd=ROOT,
        env=env,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr.decode()[-2000:]
    return done.stdout


@pytest.mark.parametrize("engine", ["fast-downward", "pyperplan"])
def test_the_same_problem_gives_the_same_plan_bytes(keybox, engine):
    domain, problem = keybox
    # Separate processes with different string hashing: set and dict orders of names
    # change between them, the plan must not.
    runs = [_plan_bytes(domain, problem, engine, seed) for seed in (0, 1, 2)]
    assert len(set(runs)) == 1, [len(r) for r in runs]
    assert json.loads(runs[0])["action"]


def test_grounding_does_not_follow_string_hashing(keybox):
    domain, problem = keybox
    probe = (
        "import sys; from planner.reading.pddl import read_problem; "
        "from planner.grounding.ground import ground; "
        "t = ground(read_problem(sys.argv[1], sys.argv[2])); "
        "print([a.label for a in t.actions], t.atoms)"
    )
    outs = {
        subprocess.run(
            [sys.executable, "-c", probe, str(domain), str(problem)],
            capture_output=True,
            cwd=ROOT,
            env={**os.environ, "PYTHONHASHSEED": str(seed)},
            check=True,
            timeout=120,
        ).stdout
        for seed in (0, 7, 11)
    }
    assert len(outs) == 1


def test_the_search_on_a_scripted_engine_repeats_itself():
    task = ground(read_problem_text(DOMAIN, PROBLEM))
    texts = set()
    for _ in range(4):
        engine = ScriptedEngine(breadth_first(task), product=8)
        search = ConditionalSearch(
            task, engine, SearchLimits(deadline=time.monotonic() + 60)
        )
        texts.add(json.dumps(node_to_json(search.run(initial_worlds(task)))))
    assert len(texts) == 1


def test_product_size_follows_counts_only():
    task = ground(read_problem_text(DOMAIN, PROBLEM))
    atoms = len(task.atoms) + len(task.static_true)
    actions = sum(1 for a in task.actions if not a.is_sensing)
    expected = min(32, PRODUCT_ATOMS // atoms, PRODUCT_ACTIONS // actions)
    assert product_size(task, 32) == expected == product_size(task, 32)
    assert product_size(task, 1) == 1
