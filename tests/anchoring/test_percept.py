import math

import numpy as np
import pytest

from anchoring.percept import (
    InvalidPerceptError,
    Percept,
    percepts_from_records,
    validate_covariance,
)


def good(**overrides):
    fields = {
        "id": "p1",
        "sensor": "camera",
        "timestamp": 1.0,
        "attributes": {"position": [1.0, 2.0, 0.5], "shape": "cup", "width": 0.1},
        "covariances": {"position": np.eye(3) * 1e-4},
    }
    fields.update(overrides)
    return fields


def test_percept_freezes_values_into_read_only_arrays():
    p = Percept(**good())
    assert p.attributes["width"] == 0.1
    assert isinstance(p.attributes["position"], np.ndarray)
    with pytest.raises(ValueError):
        p.attributes["position"][0] = 9.0
    with pytest.raises(TypeError):
        p.attributes["width"] = 2.0  # type: ignore[index]
    np.testing.assert_array_equal(p.position(), [1.0, 2.0, 0.5])
    assert p.position("width") is None


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("where", ["scalar", "vector"])
def test_non_finite_attribute_is_rejected_naming_it(bad, where):
    attributes = {"position": [0.0, 0.0], "width": 0.1}
    if where == "scalar":
        attributes["width"] = bad
    else:
        attributes["position"] = [0.0, bad]
    name = "width" if where == "scalar" else "position"
    with pytest.raises(InvalidPerceptError, match=f"'{name}' holds NaN or infinite"):
        Percept("p", "camera", 0.0, attributes)


@pytest.mark.parametrize(
    ("cov", "message"),
    [
        ([[1.0, 0.5], [0.0, 1.0]], "not symmetric"),
        ([[1.0, 2.0], [2.0, 1.0]], "not positive definite"),
        ([[0.0, 0.0], [0.0, 0.0]], "not positive definite"),
        ([[-1.0, 0.0], [0.0, 1.0]], "not positive definite"),
        ([[math.nan, 0.0], [0.0, 1.0]], "NaN or infinite"),
        (np.eye(3), "must be 2x2"),
        ([1.0, 2.0], "square matrix"),
    ],
)
def test_bad_covariance_is_rejected(cov, message):
    with pytest.raises(InvalidPerceptError, match=message):
        Percept("p", "camera", 0.0, {"position": [0.0, 1.0]}, {"position": cov})


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"id": ""}, "id must be"),
        ({"sensor": ""}, "sensor"),
        ({"timestamp": math.nan}, "timestamp"),
        ({"attributes": {}}, "no attributes"),
        ({"attributes": {"flag": True}}, "bool"),
        ({"attributes": {"shape": ""}}, "empty label"),
        ({"attributes": {"m": [[1.0]]}}, "number or a vector"),
        ({"covariances": {"missing": np.eye(1)}}, "unknown attribute"),
        ({"covariances": {"shape": np.eye(1)}}, "label attribute"),
    ],
)
def test_post_init_checks_fire(overrides, message):
    with pytest.raises(InvalidPerceptError, match=message):
        Percept(**good(**overrides))


def test_validate_covariance_symmetrises_and_freezes():
    cov = validate_covariance([[2.0, 1.0], [1.0, 2.0]], 2)
    assert not cov.flags.writeable
    np.testing.assert_array_equal(cov, cov.T)


def test_records_with_drop_policy_are_dropped_and_counted():
    records = [
        good(id="a"),
        good(id="b", attributes={"position": [math.nan, 0.0, 0.0]}, covariances={}),
        {"id": "c", "sensor": "camera"},  # missing keys
        good(id="d"),
    ]
    batch = percepts_from_records(records, on_invalid="drop")
    assert [p.id for p in batch.percepts] == ["a", "d"]
    assert batch.dropped == 2
    assert [r.record_id for r in batch.rejected] == ["b", "c"]
    assert "NaN" in batch.rejected[0].reason
    assert "missing key" in batch.rejected[1].reason


def test_records_with_raise_policy_raise_on_the_first_bad_one():
    records = [good(id="a"), good(id="b", timestamp=math.inf)]
    with pytest.raises(InvalidPerceptError, match="timestamp"):
        percepts_from_records(records)


@pytest.mark.parametrize("policy", ["raise", "drop"])
def test_duplicate_ids_in_one_cycle_are_an_error(policy):
    with pytest.raises(InvalidPerceptError, match="appears twice"):
        percepts_from_records([good(), good()], on_invalid=policy)


def test_unknown_policy_is_an_error():
    with pytest.raises(ValueError, match="on_invalid"):
        percepts_from_records([], on_invalid="ignore")  # type: ignore[arg-type]
