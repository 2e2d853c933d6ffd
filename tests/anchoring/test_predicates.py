import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from anchoring.predicates import (
    Categorical,
    Gaussian,
    Grounding,
    PredicateGrounding,
    Trapezoid,
    Triangle,
    UnknownPredicateError,
    trapezoid,
)

finite = st.floats(-1e3, 1e3, allow_nan=False)


@pytest.mark.parametrize(
    ("x", "expected"),
    [
        (0.5, 0.0),
        (1.0, 0.0),
        (1.5, 0.5),
        (2.0, 1.0),
        (2.5, 1.0),
        (3.5, 0.5),
        (4.5, 0.0),
    ],
)
def test_trapezoid_values(x, expected):
    assert Trapezoid(1.0, 2.0, 3.0, 4.0)(np.array([x]))[0] == pytest.approx(expected)


def test_vertical_edges_are_steps():
    mu = Trapezoid(0.0, 0.0, 1.0, 1.0)
    assert mu(np.array([-0.1, 0.0, 0.5, 1.0, 1.1])).tolist() == [0, 1, 1, 1, 0]


def test_triangle_and_gaussian_peak_at_their_centre():
    assert Triangle(0.0, 1.0, 3.0)(np.array([1.0, 2.0])).tolist() == [1.0, 0.5]
    g = Gaussian(2.0, 0.5)
    assert g(np.array([2.0]))[0] == 1.0
    assert g(np.array([2.5]))[0] == pytest.approx(np.exp(-0.5))


def test_gaussian_on_vectors_is_a_prototype():
    coffee = Gaussian((1.0, 0.0, 0.0), 0.3)
    degrees = coffee(np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]))
    assert degrees[0] == 1.0
    assert degrees[1] < 0.01


@pytest.mark.parametrize("hue", [0.98, 0.0, 0.02, 1.02, -0.01])
def test_periodic_red_wraps_around_the_hue_circle(hue):
    red = Trapezoid(-0.05, -0.02, 0.02, 0.05, period=1.0)
    assert red(np.array([hue]))[0] == pytest.approx(1.0)
    assert red(np.array([0.5]))[0] == 0.0


@pytest.mark.parametrize("hue", [345.0, 355.0, 0.0, 10.0, 19.0, 705.0, -5.0])
def test_a_hue_interval_may_wrap_around_zero(hue):
    red = Trapezoid(340.0, 350.0, 10.0, 20.0, period=360.0)
    same = Trapezoid(-20.0, -10.0, 10.0, 20.0, period=360.0)
    assert red(np.array([hue]))[0] == pytest.approx(same(np.array([hue]))[0])
    assert red(np.array([hue]))[0] > 0.0
    assert red(np.array([180.0]))[0] == 0.0


def test_a_wrapped_triangle_peaks_past_the_period_start():
    mu = Triangle(350.0, 0.0, 10.0, period=360.0)
    assert (mu.a, mu.b, mu.c) == (350.0, 360.0, 370.0)
    assert mu(np.array([0.0, 355.0, 5.0])).tolist() == [1.0, 0.5, 0.5]


def test_categorical_maps_labels_and_defaults():
    mu = Categorical({"cup": 1.0, "mug": 0.8}, default=0.1)
    assert mu(np.array(["cup", "mug", "box"], dtype=object)).tolist() == [1.0, 0.8, 0.1]


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Trapezoid(2.0, 1.0, 3.0, 4.0), "a <= b <= c <= d"),
        (lambda: Trapezoid(0.0, 1.0, 2.0, np.nan), "finite"),
        (lambda: Trapezoid(0.0, 1.0, 2.0, 3.0, period=2.0), "period"),
        (lambda: Trapezoid(0.0, 0.0, 0.0, 0.0, period=1.0), "period"),
        (lambda: Trapezoid(340.0, 350.0, 10.0, 20.0), "takes a period"),
        (lambda: Trapezoid(0.0, 300.0, 200.0, 10.0, period=360.0), "one period"),
        (lambda: Triangle(0.0, 0.0, 0.0), "a < c"),
        (lambda: Triangle(0.0, 2.0, 1.0), "a <= b <= c"),
        (lambda: Gaussian(0.0, 0.0), "sigma"),
        (lambda: Gaussian(((1.0,),), 1.0), "mean"),
        (lambda: Categorical({}), "at least one"),
        (lambda: Categorical({"cup": 1.5}), "not in"),
        (lambda: PredicateGrounding("", Gaussian(0.0, 1.0)), "attribute"),
        (lambda: PredicateGrounding("shape", Categorical({"a": 1.0}), 0), "component"),
        (lambda: PredicateGrounding("hsv", Gaussian(0.0, 1.0), -1), "component"),
    ],
)
def test_post_init_checks_fire(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def test_grounding_reads_vector_components_and_checks_shapes():
    black = PredicateGrounding("hsv", Trapezoid(0.0, 0.0, 0.15, 0.3), component=2)
    assert black.degree(np.array([0.0, 0.0, 0.1])) == 1.0
    assert black.degree(np.array([0.0, 0.0, 0.9])) == 0.0
    with pytest.raises(ValueError, match="component 2"):
        black.degrees(np.zeros((1, 2)))
    whole = PredicateGrounding("hsv", Trapezoid(0.0, 0.0, 0.15, 0.3))
    with pytest.raises(ValueError, match="give the grounding a component"):
        whole.degree(np.array([0.0, 0.0, 0.1]))
    smell = PredicateGrounding("odour", Gaussian((1.0, 0.0), 0.3))
    with pytest.raises(ValueError, match="size 2"):
        smell.degree(np.array([1.0, 0.0, 0.0]))


def test_context_dependent_predicates_use_the_object_type():
    g = Grounding()
    g.register("red", PredicateGrounding("hue", Trapezoid(0.9, 0.95, 1.0, 1.0)))
    g.register("red", PredicateGrounding("hue", Trapezoid(0.7, 0.8, 0.85, 0.9)), "wine")
    assert g.lookup("red").degree(0.97) == 1.0
    assert g.lookup("red", "suitcase").degree(0.97) == 1.0  # falls back to default
    assert g.lookup("red", "wine").degree(0.97) == 0.0
    assert g.lookup("red", "wine").degree(0.82) == 1.0
    assert "red" in g and g.predicates() == {"red"}


def test_unknown_predicate_error_names_the_predicate():
    g = Grounding()
    with pytest.raises(UnknownPredicateError, match="'heavy' has no grounding"):
        g.lookup("heavy")
    g.register("red", PredicateGrounding("hue", Gaussian(0.0, 0.1)), "wine")
    with pytest.raises(UnknownPredicateError, match="'red'.*'cup'"):
        g.lookup("red", "cup")


def test_registering_twice_is_an_error():
    g = Grounding()
    g.register("small", PredicateGrounding("w", Gaussian(0.0, 1.0)))
    with pytest.raises(ValueError, match="already grounded"):
        g.register("small", PredicateGrounding("w", Gaussian(0.0, 1.0)))
    with pytest.raises(TypeError):
        g.register("big", Gaussian(0.0, 1.0))  # type: ignore[arg-type]


@given(
    x=st.lists(finite, min_size=1, max_size=20),
    corners=st.lists(finite, min_size=4, max_size=4),
    period=st.one_of(st.none(), st.floats(1.0, 1e4)),
)
def test_trapezoid_degrees_stay_in_unit_interval(x, corners, period):
    a, b, c, d = sorted(corners)
    if period is not None and not 0 < d - a <= period:
        period = None
    degrees = Trapezoid(a, b, c, d, period)(np.array(x))
    assert np.all((degrees >= 0.0) & (degrees <= 1.0))


@given(
    x=st.lists(finite, min_size=1, max_size=20),
    mean=finite,
    sigma=st.floats(1e-3, 1e3),
)
def test_gaussian_degrees_stay_in_unit_interval(x, mean, sigma):
    degrees = Gaussian(mean, sigma)(np.array(x))
    assert np.all((degrees >= 0.0) & (degrees <= 1.0))


@given(st.floats(-10, 10), st.floats(0.01, 5.0), st.floats(-10, 10))
def test_a_value_at_the_peak_scores_at_least_as_high_as_a_perturbed_one(c, w, delta):
    for mu in (
        Triangle(c - w, c, c + w),
        Gaussian(c, w),
        Trapezoid(c - w, c, c, c + w),
    ):
        assert mu(np.array([c]))[0] >= mu(np.array([c + delta]))[0]


def test_trapezoid_function_matches_the_class():
    x = np.linspace(-1, 5, 61)
    np.testing.assert_array_equal(trapezoid(x, 0, 1, 2, 4), Trapezoid(0, 1, 2, 4)(x))
