"""Relations, the relation net, re-anchoring over paths and every invalidation rule."""

from __future__ import annotations

import doctest

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.poses import GROUPS, PoseEstimate, Space, se2_compose, se2_relative
from anchoring.poses_se3 import se3_exp
from anchoring.relations import fusion as relations_fusion
from anchoring.relations import reanchor as relations_reanchor
from anchoring.relations import relation
from anchoring.relations.fusion import fuse_paths
from anchoring.relations.net import RelationNet
from anchoring.relations.reanchor import reanchor
from anchoring.relations.relation import (
    ContradictionError,
    NetConfig,
    Relation,
    RelationError,
    fuse_relation,
    relation_from,
)

DEG2 = np.radians(1.0) ** 2
CART_COV = np.diag([0.000225, 0.0004, 5 * DEG2])
HOLDER_COV = np.diag([0.001, 0.0008, 5 * DEG2])
CART = np.array([0.6, -0.8, np.radians(90)])
HOLDER = np.array([1.6, -0.2, np.radians(5)])
#: "axes" accuracy is closed form, which keeps the many-run tests fast.
FAST = NetConfig(accuracy_mode="axes")


def est(symbol, mean, cov=CART_COV, epoch=0, source="detected", time=0.0):
    return PoseEstimate(symbol, np.asarray(mean, float), cov, epoch, time, source)


def test_doctests_pass() -> None:
    result = doctest.testmod(relation)
    assert result.attempted > 0
    assert result.failed == 0


def rel(**kwargs) -> Relation:
    args = {
        "reference": "cart",
        "target": "holder",
        "mean": np.zeros(3),
        "cov": np.eye(3),
        "epoch": 0,
        "time": 0.0,
        "probability": 0.5,
    }
    args.update(kwargs)
    return Relation(**args)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"reference": ""}, "reference"),
        ({"target": "cart"}, "two anchors"),
        ({"mean": np.zeros(5)}, "shape"),
        ({"cov": np.array([[1.0, 1, 0], [0, 1, 0], [0, 0, 1]])}, "not symmetric"),
        ({"cov": np.zeros((3, 3))}, "positive definite"),
        ({"probability": 1.5}, "probability"),
        ({"observations": 0}, "observations"),
        ({"epoch": -1}, "epoch"),
    ],
)
def test_relation_checks_fire(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        rel(**kwargs)


@pytest.mark.parametrize(
    ("a", "b", "message"),
    [
        (est("cart", CART), est("holder", HOLDER, epoch=1), "different robot poses"),
        (est("cart", CART), est("cart", HOLDER), "twice"),
        (est("cart", CART), est("holder", np.eye(4), np.eye(6)), "se3"),
        (est("cart", CART), est("holder", HOLDER, source="derived"), "derived"),
    ],
)
def test_relation_from_refuses_bad_pairs(a, b, message: str) -> None:
    with pytest.raises(RelationError, match=message):
        relation_from(a, b, FAST)


def test_relation_signature_is_the_relative_pose_with_propagated_covariance() -> None:
    cart = est("cart", CART, time=1.0)
    r = relation_from(cart, est("holder", HOLDER, HOLDER_COV, time=2.0))
    mean, ja, jb = se2_relative(CART, HOLDER)
    assert np.allclose(r.mean, mean)
    assert np.allclose(r.cov, ja @ CART_COV @ ja.T + jb @ HOLDER_COV @ jb.T)
    assert r.time == 2.0  # t = max(t1, t2), Definition 2
    assert 0.0 < r.probability < 1.0


def test_inverse_relation_against_sampling() -> None:
    rng = np.random.default_rng(11)
    r = relation_from(est("cart", CART), est("holder", HOLDER, HOLDER_COV), FAST)
    back = r.inverse()
    assert (back.reference, back.target) == ("holder", "cart")
    assert np.allclose(back.inverse().mean, r.mean)
    assert np.allclose(back.inverse().cov, r.cov)
    samples = rng.multivariate_normal(r.mean, r.cov, size=40_000)
    inv, _ = GROUPS[Space.SE2].inverse(samples)
    err = GROUPS[Space.SE2].difference(np.broadcast_to(back.mean, inv.shape), inv)
    assert np.allclose(np.cov(err.T), back.cov, atol=0.04 * np.abs(back.cov).max())


def test_net_reads_edges_both_ways() -> None:
    net = RelationNet(FAST)
    net.ground(est("cart", CART))
    net.ground(est("holder", HOLDER, HOLDER_COV))
    forward, backward = net.relation("cart", "holder"), net.relation("holder", "cart")
    assert np.allclose(GROUPS[Space.SE2].inverse(forward.mean)[0], backward.mean)
    assert {r.target for r in net.relations_of("holder")} == {"cart"}
    with pytest.raises(KeyError, match="no relation"):
        net.relation("cart", "table")


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.lists(st.integers(1, 4), min_size=1, max_size=5))
def test_path_fusion_is_never_worse_than_the_best_path(seed: int, sizes: list) -> None:
    rng = np.random.default_rng(seed)
    group = GROUPS[Space.SE2]
    m = sum(sizes)
    root = rng.normal(size=(m, 3, 3)) * 0.05
    covs = root @ np.swapaxes(root, -1, -2) + 1e-4 * np.eye(3)
    means = rng.normal(size=(m, 3)) * 0.01
    starts = np.cumsum([0, *sizes[:-1]])
    x, p, d2 = fuse_paths(means, covs, starts, group)
    assert x.shape == (len(sizes), 3) and p.shape == (len(sizes), 3, 3)
    assert np.allclose(p, np.swapaxes(p, -1, -2))
    assert np.all(np.linalg.eigvalsh(p) > 0)
    dets = np.linalg.det(covs)
    for g, (start, size) in enumerate(zip(starts, sizes, strict=True)):
        assert np.linalg.det(p[g]) <= dets[start : start + size].min() * (1 + 1e-9)
        if size == 1:
            assert np.array_equal(p[g], covs[start])
            assert np.array_equal(x[g], means[start])
    assert np.all(d2 >= 0) and np.all(d2[starts] == 0)


def test_path_fusion_is_a_weighted_information_mean() -> None:
    """Two equal, agreeing estimates fuse to the same covariance (no double count)."""
    group = GROUPS[Space.SE2]
    cov = np.diag([1e-3, 2e-3, 1e-2])
    x, p, _ = fuse_paths(np.zeros((2, 3)), np.stack([cov, cov]), np.array([0]), group)
    assert np.allclose(p[0], cov)  # a Kalman fusion would claim cov / 2
    assert np.allclose(x[0], 0.0)


def chain_net(config: NetConfig = FAST) -> tuple[RelationNet, dict[str, np.ndarray]]:
    """A chain a - b - c - d, each pair seen together from one robot pose."""
    truth = {
        "a": np.array([0.0, 0.0, 0.3]),
        "b": np.array([1.0, 0.5, -0.2]),
        "c": np.array([1.5, 1.5, 1.0]),
        "d": np.array([2.5, 1.0, 2.0]),
    }
    net = RelationNet(config)
    for first, second in [("a", "b"), ("b", "c"), ("c", "d")]:
        net.ground(est(first, truth[first], epoch=net.epoch))
        net.ground(est(second, truth[second], HOLDER_COV, epoch=net.epoch))
        net.robot_moved()
    return net, truth


def test_robot_move_obsoletes_anchors_but_keeps_relations() -> None:
    net, _ = chain_net()
    assert all(net.estimate(s) is None for s in "abcd")
    assert all(net.last_known(s) is not None for s in "abcd")
    assert net.graph.number_of_edges() == 3
    with pytest.raises(RelationError, match="robot_moved"):
        net.ground(est("a", np.zeros(3), epoch=0))


def test_multi_hop_reanchoring_matches_monte_carlo() -> None:
    """Analytic multi-hop propagation against a sampling reference of the same chain."""
    net, truth = chain_net()
    report = net.ground(est("a", truth["a"], epoch=net.epoch))
    assert set(report.derived) == {"b", "c", "d"}
    derived = net.estimate("d")
    assert derived.source == "derived"
    assert np.allclose(derived.mean, truth["d"])
    assert net.reanchoring.hops[net.reanchoring.index("d")] == 3
    rng = np.random.default_rng(5)
    n = 20_000

    def draw(symbol, cov):
        return rng.multivariate_normal(truth[symbol], cov, size=n)

    r_ab = se2_relative(draw("a", CART_COV), draw("b", HOLDER_COV))[0]
    r_bc = se2_relative(draw("b", CART_COV), draw("c", HOLDER_COV))[0]
    r_cd = se2_relative(draw("c", CART_COV), draw("d", HOLDER_COV))[0]
    pose = draw("a", CART_COV)
    for r in (r_ab, r_bc, r_cd):
        pose = se2_compose(pose, r)[0]
    err = GROUPS[Space.SE2].difference(np.broadcast_to(truth["d"], pose.shape), pose)
    sampled = np.cov(err.T)
    tol = 0.05 * np.abs(sampled).max()
    assert np.allclose(sampled, derived.cov, rtol=0.1, atol=tol)


def diamond(config: NetConfig = FAST, rng: np.random.Generator | None = None):
    """a, b, c seen together; then b, c, d; then only a: d has two shortest paths."""
    truth = {
        "a": np.array([0.0, 0.0, 0.0]),
        "b": np.array([1.0, 1.0, 0.5]),
        "c": np.array([1.0, -1.0, -0.5]),
        "d": np.array([2.0, 0.0, 1.0]),
    }

    def seen(symbol: str, epoch: int) -> PoseEstimate:
        mean = truth[symbol]
        if rng is not None:
            mean = rng.multivariate_normal(mean, CART_COV)
        return est(symbol, mean, CART_COV, epoch)

    net = RelationNet(config)
    for group in ("abc", "bcd"):
        for symbol in group:
            net.ground(seen(symbol, net.epoch))
        net.robot_moved()
    net.ground(seen("a", net.epoch))
    return net, truth


def test_two_paths_are_fused_conservatively() -> None:
    net, truth = diamond()
    fused = net.estimate("d")
    assert set(net.reanchoring.parents_of("d")) == {"b", "c"}
    assert np.allclose(fused.mean, truth["d"], atol=1e-9)
    # Each single path's covariance, for comparison.
    singles = []
    for mid in ("b", "c"):
        g = net.graph.edge_subgraph([("a", mid), (mid, "d")]).copy()
        one = reanchor(g, {"a": net.estimate("a")})
        singles.append(one.estimate("d").cov)
    assert np.linalg.det(fused.cov) <= min(np.linalg.det(c) for c in singles) * 1.0001


def test_fused_covariance_is_consistent_despite_shared_errors() -> None:
    """Covariance intersection never claims less error than the sampled truth.

    The diamond's two paths share the root's detection error and, per epoch, the
    detection errors of b and c; each run draws fresh detections.
    """
    rng = np.random.default_rng(21)
    _, truth = diamond()
    errors, covs = [], []
    for _ in range(300):

        def seen(symbol: str, epoch: int) -> PoseEstimate:
            mean = rng.multivariate_normal(truth[symbol], CART_COV)
            return est(symbol, mean, CART_COV, epoch)

        first = {s: seen(s, 0) for s in "abc"}
        second = {s: seen(s, 1) for s in "bcd"}
        g = nx.Graph()
        for ref, tgt, views in [
            ("a", "b", first),
            ("a", "c", first),
            ("b", "d", second),
            ("c", "d", second),
        ]:
            r = relation_from(views[ref], views[tgt], FAST)
            g.add_edge(ref, tgt, **{relations_reanchor.RELATION: r})
        d = reanchor(g, {"a": seen("a", 2)}).estimate("d")
        errors.append(GROUPS[Space.SE2].difference(truth["d"], d.mean))
        covs.append(d.cov)
    sampled = np.cov(np.array(errors).T)
    claimed = np.mean(covs, axis=0)
    # claimed ⪰ sampled (up to the sampling error of 300 runs)
    assert np.linalg.eigvalsh(claimed - 0.8 * sampled).min() > 0
    # ... where a Kalman fusion of the two paths, blind to shared errors, is not.
    net, _ = diamond()
    singles = []
    for mid in ("b", "c"):
        path = net.graph.edge_subgraph([("a", mid), (mid, "d")]).copy()
        singles.append(reanchor(path, {"a": net.estimate("a")}).estimate("d").cov)
    naive = np.linalg.inv(np.linalg.inv(singles[0]) + np.linalg.inv(singles[1]))
    assert np.linalg.eigvalsh(naive - sampled).min() < 0


def test_contradictory_cycle_is_an_error() -> None:
    """Two paths a-b-d and a-c-d that put d 0.5 m apart cannot both hold."""
    cov = np.diag([1e-4, 1e-4, 1e-4])
    g = nx.Graph()
    for ref, tgt, mean in [
        ("a", "b", [1.0, 0.0, 0.0]),
        ("b", "d", [0.0, 1.0, 0.0]),
        ("a", "c", [0.0, 1.0, 0.0]),
        ("c", "d", [1.5, 0.0, 0.0]),
    ]:
        r = Relation(ref, tgt, np.array(mean), cov, 0, 0.0, 0.5)
        g.add_edge(ref, tgt, **{relations_reanchor.RELATION: r})
    with pytest.raises(ContradictionError, match="'d'") as info:
        reanchor(g, {"a": est("a", np.zeros(3), cov, epoch=1)})
    assert set(info.value.sources) == {"b", "c"}


def test_the_later_detection_is_presumed_moved() -> None:
    """Documented policy: when a detection contradicts its derived pose, the newly
    detected object is the one presumed moved, whichever really moved."""
    net = RelationNet(FAST)
    b, c = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    net.ground(est("b", b, epoch=0))
    net.ground(est("c", c, epoch=0))
    net.robot_moved()
    net.ground(est("c", c + [0.5, 0.0, 0.0], epoch=1))  # c moved, unseen
    report = net.ground(est("b", b, epoch=1))
    assert report.moved_unseen and report.dropped == (("b", "c"),)
    assert net.relation("c", "b").epoch == 1


def test_detection_beyond_the_gate_is_an_unseen_movement() -> None:
    net = RelationNet(FAST)
    net.ground(est("cart", CART))
    net.ground(est("book", HOLDER, HOLDER_COV))
    net.ground(est("table", [2.0, 1.0, 0.0]))
    net.robot_moved()
    net.ground(est("cart", CART, epoch=1))
    near = net.ground(est("table", [2.01, 1.0, 0.0], epoch=1))
    assert not near.moved_unseen and near.distance is not None
    far = net.ground(est("book", HOLDER + [0.3, 0.0, 0.0], HOLDER_COV, epoch=1))
    assert far.moved_unseen
    assert ("book", "cart") in far.dropped
    # Relations made afresh from this epoch's detections, not the stale ones.
    assert net.relation("cart", "book").epoch == 1


def test_picked_and_placed_objects_get_new_relations() -> None:
    net = RelationNet(FAST)
    net.ground(est("cart", CART))
    net.ground(est("holder", HOLDER, HOLDER_COV))
    net.ground(est("book", [0.7, -0.7, 0.0]))
    dropped = net.picked("book")
    assert set(dropped) == {("book", "cart"), ("book", "holder")}
    assert net.estimate("book") is None
    assert net.graph.has_edge("cart", "holder")
    with pytest.raises(RelationError, match="placed"):
        net.placed(est("book", [1.6, -0.2, 0.0]))
    report = net.placed(est("book", [1.6, -0.2, 0.0], source="placed"))
    assert {r.reference for r in report.created} == {"cart", "holder"}
    assert net.estimate("book").source == "placed"


def test_failed_grasp_drops_the_objects_relations() -> None:
    net = RelationNet(FAST)
    net.ground(est("cart", CART))
    net.ground(est("book", [0.7, -0.7, 0.0]))
    net.robot_moved()
    net.ground(est("cart", CART, epoch=1))
    assert net.estimate("book") is not None
    net.unseen_movement("book")
    assert net.estimate("book") is None
    assert net.relations_of("book") == ()


def test_eye_in_hand_refinement_makes_derived_anchors_more_accurate() -> None:
    net = RelationNet(FAST)
    net.ground(est("cart", CART))
    net.ground(est("holder", HOLDER, HOLDER_COV))
    truth = net.relation("cart", "holder").mean
    noise = np.diag([1e-4, 1e-4, DEG2])
    requirement = FAST.requirement(Space.SE2)
    accuracies, variances = [], []
    for k in range(1, 5):
        report = net.refine("cart", "holder", truth, noise, time=float(k))
        assert report.accepted
        assert report.relation.observations == k + 1
        net.robot_moved()
        net.ground(est("cart", CART, epoch=net.epoch))
        holder = net.estimate("holder")
        accuracies.append(requirement.accuracy(holder.cov))
        variances.append(np.trace(net.relation("cart", "holder").cov))
    assert accuracies == sorted(accuracies) and accuracies[-1] > accuracies[0]
    assert variances == sorted(variances, reverse=True)


def test_eye_in_hand_contradiction_drops_the_relation() -> None:
    net = RelationNet(FAST)
    net.ground(est("cart", CART))
    net.ground(est("holder", HOLDER, HOLDER_COV))
    far = net.relation("cart", "holder").mean + np.array([0.5, 0.5, 0.0])
    report = net.refine("cart", "holder", far, np.diag([1e-4, 1e-4, DEG2]), 1.0)
    assert not report.accepted and report.relation is None
    assert not net.graph.has_edge("cart", "holder")


def test_relating_twice_from_one_epoch_is_refused() -> None:
    net = RelationNet(FAST)
    net.ground(est("cart", CART))
    net.ground(est("holder", HOLDER, HOLDER_COV))
    with pytest.raises(RelationError, match="twice"):
        net.link("cart", "holder")
    with pytest.raises(RelationError, match="not grounded"):
        net.link("cart", "table")
    with pytest.raises(RelationError, match="derived"):
        net.ground(est("x", CART, source="derived"))


def test_fusing_a_relation_observation_shrinks_it() -> None:
    mean, cov, d2 = fuse_relation(np.zeros(3), np.eye(3), np.full(3, 0.1), np.eye(3))
    assert np.allclose(cov, 0.5 * np.eye(3)) and d2 == pytest.approx(0.015)


def test_se3_net_reanchors_through_relations() -> None:
    cfg = NetConfig(accuracy_mode="axes")
    cov = np.diag([1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3])
    a = se3_exp(np.array([0.6, -0.8, 0.7, 0.0, 0.1, 1.5]))
    b = se3_exp(np.array([1.6, -0.2, 0.7, 0.1, 0.0, 0.1]))
    net = RelationNet(cfg)
    net.ground(PoseEstimate("a", a, cov, 0))
    net.ground(PoseEstimate("b", b, cov, 0))
    net.robot_moved()
    net.ground(PoseEstimate("a", a, cov, 1))
    derived = net.estimate("b")
    assert derived.space is Space.SE3
    assert np.allclose(derived.mean, b)
    assert np.linalg.eigvalsh(derived.cov).min() > 0
    assert np.trace(derived.cov) > np.trace(cov)


def test_reanchor_refuses_bad_roots() -> None:
    g = nx.Graph()
    g.add_node("a")
    with pytest.raises(RelationError, match="at least one"):
        reanchor(g, {})
    with pytest.raises(RelationError, match="not in the relation net"):
        reanchor(g, {"z": est("z", CART)})
    g.add_node("b")
    with pytest.raises(RelationError, match="mix"):
        reanchor(g, {"a": est("a", CART), "b": est("b", CART, epoch=3)})
    assert relations_reanchor.RELATION == "relation"


def test_net_config_checks_fire() -> None:
    with pytest.raises(ValueError, match="gate"):
        NetConfig(gate_probability=1.0)
    with pytest.raises(ValueError, match="positive"):
        NetConfig(translation_tolerance=0.0)
    with pytest.raises(ValueError, match="mode"):
        NetConfig(accuracy_mode="ellipse")


def test_pointer_jumping_equals_hop_by_hop_composition() -> None:
    """A 13-hop chain: the tree path composed in log rounds, checked hop by hop."""
    rng = np.random.default_rng(8)
    g = nx.Graph()
    rels = []
    for k in range(13):
        cov = np.diag(rng.uniform(1e-5, 1e-3, 3))
        mean = rng.normal(size=3) * [1.0, 1.0, 0.5]
        reference, target = (f"n{k}", f"n{k + 1}") if k % 2 else (f"n{k + 1}", f"n{k}")
        r = Relation(f"n{k}", f"n{k + 1}", mean, cov, 0, 0.0, 0.5)
        rels.append(r)
        stored = r if reference == f"n{k}" else r.inverse()
        g.add_edge(reference, target, **{relations_reanchor.RELATION: stored})
    root = est("n0", [0.1, 0.2, 0.3], CART_COV, epoch=1)
    result = reanchor(g, {"n0": root})
    mean, cov = root.mean, root.cov
    for k, r in enumerate(rels, start=1):
        mean, ja, jb = se2_compose(mean, r.mean)
        cov = ja @ cov @ ja.T + jb @ r.cov @ jb.T
        got = result.estimate(f"n{k}")
        np.testing.assert_allclose(got.mean, mean, atol=1e-9)
        np.testing.assert_allclose(got.cov, cov, rtol=1e-8, atol=1e-14)
        assert result.hops[result.index(f"n{k}")] == k


def test_placing_a_derived_object_is_not_an_unseen_movement() -> None:
    net = RelationNet(FAST)
    net.ground(est("cart", CART))
    net.ground(est("book", [0.7, -0.7, 0.0]))
    net.robot_moved()
    net.ground(est("cart", CART, epoch=1))
    report = net.placed(est("book", [1.6, -0.2, 0.0], epoch=1, source="placed"))
    assert not report.moved_unseen and report.distance is None
    assert net.relation("cart", "book").epoch == 1


def test_mixing_pose_spaces_is_refused_before_any_change() -> None:
    net = RelationNet(FAST)
    net.ground(est("cart", CART))
    net.ground(est("holder", HOLDER, HOLDER_COV))
    with pytest.raises(RelationError, match="se3 pose but the net holds se2"):
        net.ground(PoseEstimate("arm", np.eye(4), np.eye(6) * 1e-4, 0))
    assert "arm" not in net.symbols
    net.robot_moved()
    with pytest.raises(RelationError, match="se3 pose"):
        net.ground(PoseEstimate("arm", np.eye(4), np.eye(6) * 1e-4, 1))


def test_fusion_doctests_pass() -> None:
    result = doctest.testmod(relations_fusion)
    assert result.attempted > 0
    assert result.failed == 0


def test_se3_paths_are_fused() -> None:
    """The diamond in SE(3): d reached through b and through c."""
    cov = np.diag([1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3])
    truth = {
        "a": se3_exp(np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])),
        "b": se3_exp(np.array([1.0, 1.0, 0.2, 0.1, 0.0, 0.5])),
        "c": se3_exp(np.array([1.0, -1.0, 0.1, 0.0, 0.2, -0.5])),
        "d": se3_exp(np.array([2.0, 0.0, 0.3, 0.1, 0.1, 1.0])),
    }
    g = nx.Graph()
    for ref, tgt in [("a", "b"), ("a", "c"), ("b", "d"), ("c", "d")]:
        r = relation_from(
            PoseEstimate(ref, truth[ref], cov, 0),
            PoseEstimate(tgt, truth[tgt], cov, 0),
            FAST,
        )
        g.add_edge(ref, tgt, **{relations_reanchor.RELATION: r})
    result = reanchor(g, {"a": PoseEstimate("a", truth["a"], cov, 1)})
    d = result.estimate("d")
    assert set(result.parents_of("d")) == {"b", "c"}
    np.testing.assert_allclose(d.mean, truth["d"], atol=1e-9)
    single = reanchor(
        g.edge_subgraph([("a", "b"), ("b", "d")]).copy(),
        {"a": PoseEstimate("a", truth["a"], cov, 1)},
    )
    assert np.linalg.det(d.cov) <= np.linalg.det(single.estimate("d").cov) * 1.0001


def test_reanchoring_checks_fire() -> None:
    with pytest.raises(ValueError, match="same length"):
        relations_reanchor.Reanchoring(
            Space.SE2,
            0,
            0.0,
            ("a",),
            np.zeros((2, 3)),
            np.zeros((1, 3, 3)),
            np.zeros(1),
            np.array([0, 0]),
            (),
        )
    with pytest.raises(ValueError, match="parent_ptr"):
        relations_reanchor.Reanchoring(
            Space.SE2,
            0,
            0.0,
            ("a",),
            np.zeros((1, 3)),
            np.zeros((1, 3, 3)),
            np.zeros(1),
            np.array([0]),
            (),
        )


def test_net_doctests_pass() -> None:
    from anchoring.relations import net

    result = doctest.testmod(net)
    assert result.attempted > 0
    assert result.failed == 0
