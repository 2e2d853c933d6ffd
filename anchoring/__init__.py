"""Perceptual anchoring: percepts, fuzzy grounding, anchors, Find/Track/Reacquire.

Knows nothing of pybullet or of planning; it works on percepts from any source.
The model is that of Coradeschi & Saffiotti (seed 001, Sections 3.1-3.3) with the
accuracy component of seed 000 (Definition 1).
"""

from typing import TYPE_CHECKING

from anchoring.lazy import install

if TYPE_CHECKING:  # the names below, imported when first used (anchoring.lazy)
    from anchoring.accuracy import AccuracyRequirement
    from anchoring.anchor import (
        DEFAULT_EPSILON,
        Anchor,
        AnchorStatus,
        AnchorTimeline,
        SpatialState,
        position_accuracy,
    )
    from anchoring.association import assign, gate
    from anchoring.cycle import CycleParams, CycleResult, run_cycle
    from anchoring.description import SymbolicDescription, a, describe, the
    from anchoring.find import (
        Ambiguous,
        Candidate,
        FindParams,
        NotFound,
        SpatialPrior,
        find,
        find_hypotheses,
        find_verified,
        ground_hypotheses,
        missing_predicates,
        select_best,
    )
    from anchoring.hypotheses import (
        Excluded,
        Hypotheses,
        Hypothesis,
        HypothesisStatus,
        Observed,
        Reacquired,
        SensingOption,
        Vacant,
        rank_sensing,
    )
    from anchoring.hypotheses_follow import follow as follow_hypotheses
    from anchoring.initiation import Confirmation, Tentative
    from anchoring.manager import AnchorEvent, Anchoring, AnchoringSnapshot, EventKind
    from anchoring.matching import (
        TNORMS,
        DegreeMatrix,
        DescriptionIndex,
        MatchResult,
        degree_matrix,
        index_descriptions,
        match,
        signature_similarity,
    )
    from anchoring.percept import (
        POSITION,
        InvalidPerceptError,
        Percept,
        PerceptBatch,
        Rejection,
        percepts_from_records,
        validate_covariance,
    )
    from anchoring.poses import PoseEstimate
    from anchoring.predicates import (
        Categorical,
        Gaussian,
        Grounding,
        PredicateGrounding,
        Trapezoid,
        Triangle,
        UnknownPredicateError,
    )
    from anchoring.reacquire import (
        ReacquireParams,
        SymbolicPrediction,
        reacquire,
        reacquire_confirmed,
        reacquire_many,
    )
    from anchoring.relations.net import RelationNet
    from anchoring.relations.relation import (
        ContradictionError,
        NetConfig,
        Relation,
        RelationError,
    )
    from anchoring.smell import (
        SmellMembership,
        SmellModel,
        SmellModelError,
    )
    from anchoring.smell import load_model as load_smell_model
    from anchoring.smell import save_model as save_smell_model
    from anchoring.table import PerceptTable
    from anchoring.track import (
        Constraint,
        TrackOutcome,
        TrackParams,
        Veto,
        track,
        track_many,
    )

__all__ = [
    "AccuracyRequirement",
    "ContradictionError",
    "NetConfig",
    "PoseEstimate",
    "Relation",
    "RelationError",
    "RelationNet",
    "DEFAULT_EPSILON",
    "POSITION",
    "TNORMS",
    "Ambiguous",
    "Anchor",
    "AnchorEvent",
    "AnchorStatus",
    "AnchorTimeline",
    "Anchoring",
    "AnchoringSnapshot",
    "Candidate",
    "Categorical",
    "Constraint",
    "CycleParams",
    "CycleResult",
    "DegreeMatrix",
    "DescriptionIndex",
    "EventKind",
    "Excluded",
    "Hypotheses",
    "Hypothesis",
    "HypothesisStatus",
    "Observed",
    "Vacant",
    "Reacquired",
    "SensingOption",
    "find_hypotheses",
    "find_verified",
    "follow_hypotheses",
    "ground_hypotheses",
    "missing_predicates",
    "rank_sensing",
    "FindParams",
    "Gaussian",
    "Grounding",
    "InvalidPerceptError",
    "MatchResult",
    "NotFound",
    "SpatialPrior",
    "Percept",
    "PerceptBatch",
    "PerceptTable",
    "PredicateGrounding",
    "ReacquireParams",
    "Confirmation",
    "Tentative",
    "Rejection",
    "SmellMembership",
    "SmellModel",
    "SmellModelError",
    "SpatialState",
    "SymbolicDescription",
    "SymbolicPrediction",
    "TrackOutcome",
    "TrackParams",
    "Trapezoid",
    "Triangle",
    "UnknownPredicateError",
    "Veto",
    "a",
    "assign",
    "degree_matrix",
    "describe",
    "find",
    "gate",
    "index_descriptions",
    "load_smell_model",
    "match",
    "percepts_from_records",
    "position_accuracy",
    "reacquire",
    "reacquire_confirmed",
    "reacquire_many",
    "run_cycle",
    "save_smell_model",
    "select_best",
    "signature_similarity",
    "the",
    "track",
    "track_many",
    "validate_covariance",
]

install(__name__)
