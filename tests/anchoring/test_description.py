import pytest
from anchoring_cases import scene_grounding

from anchoring.description import SymbolicDescription, a, describe, the
from anchoring.predicates import UnknownPredicateError


def test_definite_and_indefinite_constructors():
    assert the("cup", "coffee").definite
    assert not a("cup").definite
    assert describe(["cup"], definite=False) == a("cup")
    assert str(a("small", "black", "suitcase")) == "a {black, small, suitcase}"


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"predicates": frozenset()}, ValueError, "at least one"),
        ({"predicates": "cup"}, TypeError, "not one string"),
        ({"predicates": frozenset({""})}, ValueError, "non-empty"),
        ({"predicates": frozenset({"cup"}), "definite": 1}, TypeError, "bool"),
        (
            {"predicates": frozenset({"cup"}), "object_type": ""},
            ValueError,
            "object_type",
        ),
    ],
)
def test_post_init_checks_fire(kwargs, error, message):
    with pytest.raises(error, match=message):
        SymbolicDescription(**kwargs)


def test_groundings_and_attributes_of_a_description():
    g = scene_grounding()
    description = the("suitcase", "small", "black")
    assert list(description.groundings(g)) == ["black", "small", "suitcase"]
    assert description.attributes(g) == {"hsv", "size", "shape"}
    wine = the("red", object_type="wine")
    assert wine.groundings(g)["red"] is g.lookup("red", "wine")


def test_ungrounded_predicate_is_named():
    with pytest.raises(UnknownPredicateError, match="'striped'"):
        the("cup", "striped").groundings(scene_grounding())


def test_with_predicates_returns_a_new_description():
    d = the("cup")
    e = d.with_predicates("coffee")
    assert d.predicates == {"cup"} and e.predicates == {"cup", "coffee"} and e.definite
