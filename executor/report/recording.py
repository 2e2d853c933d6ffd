"""The run as an MCAP recording for Foxglove, written with the maintained writer.

Topics (Foxglove protobuf schemas, ``foxglove-schemas-protobuf``):

==========================  ======================  ====================================
topic                       schema                  what
==========================  ======================  ====================================
``/camera/head/image``      foxglove.CompressedImage the head camera's images (JPEG)
``/camera/head/percepts``   foxglove.ImageAnnotations each percept's box and label
``/camera/hand/image``      foxglove.CompressedImage the hand camera's images
``/camera/hand/percepts``   foxglove.ImageAnnotations their percepts
``/tf``                     foxglove.FrameTransforms ``world`` -> ``base_link``: the believed pose
``/evaluator/true_pose``    foxglove.FrameTransform  ``world`` -> ``base_link_true``: the
                                                     simulator's truth, for evaluation only
``/anchors``                foxglove.SceneUpdate     each anchor as a 2σ ellipsoid (its
                                                     covariance), labelled
``/relations``              foxglove.SceneUpdate     the relation net's edges
``/plan``                   foxglove.Log             plans, steps, skills, branches, outcome
``/anchoring``              foxglove.Log             every anchoring operation
==========================  ======================  ====================================

Log times are world time (s) as nanoseconds from zero.
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.ImageAnnotations_pb2 import ImageAnnotations
from foxglove_schemas_protobuf.KeyValuePair_pb2 import KeyValuePair
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.Point2_pb2 import Point2
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.PointsAnnotation_pb2 import PointsAnnotation
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.TextAnnotation_pb2 import TextAnnotation
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp
from mcap.writer import CompressionType
from mcap_protobuf.writer import Writer

import worlds
from executor.report.frames import boxes, encode_jpeg, percept_labels

CAMERA_TOPICS = {"camera": "/camera/head", "hand_camera": "/camera/hand"}
PLAN_KINDS = ("plan", "step", "skill", "branch", "replan", "ambiguity", "outcome")
#: The smallest ellipsoid axis drawn (m): the trace rounds variances to 1e-4 m².
MIN_AXIS = 0.02


def _stamp(time: float) -> Timestamp:
    nanos = round(time * 1e9)
    return Timestamp(seconds=nanos // 1_000_000_000, nanos=nanos % 1_000_000_000)


def _yaw_quaternion(yaw: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def matrix_quaternion(rotation: np.ndarray) -> tuple[float, float, float, float]:
    """Return the unit quaternion (x, y, z, w) of a 3×3 rotation matrix.

    >>> [round(v, 3) for v in matrix_quaternion(np.eye(3))]
    [0.0, 0.0, 0.0, 1.0]
    """
    r = rotation
    w = math.sqrt(max(0.0, 1.0 + r[0, 0] + r[1, 1] + r[2, 2])) / 2.0
    x = math.copysign(
        math.sqrt(max(0.0, 1.0 + r[0, 0] - r[1, 1] - r[2, 2])) / 2.0, r[2, 1] - r[1, 2]
    )
    y = math.copysign(
        math.sqrt(max(0.0, 1.0 - r[0, 0] + r[1, 1] - r[2, 2])) / 2.0, r[0, 2] - r[2, 0]
    )
    z = math.copysign(
        math.sqrt(max(0.0, 1.0 - r[0, 0] - r[1, 1] + r[2, 2])) / 2.0, r[1, 0] - r[0, 1]
    )
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    return x / norm, y / norm, z / norm, w / norm


def ellipsoid(cov: np.ndarray) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """Return the axis lengths and orientation of the 2σ ellipsoid of ``cov``.

    Returns:
        The three full axis lengths (4σ: from -2σ to +2σ), at least
        :data:`MIN_AXIS`, and the quaternion turning x, y, z onto them.

    >>> axes, q = ellipsoid(np.diag([0.01, 0.04, 0.0]))
    >>> [round(float(a), 2) for a in axes]
    [0.4, 0.8, 0.02]
    """
    values, vectors = np.linalg.eigh((cov + cov.T) / 2.0)
    if np.linalg.det(vectors) < 0:
        vectors[:, 0] = -vectors[:, 0]
    # eigh sorts ascending; keep the axes in x, y, z order where the matrix is diagonal
    order = np.argsort(np.argmax(np.abs(vectors), axis=0))
    if len(set(order.tolist())) == 3:
        vectors, values = vectors[:, order], values[order]
        if np.linalg.det(vectors) < 0:
            vectors[:, 2] = -vectors[:, 2]
    axes = np.maximum(4.0 * np.sqrt(np.maximum(values, 0.0)), MIN_AXIS)
    return axes, matrix_quaternion(vectors)


def _log(time: float, name: str, text: str, level: Any = Log.Level.INFO) -> Log:
    return Log(timestamp=_stamp(time), level=level, message=text, name=name)


def _describe(record: Mapping[str, Any]) -> str:
    fields = {k: v for k, v in record.items() if k not in ("kind", "time")}
    return f"{record['kind']}: {json.dumps(fields)}"


class _Last:
    """The last position of each anchored symbol, as the records go by."""

    def __init__(self) -> None:
        self.positions: dict[str, list[float]] = {}


def mcap_bytes(
    records: Sequence[Mapping[str, Any]],
    frames: Sequence[worlds.CapturedFrame],
    summary: Mapping[str, Any],
) -> bytes:
    """Return the recording of a run as the bytes of an MCAP file.

    Args:
        records: The trace records, in order.
        frames: The images the run took, in order.
        summary: The run's summary (stored as the recording's metadata).
    """
    messages: list[tuple[float, int, str, Any]] = []

    def add(time: float, topic: str, message: Any) -> None:
        messages.append((time, len(messages), topic, message))

    labels = percept_labels(records)
    for frame in frames:
        _add_frame(add, frame, labels)
    last = _Last()
    for record in records:
        time = float(record["time"])
        kind = record["kind"]
        if kind in PLAN_KINDS:
            failed = (kind == "skill" and not record.get("success")) or (
                kind == "outcome" and not record.get("success")
            )
            level = Log.Level.ERROR if failed else Log.Level.INFO
            add(time, "/plan", _log(time, "plan", _describe(record), level))
        elif kind == "anchoring":
            add(time, "/anchoring", _log(time, "anchoring", _describe(record)))
            _add_anchor(add, record, last)
        elif kind == "refine":
            _add_relation(add, time, record["reference"], record["target"], last)
    messages.sort(key=lambda m: (m[0], m[1]))
    stream = io.BytesIO()
    with Writer(stream, compression=CompressionType.NONE) as writer:
        writer.add_metadata(
            "anchorplan",
            {
                "summary": json.dumps(dict(summary)),
                "/evaluator/true_pose": "the simulator's true robot pose, for "
                "evaluation only: the executor never saw it",
            },
        )
        for time, sequence, topic, message in messages:
            nanos = round(time * 1e9)
            writer.write_message(
                topic, message, log_time=nanos, publish_time=nanos, sequence=sequence
            )
    return stream.getvalue()


def _add_frame(add: Any, frame: worlds.CapturedFrame, labels: Mapping) -> None:
    topic = CAMERA_TOPICS.get(frame.sensor, f"/camera/{frame.sensor}")
    frame_id = "head_camera" if frame.sensor == "camera" else frame.sensor
    stamp = _stamp(frame.time)
    add(
        frame.time,
        f"{topic}/image",
        CompressedImage(
            timestamp=stamp,
            frame_id=frame_id,
            data=encode_jpeg(frame.rgb),
            format="jpeg",
        ),
    )
    annotations = ImageAnnotations()
    for box in boxes(frame, labels):
        u0, v0, u1, v1 = box.bbox
        colour = (
            Color(r=0.2, g=0.8, b=0.3, a=1.0)
            if box.symbol
            else Color(r=1.0, g=0.5, b=0.1, a=1.0)
        )
        annotations.points.append(
            PointsAnnotation(
                timestamp=stamp,
                type=PointsAnnotation.Type.LINE_LOOP,
                points=[
                    Point2(x=u0, y=v0),
                    Point2(x=u1 + 1, y=v0),
                    Point2(x=u1 + 1, y=v1 + 1),
                    Point2(x=u0, y=v1 + 1),
                ],
                outline_color=colour,
                thickness=1.5,
            )
        )
        annotations.texts.append(
            TextAnnotation(
                timestamp=stamp,
                position=Point2(x=u0, y=max(v0 - 2, 0)),
                text=box.label,
                font_size=10.0,
                text_color=colour,
                background_color=Color(r=0.0, g=0.0, b=0.0, a=0.5),
            )
        )
    add(frame.time, f"{topic}/percepts", annotations)
    for topic_name, pose, child in (
        ("/tf", frame.believed_pose, "base_link"),
        ("/evaluator/true_pose", frame.evaluator_pose, "base_link_true"),
    ):
        transform = FrameTransform(
            timestamp=stamp,
            parent_frame_id="world",
            child_frame_id=child,
            translation=Vector3(x=pose.x, y=pose.y, z=0.0),
            rotation=_yaw_quaternion(pose.yaw),
        )
        message: Any = (
            FrameTransforms(transforms=[transform])
            if topic_name == "/tf"
            else transform
        )
        add(frame.time, topic_name, message)


def _add_anchor(add: Any, record: Mapping[str, Any], last: _Last) -> None:
    position, symbol, time = (
        record.get("position"),
        str(record["symbol"]),
        float(record["time"]),
    )
    if position is None:
        return
    if len(position) < 3:
        # A planar pose (predicted, or measured by the hand camera): at the
        # height last known, or not drawn.
        known = last.positions.get(symbol)
        if known is None:
            return
        position = [*position[:2], known[2]]
    last.positions[symbol] = list(position)
    cov_flat = record.get("position_cov")
    cov = (
        np.asarray(cov_flat, dtype=float).reshape(3, 3)
        if cov_flat is not None and len(cov_flat) == 9
        else np.zeros((3, 3))
    )
    axes, (qx, qy, qz, qw) = ellipsoid(cov)
    centre = Vector3(x=position[0], y=position[1], z=position[2])
    operation = str(record["operation"])
    entity = SceneEntity(
        timestamp=_stamp(time),
        frame_id="world",
        id=symbol,
        metadata=[
            KeyValuePair(key="operation", value=operation),
            KeyValuePair(key="position_cov", value=json.dumps(cov.tolist())),
        ],
        spheres=[
            SpherePrimitive(
                pose=Pose(
                    position=centre, orientation=Quaternion(x=qx, y=qy, z=qz, w=qw)
                ),
                size=Vector3(x=axes[0], y=axes[1], z=axes[2]),
                color=Color(r=0.1, g=0.4, b=0.9, a=0.5)
                if operation != "obsolete"
                else Color(r=0.9, g=0.5, b=0.1, a=0.3),
            )
        ],
        texts=[
            TextPrimitive(
                pose=Pose(
                    position=Vector3(
                        x=position[0], y=position[1], z=position[2] + 0.15
                    ),
                    orientation=Quaternion(w=1.0),
                ),
                billboard=True,
                font_size=14.0,
                scale_invariant=True,
                color=Color(r=1.0, g=1.0, b=1.0, a=1.0),
                text=f"{symbol} ({operation})",
            )
        ],
    )
    add(time, "/anchors", SceneUpdate(entities=[entity]))
    for other in record.get("related") or ():
        _add_relation(add, time, symbol, str(other), last)


def _add_relation(add: Any, time: float, a: str, b: str, last: _Last) -> None:
    if a not in last.positions or b not in last.positions:
        return
    pa, pb = last.positions[a], last.positions[b]
    entity = SceneEntity(
        timestamp=_stamp(time),
        frame_id="world",
        id=f"{min(a, b)}--{max(a, b)}",
        metadata=[KeyValuePair(key="relation", value=f"{a} -> {b}")],
        lines=[
            LinePrimitive(
                type=LinePrimitive.Type.LINE_STRIP,
                pose=Pose(position=Vector3(), orientation=Quaternion(w=1.0)),
                thickness=0.02,
                points=[
                    Point3(x=pa[0], y=pa[1], z=pa[2]),
                    Point3(x=pb[0], y=pb[1], z=pb[2]),
                ],
                color=Color(r=0.0, g=0.7, b=0.7, a=1.0),
            )
        ],
    )
    add(time, "/relations", SceneUpdate(entities=[entity]))
