"""The hand camera's holder measurements of a visit, combined and fed to the relation."""

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pytest

import worlds
from anchoring.poses import PoseEstimate
from anchoring.relations import RelationNet
from executor.scenarios.library.relation import HolderRelation, fuse_positions
from executor.trace import Trace

CART = np.array([0.6, -0.8, 0.0])
HOLDER = np.array([1.6, -0.2, 0.0])
#: Head-camera detections (seed 000, Sec. III), the hand camera, the parking.
SIGMA_CART = np.diag([0.000225, 0.0004, 1e-6])
SIGMA_HOLDER = np.diag([0.001, 0.0008, 1e-6])
SIGMA_HAND = np.diag([0.0004, 0.0002, 1e-6])
PARKING = 0.02
#: Monte Carlo visits (a variance's standard error is then about 6%).
RUNS = 600


@dataclass
class StillWorld:
    """The port's two calls the relation makes: the believed pose and the time."""

    time: float = 0.0

    def pose_belief(self) -> worlds.Pose2D:
        return worlds.Pose2D(0.0, 0.0, 0.0)


def hand_percept(position: np.ndarray, pid: int) -> worlds.Percept:
    cov = np.zeros((3, 3))
    cov[:2, :2] = SIGMA_HAND[:2, :2]
    return worlds.Percept(
        pid,
        "hand_camera",
        0.0,
        worlds.Technique.STEREO,
        "holder",
        {},
        (float(position[0]), float(position[1]), 0.7),
        tuple(map(tuple, cov)),
    )


def visit(rng: np.random.Generator, looks: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Relate cart and holder, see the cart again, visit the holder with ``looks``.

    Each epoch's parking shifts the believed frame by its own error; every
    detection has its own noise. Returns the refined relation's planar error
    (from the true relation) and its reported covariance; None if the gate
    rejected the visit's observation.
    """
    net = RelationNet()
    ctx = SimpleNamespace(world=StillWorld(), trace=Trace(), relations=net)
    noise = lambda cov: np.append(rng.multivariate_normal([0, 0], cov[:2, :2]), 0.0)  # noqa: E731
    net.ground(PoseEstimate("cart", CART + noise(SIGMA_CART), SIGMA_CART, 0))
    net.ground(PoseEstimate("holder", HOLDER + noise(SIGMA_HOLDER), SIGMA_HOLDER, 0))
    relation = HolderRelation((PARKING, 0.0))
    net.robot_moved()
    shift = np.append(rng.normal(0.0, PARKING, 2), 0.0)
    net.ground(PoseEstimate("cart", CART + shift + noise(SIGMA_CART), SIGMA_CART, 1))
    relation.cart_seen(ctx)
    net.robot_moved()
    shift = np.append(rng.normal(0.0, PARKING, 2), 0.0)
    for k in range(looks):
        relation.holder_measured(
            ctx, hand_percept(HOLDER + shift + noise(SIGMA_HAND), k)
        )
    if not net.graph.has_edge("cart", "holder"):
        return None  # beyond the gate (0.999): taken for an unseen movement
    refined = net.relation("cart", "holder")
    return refined.mean[:2] - (HOLDER - CART)[:2], refined.cov[:2, :2]


def test_two_measurements_combine_below_either_and_match_monte_carlo() -> None:
    rng = np.random.default_rng(3)
    truth = HOLDER[:2]
    samples, cov = [], None
    for _ in range(2000):
        a = HOLDER + np.append(rng.multivariate_normal([0, 0], SIGMA_HOLDER[:2, :2]), 0)
        b = HOLDER + np.append(rng.multivariate_normal([0, 0], SIGMA_HAND[:2, :2]), 0)
        mean, cov = fuse_positions(a, SIGMA_HOLDER, b, SIGMA_HAND)
        samples.append(mean[:2] - truth)
    assert cov is not None
    assert np.all(np.diag(cov)[:2] < np.diag(SIGMA_HAND)[:2])
    np.testing.assert_allclose(
        np.cov(np.array(samples).T), cov[:2, :2], rtol=0.12, atol=1e-5
    )


def test_a_visit_s_second_look_refines_the_relation_and_matches_monte_carlo() -> None:
    """Both looks of a visit refine the relation once: its spread matches the cov."""
    rng = np.random.default_rng(7)
    one = visit(rng, 1)
    assert one is not None
    errors, reported = [], None
    for _ in range(RUNS):
        outcome = visit(rng, 2)
        if outcome is not None:
            errors.append(outcome[0])
            reported = outcome[1]
    assert reported is not None and len(errors) >= 0.99 * RUNS
    prior = SIGMA_CART[:2, :2] + SIGMA_HOLDER[:2, :2]  # the relation of epoch 0
    assert np.all(np.diag(reported) < np.diag(one[1]))
    assert np.all(np.diag(one[1]) < np.diag(prior))
    observed = np.cov(np.array(errors).T)
    np.testing.assert_allclose(np.diag(observed), np.diag(reported), rtol=0.17)


def test_the_relation_is_refined_once_per_cart_detection() -> None:
    rng = np.random.default_rng(0)
    net = RelationNet()
    trace = Trace()
    ctx = SimpleNamespace(world=StillWorld(), trace=trace, relations=net)
    net.ground(PoseEstimate("cart", CART, SIGMA_CART, 0))
    net.ground(PoseEstimate("holder", HOLDER, SIGMA_HOLDER, 0))
    relation = HolderRelation((PARKING, 0.0))
    net.robot_moved()
    net.ground(PoseEstimate("cart", CART, SIGMA_CART, 1))
    relation.cart_seen(ctx)
    net.robot_moved()
    for k in range(3):
        noisy = HOLDER + np.append(rng.normal(0.0, 0.01, 2), 0.0)
        relation.holder_measured(ctx, hand_percept(noisy, k))
    assert relation.refinements == 1
    refines = trace.of_kind("refine")
    assert [r["measurements"] for r in refines] == [1, 2, 3]
    grounded = [r for r in trace.of_kind("anchoring") if r["operation"] == "hand"]
    assert [r["measurements"] for r in grounded] == [1, 2, 3]
    holder = net.estimate("holder")
    assert holder is not None
    assert holder.cov[0, 0] == pytest.approx(SIGMA_HAND[0, 0] / 3, rel=1e-3)
    net.robot_moved()  # the next visit, without a new cart detection
    relation.holder_measured(ctx, hand_percept(HOLDER, 9))
    assert relation.refinements == 1 and len(trace.of_kind("refine")) == 3
