"""The world's cameras: head and hand camera acquisitions and the gripper's view.

:class:`CameraSensing` is the part of :class:`~worlds.world.BulletWorld` that
turns a camera request into percepts: it renders the image (the id buffer only
for the oracle and for a world whose evaluator records it) and runs the world's
detector, the pixel detector (:mod:`worlds.pixel_detector`) or the oracle
(:mod:`worlds.oracle`, with its faults, :mod:`worlds.detector_faults`). It also
holds what the grasp's gripper camera sees in the hand.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from worlds.camera import CameraConfig, Frame, Target, render, shape_class
from worlds.capture import CapturedFrame, FrameSink
from worlds.contract import AcquisitionCounter, HandCameraRequest
from worlds.detector_faults import corrupt
from worlds.disturbances import Person
from worlds.faults import Faults
from worlds.geometry import Pose2D, camera_basis, focal_px
from worlds.noise import HAND_CAMERA_NOISE, NOISE, NoiseModel
from worlds.oracle import detect
from worlds.percepts import Percept, Technique, diagonal_cov
from worlds.pixel_detector import (
    PixelDetector,
    Regions,
    attributes_of,
    measure_regions,
    segment_regions,
)
from worlds.pixel_detector import detect as detect_pixels
from worlds.robot import HAND_CAMERA, RobotConfig
from worlds.segmentation import SegmenterConfig


class CameraSensing:
    """The cameras of a world (a part of :class:`~worlds.world.BulletWorld`)."""

    # State and parts that BulletWorld provides.
    name: str
    frame_sink: FrameSink | None
    faults: Faults
    camera_config: CameraConfig
    robot_config: RobotConfig
    counters: AcquisitionCounter
    _pixels: PixelDetector | None
    _objects: dict[str, Any]
    _rng: np.random.Generator
    _failure_rng: np.random.Generator
    _fault_rng: np.random.Generator
    _truth: Pose2D
    _belief: Pose2D
    _time: float
    _next_id: int
    _person: Person
    #: The pixel detector's yaw variance of each percept of the latest
    #: acquisition (deg², by percept id).
    _yaw_vars: dict[int, float]

    @property
    def client(self) -> int:
        """Return the pybullet client id."""
        raise NotImplementedError

    @property
    def categories(self) -> tuple[str, ...]:
        """Object classes the head camera has detectors for."""
        raise NotImplementedError

    def _arm_point(self, point: tuple[float, float, float]) -> tuple[np.ndarray, str]:
        raise NotImplementedError

    def reported_yaw_variance(self, percept: Percept) -> float:
        """Return the yaw variance (deg²) the detector reports for a percept.

        The pixel detector's calibrated variance of the percept's view (its
        distance and aspect; a percept of the latest camera acquisition); the
        oracle's drawn noise variance (the class's technique, or its objects'
        own noise). Neither is on a percept (percepts carry the position's
        covariance only).

        Raises:
            ValueError: If the class has no detector, or the pixel detector's
                percept is not of the latest acquisition.
        """
        category = percept.category
        if self._pixels is not None:
            if percept.percept_id not in self._yaw_vars:
                raise ValueError(
                    f"percept {percept.percept_id} is not of the latest acquisition"
                )
            return self._yaw_vars[percept.percept_id]
        spec = next(
            (o.spec for o in self._objects.values() if o.spec.category == category),
            None,
        )
        if spec is None:
            raise ValueError(f"no detector for {category!r} in {self.name}")
        model = spec.noise or NOISE[spec.technique]
        return float(model.yaw_var * self.faults.noise_scale**2)

    def _in_hand(self) -> Percept | None:
        """Return the gripper camera's percept of what the hand holds, or None.

        The hand camera looks down at the hand from 0.25 m above the hold
        point (0.35 m ahead of the base, 0.9 m up); the region under the image
        centre, nearer than half a metre, is what it holds. Its colour and
        size are measured from the pixels (no classifier, no id buffer, no
        random draw).
        """
        hold = self._truth.from_frame(np.array([[0.35, 0.0, 1.15]]))[0]
        basis = camera_basis(self._truth.yaw, -math.pi / 2.0)
        frame = render(self.client, hold, basis, HAND_CAMERA, segmentation=False)
        labels, depth, _, _ = segment_regions(frame, HAND_CAMERA, SegmenterConfig())
        h, w = labels.shape
        centre = int(labels[h // 2, w // 2])
        if centre < 0 or float(depth[h // 2, w // 2]) > 0.5:
            return None
        count = int(labels.max()) + 1
        regions = Regions(labels, depth, {}, np.zeros((0, 0)), [""] * count)
        stats = measure_regions(frame, regions, [centre], HAND_CAMERA)
        focal = focal_px(HAND_CAMERA.fov_deg, HAND_CAMERA.height)
        attributes = attributes_of(stats, 0, focal, self._truth, 1.0)
        attributes["distance"] = float(stats["depth"][0])
        position = self._truth.to_frame(stats["centroid"])[0]
        self._next_id += 1
        return Percept(
            percept_id=self._next_id - 1,
            sensor="gripper",
            timestamp=self._time,
            technique=Technique.STEREO,
            category="held",
            attributes=attributes,
            position=tuple(float(c) for c in position),
            position_cov=diagonal_cov(HAND_CAMERA_NOISE.position_var),
            bbox=tuple(int(v) for v in stats["bbox"][0]),  # type: ignore[arg-type]
            shape=shape_class(attributes["width"], attributes["height"]),
        )

    def _targets(self, category: str, *, others: bool = False) -> list[Target]:
        """Return the objects of ``category`` (``others``: of every other class)."""
        if category not in self.categories:
            raise ValueError(
                f"no detector for {category!r} in {self.name}; "
                f"known: {list(self.categories)}"
            )
        return [
            Target(
                o.spec,
                (o.body,) if o.label is None else (o.body, o.label),
                o.position,
                o.yaw,
            )
            for o in self._objects.values()
            if (o.spec.category == category) != others
        ]

    def in_view(self, name: str) -> bool:
        """Return True if the head camera's current image shows ``name``. EVALUATOR ONLY.

        At least the camera's ``min_pixels`` of the object's own in the id
        buffer (occlusion included), as a person's look counts them; an object
        taken away is in no view.
        """
        body = self._objects[name].body
        frame = self.head_frame()
        assert frame.seg is not None
        ids = np.where(frame.seg >= 0, frame.seg & 0xFFFFFF, -1)
        return int(np.count_nonzero(ids == body)) >= self.camera_config.min_pixels

    def head_frame(self, *, segmentation: bool = True) -> Frame:
        """Render the head camera's current image (the id buffer if asked)."""
        rc, t = self.robot_config, self._truth
        eye = t.from_frame(np.array([[rc.camera_forward, 0.0, rc.camera_height]]))[0]
        basis = camera_basis(t.yaw, math.radians(rc.camera_pitch_deg))
        return render(
            self.client, eye, basis, self.camera_config, segmentation=segmentation
        )

    #: Whether the world's evaluator records every head-camera image's id
    #: buffer (:meth:`_acquired`); the pixel detector never reads it.
    evaluates_frames = False

    def _detect(
        self,
        frame: Frame,
        targets: list[Target],
        config: CameraConfig,
        sensor: str,
        category: str,
        noise: NoiseModel | None = None,
        technique: Technique | None = None,
    ) -> tuple[Percept, ...]:
        percepts = detect(
            frame,
            targets,
            self._truth,
            config,
            self._rng,
            sensor=sensor,
            category=category,
            timestamp=self._time,
            first_id=self._next_id,
            noise=noise,
            technique=technique,
            noise_scale=self.faults.noise_scale,
        )
        return self._emitted(frame, sensor, category, percepts)

    def _camera(self, category: str) -> tuple[Percept, ...]:
        if self._pixels is not None:
            return self._camera_pixels(category, self._pixels)
        targets = self._targets(category)
        self.counters.camera[category] += 1
        failure = self.camera_config.failure_probability
        min_pixels = self.camera_config.min_pixels
        if self._person.blocks_view():
            self._person.saw(None, targets, min_pixels)
            return ()  # the image shows a person before the camera, nothing else
        if failure > 0.0 and self._failure_rng.random() < failure:
            self.counters.failed[category] += 1
            self._person.saw(None, targets, min_pixels)
            return ()
        frame = self.head_frame()
        self._person.saw(frame, targets, min_pixels)
        if self.faults.corrupts_segmentation:
            others = self._targets(category, others=True)
            frame, targets = corrupt(
                frame, targets, others, self.faults, self.camera_config, self._fault_rng
            )
        percepts = self._detect(frame, targets, self.camera_config, "camera", category)
        self._acquired(frame, percepts)
        return percepts

    def _camera_pixels(
        self, category: str, detector: PixelDetector
    ) -> tuple[Percept, ...]:
        if category not in detector.categories:
            raise ValueError(
                f"no detector for {category!r} in {self.name}; "
                f"known: {list(detector.categories)}"
            )
        self.counters.camera[category] += 1
        failure = self.camera_config.failure_probability
        min_pixels = self.camera_config.min_pixels
        # The simulated person (worlds.disturbances), not the robot, notes what
        # the camera showed, from the id buffer, while disturbances are due.
        person = bool(self._person.due)
        targets = self._targets(category) if person else []
        if self._person.blocks_view():
            self._person.saw(None, targets, min_pixels)
            return ()  # the image shows a person before the camera, nothing else
        if failure > 0.0 and self._failure_rng.random() < failure:
            self.counters.failed[category] += 1
            if person:
                self._person.saw(None, targets, min_pixels)
            return ()
        frame = self.head_frame(segmentation=self.evaluates_frames or person)
        if person:
            self._person.saw(frame, targets, min_pixels)
        spurious = 0
        if self.faults.false_positives:
            spurious = int(self._fault_rng.poisson(self.faults.false_positives))
        percepts, seen, self._yaw_vars = detect_pixels(
            frame,
            self._truth,
            self.camera_config,
            detector,
            self._rng,
            sensor="camera",
            category=category,
            timestamp=self._time,
            first_id=self._next_id,
            noise_scale=self.faults.noise_scale,
            spurious=spurious,
            fault_rng=self._fault_rng,
            faults=self.faults,
        )
        result = self._emitted(seen, "camera", category, percepts)
        self._acquired(frame, result)
        return result

    def _emitted(
        self, frame: Frame, sensor: str, category: str, percepts: list[Percept]
    ) -> tuple[Percept, ...]:
        """Advance the percept ids and give the image to the frame sink."""
        self._next_id += len(percepts)
        if self.frame_sink is not None:
            image = np.array(frame.rgb)  # a copy: the sink may keep it
            args = (sensor, category, self._time, image, tuple(percepts))
            self.frame_sink(CapturedFrame(*args, self._belief, self._truth))
        return tuple(percepts)

    def _acquired(self, frame: Frame, percepts: tuple[Percept, ...]) -> None:
        """Let a scenario record a head-camera acquisition (the frame measured)."""

    #: Whether the world's evaluator records every hand-camera image's id
    #: buffer (:meth:`_hand_acquired`); the pixel detector never reads it.
    evaluates_hand_frames = False

    def _hand_acquired(self, frame: Frame) -> None:
        """Let a scenario record a hand-camera image (its id buffer, evaluator only)."""

    def _hand_camera(self, request: HandCameraRequest) -> tuple[Percept, ...]:
        if self._pixels is None:
            targets = self._targets(request.category)
        elif request.category not in self.categories:
            raise ValueError(
                f"no detector for {request.category!r} in {self.name}; "
                f"known: {list(self.categories)}"
            )
        point, why = self._arm_point(request.robot_point)
        if why:
            raise ValueError(f"hand camera: {why}")
        arm = self.robot_config.arm
        assert arm is not None
        self.counters.hand_camera[request.category] += 1
        eye = point + np.array([0.0, 0.0, arm.hand_height])
        basis = camera_basis(self._truth.yaw, -math.pi / 2.0)
        pixels = self._pixels
        frame = render(
            self.client,
            eye,
            basis,
            HAND_CAMERA,
            segmentation=pixels is None or self.evaluates_hand_frames,
        )
        if self.evaluates_hand_frames:
            self._hand_acquired(frame)
        if pixels is not None:
            percepts, seen, self._yaw_vars = detect_pixels(
                frame,
                self._truth,
                HAND_CAMERA,
                pixels,
                self._rng,
                sensor="hand_camera",
                category=request.category,
                timestamp=self._time,
                first_id=self._next_id,
                noise=HAND_CAMERA_NOISE,
                technique=Technique.STEREO,
                noise_scale=self.faults.noise_scale,
            )
            return self._emitted(seen, "hand_camera", request.category, percepts)
        return self._detect(
            frame,
            targets,
            HAND_CAMERA,
            "hand_camera",
            request.category,
            noise=HAND_CAMERA_NOISE,  # scaled by K in _detect
            technique=Technique.STEREO,  # disparity-based fine approach (Task 1.4)
        )
