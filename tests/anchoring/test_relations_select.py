"""Which object to detect for the next task, and the fallback when detection fails."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring.accuracy import AccuracyRequirement
from anchoring.poses import PoseEstimate
from anchoring.relations.net import RelationNet
from anchoring.relations.relation import NetConfig, RelationError
from anchoring.relations.select import (
    DetectionTechnique,
    detect_with_fallback,
    rank_detections,
)

DEG2 = np.radians(1.0) ** 2
CART = np.array([0.6, -0.8, np.radians(90)])
HOLDER = np.array([1.6, -0.2, np.radians(5)])
TABLE = np.array([3.0, 2.0, 0.0])
MARKER = DetectionTechnique("marker", np.diag([1e-5, 1e-5, 0.2 * DEG2]))
STEREO = DetectionTechnique("stereo", np.diag([0.000225, 0.0004, 5 * DEG2]))
COLOUR = DetectionTechnique("colour", np.diag([0.004, 0.004, 20 * DEG2]))
REQ = AccuracyRequirement((0.05, 0.05, np.inf), level=0.9, mode="axes")
TECHNIQUES = {"cart": [MARKER, STEREO], "holder": [COLOUR], "table": [MARKER]}


@pytest.fixture
def net() -> RelationNet:
    """Cart and holder related; the table known but unrelated; robot moved since."""
    net = RelationNet(NetConfig(accuracy_mode="axes"))
    net.ground(PoseEstimate("cart", CART, STEREO.cov, 0))
    net.ground(PoseEstimate("holder", HOLDER, STEREO.cov, 0))
    net.robot_moved()
    net.ground(PoseEstimate("table", TABLE, MARKER.cov, 1))
    net.robot_moved()
    return net


def test_options_are_ranked_by_the_accuracy_of_the_needed_objects(net) -> None:
    options = rank_detections(net, ["holder"], TECHNIQUES, REQ)
    ranked = [(o.symbol, o.technique) for o in options]
    # The marker on the cart beats looking at the holder itself with colour.
    assert ranked[0] == ("cart", "marker")
    colour = options[ranked.index(("holder", "colour"))]
    assert colour.accuracy == pytest.approx(REQ.accuracy(COLOUR.cov))
    assert [o.accuracy for o in options] == sorted(
        (o.accuracy for o in options), reverse=True
    )
    table = next(o for o in options if o.symbol == "table")
    assert table.accuracy == 0.0 and not table.sufficient


def test_predicted_accuracy_is_the_propagated_covariance(net) -> None:
    options = rank_detections(net, ["holder", "cart"], TECHNIQUES, REQ)
    best = options[0]
    probe = RelationNet(NetConfig(accuracy_mode="axes"))
    probe.ground(PoseEstimate("cart", CART, STEREO.cov, 0))
    probe.ground(PoseEstimate("holder", HOLDER, STEREO.cov, 0))
    probe.robot_moved()
    probe.ground(PoseEstimate(best.symbol, CART, MARKER.cov, 1))
    expected = REQ.accuracy(probe.estimate("holder").cov)
    assert dict(best.accuracies)["holder"] == pytest.approx(expected)
    assert dict(best.accuracies)["cart"] == pytest.approx(REQ.accuracy(MARKER.cov))
    assert best.accuracy == min(a for _, a in best.accuracies)


def test_fallback_to_the_next_related_object_when_detection_fails(net) -> None:
    options = rank_detections(net, ["cart"], TECHNIQUES, REQ)
    tried = []

    def detect(option):
        tried.append((option.symbol, option.technique))
        if option.symbol == "cart":
            return None  # the cart cannot be seen from here
        mean = {"holder": HOLDER, "table": TABLE}[option.symbol]
        return PoseEstimate(option.symbol, mean, COLOUR.cov, net.epoch)

    outcome = detect_with_fallback(net, options, detect)
    assert [o.symbol for o in outcome.failed] == ["cart", "cart"]
    assert outcome.chosen.symbol == "holder"
    assert ("table", "marker") not in tried  # unrelated: never worth detecting
    cart = net.estimate("cart")
    assert cart.source == "derived" and np.allclose(cart.mean, CART)
    assert "cart" in outcome.report.derived


def test_all_detections_failing_is_reported(net) -> None:
    options = rank_detections(net, ["cart"], TECHNIQUES, REQ)
    outcome = detect_with_fallback(net, options, lambda option: None)
    assert outcome.chosen is None and outcome.report is None
    assert len(outcome.failed) == 3
    assert net.estimate("cart") is None


def test_detection_of_the_wrong_object_is_refused(net) -> None:
    options = rank_detections(net, ["cart"], TECHNIQUES, REQ)

    def wrong(option):
        return PoseEstimate("table", TABLE, MARKER.cov, net.epoch)

    with pytest.raises(RelationError, match="asked to detect 'cart'"):
        detect_with_fallback(net, options, wrong)


def test_needed_objects_are_required(net) -> None:
    with pytest.raises(RelationError, match="at least one"):
        rank_detections(net, [], TECHNIQUES, REQ)


@pytest.mark.parametrize(
    ("name", "cov", "message"),
    [
        ("", np.eye(3), "name"),
        ("x", np.eye(2), "3x3 or 6x6"),
        ("x", np.diag([1.0, 0.0, 1.0]), "positive definite"),
    ],
)
def test_technique_checks_fire(name: str, cov: np.ndarray, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        DetectionTechnique(name, cov)


def test_each_needed_object_may_have_its_own_requirement(net) -> None:
    loose = AccuracyRequirement((0.5, 0.5), level=0.9)
    tight = AccuracyRequirement((0.001, 0.001), level=0.9)
    options = rank_detections(
        net, ["holder", "cart"], TECHNIQUES, {"holder": loose, "cart": tight}
    )
    by = {(o.symbol, o.technique): dict(o.accuracies) for o in options}
    # The cart's marker: the holder through the relation is within the loose
    # tolerance, the cart itself not within 1 mm at 90 %.
    marker = by[("cart", "marker")]
    assert marker["holder"] > 0.9 > marker["cart"]
    assert not any(o.sufficient for o in options)
    planar = rank_detections(net, ["holder"], TECHNIQUES, {"holder": loose})
    assert planar[0].sufficient  # a 2-axis requirement reads the x-y block
