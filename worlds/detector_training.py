"""Offline data for the pixel detector: rendered views labelled by the evaluator's truth.

EVALUATOR SIDE. This module reads the renderer's id buffer and the worlds'
true object poses to label training and calibration data; it is never on the
robot's percept path. :func:`collect` puts the robot (head camera) and the hand
camera at many poses in many worlds (seeds far from the experiments': 10000 on
for training, 20000 on for calibration, 30000 on for the detector benchmark),
segments each image from its pixels (:func:`worlds.pixel_detector.find_regions`
without the classifier) and labels every region by the body owning most of its
pixels: that object's class, or ``none`` for scenery.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from worlds.bullet import pybullet as p
from worlds.camera import CameraConfig, Frame, render
from worlds.classifier import NONE
from worlds.contract import Wait
from worlds.geometry import Pose2D, camera_basis
from worlds.pixel_detector import segment_regions
from worlds.robot import HAND_CAMERA
from worlds.segmentation import SegmenterConfig
from worlds.world import BulletWorld

#: First world seed of each use, far from the experiments' 0-999.
TRAIN_SEEDS = 10_000
CALIBRATION_SEEDS = 20_000
BENCH_SEEDS = 30_000


@dataclass(frozen=True, slots=True)
class Truth:
    """What the evaluator knows of one object in a view.

    Attributes:
        category: Its class.
        centre: Its true centre (robot frame, m).
        top: The centre of its top face (robot frame, m): what the hand
            camera's fine approach measures.
        ground: Where the camera's ray through its centre meets the ground
            (robot frame, m): what a monocular camera measures.
        yaw: Its long horizontal axis (robot frame, rad).
        extent: Its largest extent (m).
        visible: Its pixels in the id buffer.
    """

    category: str
    centre: np.ndarray
    top: np.ndarray
    ground: np.ndarray
    yaw: float
    extent: float
    visible: int


@dataclass(frozen=True, slots=True, eq=False)
class View:
    """One image with its regions, features and truth.

    Attributes:
        sensor: ``camera`` or ``hand_camera``.
        frame: The frame (with its id buffer, for the truth).
        config: The camera that took it.
        robot: The robot's pose (the camera is calibrated to it).
        labels: Region index per pixel from the pixel segmenter.
        depth: The depth the regions were cut by.
        stats: The regions' summary (:func:`worlds.regions.summarise`).
        features: The regions' classifier features.
        truth: Each region's true class (``none`` for scenery).
        owner: Each region's majority object name, or None (scenery).
        purity: Share of each region's pixels its majority body owns.
        objects: Name -> what is true of every object in the scene.
    """

    sensor: str
    frame: Frame
    config: CameraConfig
    robot: Pose2D
    labels: np.ndarray
    depth: np.ndarray
    stats: dict[str, np.ndarray]
    features: np.ndarray
    truth: list[str]
    owner: list[str | None]
    purity: np.ndarray
    objects: dict[str, Truth]


def regions_of(
    frame: Frame, config: CameraConfig, segmenter: SegmenterConfig | None = None
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], np.ndarray]:
    """Return the pixel segmenter's regions as the detector sees them.

    Labels, depth, summary and classifier features, by the detector's own
    :func:`worlds.pixel_detector.segment_regions`.
    """
    return segment_regions(frame, config, segmenter or SegmenterConfig())


def label_view(
    world: BulletWorld,
    sensor: str,
    frame: Frame,
    config: CameraConfig,
    segmenter: SegmenterConfig | None = None,
) -> View:
    """Segment a frame from its pixels and label its regions by the id buffer."""
    assert frame.seg is not None
    labels, depth, stats, features = regions_of(frame, config, segmenter)
    body = np.where(frame.seg >= 0, frame.seg & 0xFFFFFF, -1)
    owners: dict[int, str] = {}
    objects = {}
    robot = world._truth
    for name, obj in world._objects.items():
        owners[obj.body] = name
        if obj.label is not None:
            owners[obj.label] = name
        centre = robot.to_frame(obj.position[None, :])[0]
        yaw = obj.yaw - robot.yaw
        hx, hy, hz = obj.spec.half_extents
        if hy > hx:
            yaw += math.pi / 2.0  # the long horizontal axis
        visible = int(np.count_nonzero(body == obj.body))
        top = centre + np.array([0.0, 0.0, hz])
        eye = robot.to_frame(frame.eye[None, :])[0]
        ray = centre - eye
        ground = eye + ray * (-eye[2] / min(float(ray[2]), -1e-9))  # z = 0
        objects[name] = Truth(
            obj.spec.category,
            centre,
            top,
            ground,
            yaw,
            2.0 * max(hx, hy, hz),
            visible,
        )
    count = len(stats["pixels"])
    truth: list[str] = [NONE] * count
    owner: list[str | None] = [None] * count
    purity = np.zeros(count)
    flat_labels, flat_body = labels.ravel(), body.ravel()
    sel = flat_labels >= 0
    span = int(flat_body.max()) + 2
    keys, counts = np.unique(
        flat_labels[sel].astype(np.int64) * span + flat_body[sel] + 1,
        return_counts=True,
    )
    region_of, body_of = np.divmod(keys, span)
    for k in range(count):
        rows = region_of == k
        if not rows.any():
            continue
        j = int(np.argmax(counts[rows]))
        purity[k] = counts[rows][j] / counts[rows].sum()
        who = owners.get(int(body_of[rows][j]) - 1)
        if who is not None:
            owner[k] = who
            truth[k] = world._objects[who].spec.category
    return View(
        sensor,
        frame,
        config,
        robot,
        labels,
        depth,
        stats,
        features,
        truth,
        owner,
        purity,
        objects,
    )


def _set_pose(world: BulletWorld, pose: Pose2D) -> None:
    """Put the robot at a pose, belief and truth (evaluator only)."""
    world._truth = pose
    world._belief = pose
    world._sync_robot()


def _head_frame(world: BulletWorld) -> Frame:
    return world.head_frame(segmentation=True)


def view_poses(
    world: BulletWorld, rng: np.random.Generator, count: int
) -> list[Pose2D]:
    """Return robot poses looking at the world's objects from various places.

    The start pose, the stations, then poses at a random distance and bearing
    from a random object, turned toward it (with some error).
    """
    poses = [world._truth, *world.stations.values()]
    names = [n for n, o in world._objects.items() if not o.held]
    near, far = (5.0, 30.0) if world.camera_config.monocular else (0.5, 3.5)
    while len(poses) < count:
        obj = world._objects[names[int(rng.integers(len(names)))]]
        if world.camera_config.monocular:
            x, y = rng.uniform(-25.0, 25.0), rng.uniform(-6.0, 6.0)
            poses.append(Pose2D(x, y, 0.0))
            continue
        d = rng.uniform(near, far)
        if rng.random() < 0.7:  # mostly from the front, as the robot approaches
            bearing = obj.yaw + rng.uniform(-1.2, 1.2)
        else:
            bearing = rng.uniform(-math.pi, math.pi)
        x = obj.position[0] + d * math.cos(bearing)
        y = obj.position[1] + d * math.sin(bearing)
        heading = math.atan2(obj.position[1] - y, obj.position[0] - x)
        poses.append(Pose2D(x, y, heading + rng.uniform(-0.3, 0.3)))
    return poses[:count]


def hand_frames(
    world: BulletWorld, rng: np.random.Generator
) -> Iterator[tuple[Frame, CameraConfig]]:
    """Yield hand-camera frames above each graspable object and each surface.

    The camera looks down from a random height above the object's top (0.12
    to 0.9 m: the fine approach's close looks to the overviews of a shelf), a
    few cm off its centre; above a surface from 0.3 m up.
    """
    arm = world.robot_config.arm
    if arm is None:
        return
    for obj in list(world._objects.values()):
        if not (obj.spec.graspable or obj.spec.surface) or obj.held:
            continue
        top = obj.position[2] + obj.spec.half_extents[2]
        lift = rng.uniform(0.12, 0.9) if obj.spec.graspable else rng.uniform(0.3, 0.9)
        eye = np.array([*(obj.position[:2] + rng.uniform(-0.03, 0.03, 2)), top + lift])
        basis = camera_basis(world._truth.yaw, -math.pi / 2.0)
        yield render(world.client, eye, basis, HAND_CAMERA), HAND_CAMERA


def vary_scene(world: BulletWorld, rng: np.random.Generator) -> None:
    """Put some objects where a run puts them (evaluator only).

    In the library: a few books of the first shelf standing in a row on the
    second shelf, as Task 5 leaves them, and one lying on the holder, as
    Task 2 puts it; nothing elsewhere.
    """
    shelf = getattr(world, "second_shelf", None)
    holder = world._objects.get("holder")
    if shelf is None or holder is None:
        return
    books = [n for n, o in world._objects.items() if o.spec.category == "book"]
    order = rng.permutation(len(books))
    moved = int(rng.integers(0, min(len(books), 8) + 1))
    cart = world._objects["cart"]
    axis = np.array([math.cos(cart.yaw), math.sin(cart.yaw)])
    spacing = float(rng.uniform(0.032, 0.045))
    board = world._cart_bodies[0]  # type: ignore[attr-defined]
    shelf_top = p.getAABB(board, physicsClientId=world.client)[1][2]
    for k in range(moved):
        obj = world._objects[books[int(order[k])]]
        xy = np.asarray(shelf) + (k - (moved - 1) / 2.0) * spacing * axis
        z = shelf_top + obj.spec.half_extents[2]
        world._set_object(obj, np.array([*xy, z]), cart.yaw)
    if moved < len(books) and rng.random() < 0.7:
        obj = world._objects[books[int(order[moved])]]
        z = holder.position[2] + holder.spec.half_extents[2] + obj.spec.half_extents[2]
        world._set_object(obj, np.array([*holder.position[:2], z]), holder.yaw)


def collect(
    world: BulletWorld,
    seeds: range,
    *,
    views: int = 12,
    segmenter: SegmenterConfig | None = None,
) -> Iterator[tuple[int, View]]:
    """Yield (seed, labelled view) over many resets of a world.

    Each seed: the scene varied as runs leave it (:func:`vary_scene`),
    ``views`` head-camera images (:func:`view_poses`; the traffic world also
    lets a random time pass) and one hand-camera image above each graspable
    object and each surface from one of those poses.
    """
    for seed in seeds:
        world.reset(seed)
        rng = np.random.default_rng((seed, 0x7EA1))
        vary_scene(world, rng)
        if world.camera_config.monocular:
            world.apply(Wait(float(rng.uniform(0.0, 12.0))))
        for k, pose in enumerate(view_poses(world, rng, views)):
            _set_pose(world, pose)
            frame = _head_frame(world)
            yield (
                seed,
                label_view(world, "camera", frame, world.camera_config, segmenter),
            )
            if world.camera_config.monocular:
                world.apply(Wait(float(rng.uniform(0.0, 1.5))))
            if k == 1 or (k == 0 and views == 1):
                for hand, config in hand_frames(world, rng):
                    yield (
                        seed,
                        label_view(world, "hand_camera", hand, config, segmenter),
                    )
