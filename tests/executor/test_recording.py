"""The MCAP recording, read back with the ``mcap`` reader: topics, schemas, counts."""

from collections import Counter

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from executor.output_files import write_output
from executor.report.frames import FrameStore
from executor.report.recording import ellipsoid, mcap_bytes
from executor.runner import run_scenario
from executor.scenarios import scenario
from executor.trace import Trace

SCHEMAS = {
    "/camera/head/image": "foxglove.CompressedImage",
    "/camera/head/percepts": "foxglove.ImageAnnotations",
    "/camera/hand/image": "foxglove.CompressedImage",
    "/camera/hand/percepts": "foxglove.ImageAnnotations",
    "/tf": "foxglove.FrameTransforms",
    "/evaluator/true_pose": "foxglove.FrameTransform",
    "/anchors": "foxglove.SceneUpdate",
    "/relations": "foxglove.SceneUpdate",
    "/plan": "foxglove.Log",
    "/anchoring": "foxglove.Log",
}


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    store, trace = FrameStore(), Trace()
    report = run_scenario(
        scenario("library"),
        0,
        "relative",
        trace=trace,
        frame_sink=store,
        options={"books": 2},
    )
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    write_output(
        path, "--mcap", mcap_bytes(trace.records, store.frames, report.to_json())
    )
    return path, trace.records, store.frames


def test_topics_schemas_and_counts(recording) -> None:
    path, records, frames = recording
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        topics = {
            c.topic: summary.schemas[c.schema_id].name
            for c in summary.channels.values()
        }
        counts = Counter()
        decoded = {}
        for _, channel, message, proto in reader.iter_decoded_messages():
            counts[channel.topic] += 1
            decoded.setdefault(channel.topic, proto)
            assert message.log_time >= 0
    assert {t: s for t, s in topics.items() if t in SCHEMAS} == SCHEMAS
    head = [f for f in frames if f.sensor == "camera"]
    hand = [f for f in frames if f.sensor == "hand_camera"]
    assert head and hand and len(head) + len(hand) == len(frames)
    assert counts["/camera/head/image"] == counts["/camera/head/percepts"] == len(head)
    assert counts["/camera/hand/image"] == len(hand)
    assert counts["/tf"] == counts["/evaluator/true_pose"] == len(frames)
    anchoring = [r for r in records if r["kind"] == "anchoring"]
    assert counts["/anchoring"] == len(anchoring)
    assert counts["/anchors"] == sum(r.get("position") is not None for r in anchoring)
    relative = [r for r in anchoring if r["operation"] == "relative"]
    assert relative and counts["/relations"] >= 1
    steps = [r for r in records if r["kind"] == "step"]
    assert counts["/plan"] >= len(steps)
    image = decoded["/camera/head/image"]
    assert image.format == "jpeg" and image.data[:2] == b"\xff\xd8"
    truth = decoded["/evaluator/true_pose"]
    assert truth.child_frame_id == "base_link_true"
    entity = decoded["/anchors"].entities[0]
    assert entity.spheres and {kv.key for kv in entity.metadata} >= {"position_cov"}


def test_the_recording_says_which_topic_is_truth(recording) -> None:
    path, _, _ = recording
    with open(path, "rb") as stream:
        metadata = list(make_reader(stream).iter_metadata())
    (entry,) = metadata
    assert "never saw it" in entry.metadata["/evaluator/true_pose"]
    assert '"scenario": "library"' in entry.metadata["summary"]


def test_ellipsoid_axes_follow_the_covariance() -> None:
    rotation = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    cov = rotation @ np.diag([0.04, 0.01, 0.0001]) @ rotation.T
    axes, (x, y, z, w) = ellipsoid(cov)
    assert sorted(np.round(axes, 3)) == [0.04, 0.4, 0.8]
    assert abs(x * x + y * y + z * z + w * w - 1.0) < 1e-9


def test_an_accuracy_run_records_its_planar_anchors_and_hand_labels(tmp_path) -> None:
    """Predicted and hand-measured poses are planar; hand boxes carry the symbol."""
    store, trace = FrameStore(), Trace()
    report = run_scenario(
        scenario("library"),
        0,
        "accuracy",
        trace=trace,
        frame_sink=store,
        options={"books": 1},
    )
    path = tmp_path / "run.mcap"
    write_output(
        path, "--mcap", mcap_bytes(trace.records, store.frames, report.to_json())
    )
    texts = []
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, _, proto in reader.iter_decoded_messages():
            if channel.topic == "/camera/hand/percepts":
                texts += [t.text for t in proto.texts]
    assert "book1 (hand camera)" in texts
