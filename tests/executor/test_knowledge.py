import pytest

import planner
from executor.knowledge import KnowledgeBase, KnowledgeError, replace_init
from tests.executor import cases


@pytest.fixture
def kb() -> KnowledgeBase:
    return KnowledgeBase(cases.DOMAIN, cases.PROBLEM)


def test_effects_make_preconditions_known(kb) -> None:
    assert "not known to hold" in kb.check("observe p")
    kb.apply("gonear p")
    assert kb.check("observe p") is None
    kb.apply("gonear q")
    assert kb.holds("near p") is False and kb.holds("near q") is True


def test_an_observation_decides_the_oneof(kb) -> None:
    assert kb.holds("tagged q") is None
    kb.observe("tagged p", False)
    assert kb.holds("tagged q") is True


def test_a_contradicting_observation_is_an_error(kb) -> None:
    kb.observe("tagged p", True)
    with pytest.raises(KnowledgeError, match="observed False, known True"):
        kb.observe("tagged p", False)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda kb: kb.apply("fly p"), "no action 'fly p'"),
        (lambda kb: kb.holds("shiny p"), "no atom 'shiny p'"),
        (lambda kb: kb.observe("shiny p", True), "no atom 'shiny p'"),
    ],
)
def test_unknown_names_are_errors(kb, call, message) -> None:
    with pytest.raises(KnowledgeError, match=message):
        call(kb)


def test_the_restated_problem_keeps_what_is_open(kb) -> None:
    assert "(oneof (tagged p) (tagged q))" in " ".join(kb.init_items())
    kb.apply("gonear p")
    kb.observe("tagged p", False)
    text = kb.problem_text()
    assert "(tagged q)" in text and "oneof" not in text and "(near p)" in text
    result = planner.solve(planner.read_problem_text(cases.DOMAIN, text))
    assert planner.to_tree(result.plan).splitlines()[0] == "gonear q"


def test_replace_init_needs_an_init() -> None:
    with pytest.raises(KnowledgeError, match="no \\(:init"):
        replace_init("(define (problem p) (:goal (a)))", [])


def test_bad_pddl_is_a_knowledge_error() -> None:
    with pytest.raises(KnowledgeError):
        KnowledgeBase(cases.DOMAIN, "(define (problem")


def test_a_forgotten_observation_is_unknown_and_so_is_what_it_implied(kb) -> None:
    kb.observe("tagged p", False)
    assert kb.holds("tagged q") is True
    kb.forget("tagged p")
    assert kb.holds("tagged p") is None and kb.holds("tagged q") is None
    kb.forget("tagged q")  # not observed: nothing changes
    with pytest.raises(KnowledgeError, match="no atom"):
        kb.forget("tagged z")


def test_a_contradiction_forgotten_away_is_corrected(kb) -> None:
    kb.observe("tagged p", False)
    with pytest.raises(KnowledgeError, match="observations contradict the problem"):
        kb.correct("tagged q", False)
    kb.forget("tagged p")
    kb.correct("tagged q", False)
    assert kb.holds("tagged p") is True
