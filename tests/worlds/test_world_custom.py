"""Bring your own world: primitive and URDF objects, one layout code path, the contract."""

import math
import re
from pathlib import Path

import numpy as np
import pytest

import worlds
from worlds import CameraRequest, Grasp, MoveTo, NoseRequest, Pose2D, check_world
from worlds.clutter import ClutterWorld
from worlds.coffee import CoffeeWorld
from worlds.custom import CustomWorld, box, cylinder, sphere, urdf
from worlds.layout import LaidOutWorld, Layout, Placed, Scenery
from worlds.scene import ObjectSpec, surface_triangles, urdf_half_extents
from worlds.suitcase import SuitcaseWorld

ROOT = Path(__file__).resolve().parents[2]
CAN_URDF = """<?xml version="1.0"?>
<robot name="can">
  <link name="base">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><geometry><cylinder radius="0.03" length="0.12"/></geometry></visual>
    <collision><geometry><cylinder radius="0.03" length="0.12"/></geometry></collision>
  </link>
</robot>
"""
FLOOR = Scenery((2.0, 2.0, 0.01), (1.0, 0.0, -0.01), (0.6, 0.6, 0.55, 1.0))
ROBOT = worlds.RobotConfig(camera_pitch_deg=-35.0, nose_offset=(0.45, 0.0, 0.8))
MEASURED = {
    "hue",
    "saturation",
    "value",
    "width",
    "height",
    "size",
    "yaw",
    "visible_fraction",
    "distance",
    "label",
}


@pytest.fixture()
def can_file(tmp_path: Path) -> Path:
    path = tmp_path / "can.urdf"
    path.write_text(CAN_URDF)
    return path


def desk_layout(can_file: Path) -> Layout:
    desk = box("desk", "desk", (0.8, 1.2, 0.7), (0.55, 0.35, 0.2, 1.0), surface=True)
    mug = cylinder(
        "mug",
        "cup",
        0.04,
        0.1,
        (0.92, 0.92, 0.9, 1.0),
        graspable=True,
        odour=(1.5, 0.5, 0.2, 1.0, 0.2, 1.0),
    )
    ball = sphere("ball", "ball", 0.06, (0.1, 0.3, 0.9, 1.0))
    can = urdf("can", "can", can_file, (0.9, 0.8, 0.1, 1.0), graspable=True)
    crate = box("crate", "crate", (0.3, 0.4, 0.3), (0.8, 0.2, 0.1, 1.0), label=True)
    return Layout(
        objects=(
            Placed(desk, 1.3, 0.0),
            Placed(mug, 1.0, 0.2, on="desk"),
            Placed(ball, 1.0, -0.2, on="desk"),
            Placed(can, 1.05, 0.0, on="desk"),
            Placed(crate, 1.4, 1.1, yaw=math.atan2(-1.1, -1.4)),  # label toward us
        ),
        scenery=(FLOOR,),
    )


def desk_world(can_file: Path, seed: int = 0) -> CustomWorld:
    return CustomWorld(desk_layout(can_file), name="desk", robot=ROBOT, seed=seed)


def by_category(world: CustomWorld) -> dict[str, list[worlds.Percept]]:
    return {c: list(world.sense(CameraRequest(c))) for c in world.categories}


def test_a_custom_world_passes_the_contract_check(can_file: Path) -> None:
    check_world(desk_world(can_file, seed=3), seed=3)


def test_a_layout_function_varies_the_scene_with_the_seed(can_file: Path) -> None:
    def scattered(rng: np.random.Generator) -> Layout:
        x, y = rng.uniform(0.9, 1.3), rng.uniform(-0.3, 0.3)
        ball = sphere("ball", "ball", 0.06, (0.1, 0.3, 0.9, 1.0))
        return Layout((Placed(ball, float(x), float(y)),), (FLOOR,))

    check_world(CustomWorld(scattered, seed=1), seed=1)
    positions = set()
    for seed in (0, 1):
        with CustomWorld(scattered, seed=seed) as world:
            positions.add(world.true_position("ball"))
    assert len(positions) == 2


def test_every_shape_is_seen_in_its_colour_and_size(can_file: Path) -> None:
    with desk_world(can_file) as world:
        seen = by_category(world)
        assert {c: len(p) for c, p in seen.items()} == dict.fromkeys(
            ("ball", "can", "crate", "cup", "desk"), 1
        )
        (ball,) = seen["ball"]
        assert 215.0 < ball.attributes["hue"] < 235.0  # (0.1, 0.3, 0.9) is 225°
        assert ball.attributes["size"] == pytest.approx(0.12, abs=0.02)
        (can,) = seen["can"]
        assert 45.0 < can.attributes["hue"] < 60.0  # (0.9, 0.8, 0.1) is 52.5°
        assert can.attributes["size"] == pytest.approx(0.12, abs=0.02)
        for percepts in seen.values():
            for percept in percepts:
                assert set(percept.attributes) <= MEASURED


def test_objects_stand_on_what_the_layout_says(can_file: Path) -> None:
    with desk_world(can_file) as world:
        assert world.true_position("desk")[2] == pytest.approx(0.35)
        assert world.true_position("mug")[2] == pytest.approx(0.7 + 0.05)
        assert world.true_position("ball")[2] == pytest.approx(0.7 + 0.06)
        # The measured box of a URDF model includes pybullet's 2 mm collision margin.
        assert world.true_position("can")[2] == pytest.approx(0.7 + 0.062)
        assert world.true_position("crate")[2] == pytest.approx(0.15)


def test_the_label_is_read_from_close_by_and_facing_it(can_file: Path) -> None:
    with desk_world(can_file) as world:
        (far,) = world.sense(CameraRequest("crate"))
        assert "label" not in far.attributes  # 1.8 m away: too far to read
        x, y, _ = world.true_position("crate")
        bearing = math.atan2(y, x)
        stand = (x - 0.8 * math.cos(bearing), y - 0.8 * math.sin(bearing))
        world.apply(MoveTo(Pose2D(*stand, bearing)))
        (near,) = world.sense(CameraRequest("crate"))
        assert near.attributes["label"] == 1.0


def test_a_readable_front_without_a_label_reads_no_label() -> None:
    plain = box("crate", "crate", (0.3, 0.4, 0.3), (0.8, 0.2, 0.1, 1.0))
    read = box(
        "crate", "crate", (0.3, 0.4, 0.3), (0.8, 0.2, 0.1, 1.0), readable_front=True
    )
    assert not plain.readable_front and plain.label_rgba is None
    for spec, expected in ((plain, None), (read, 0.0)):
        layout = Layout((Placed(spec, 1.0, 0.0, yaw=math.pi),), (FLOOR,))
        with CustomWorld(layout, robot=ROBOT, seed=0) as world:
            (seen,) = world.sense(CameraRequest("crate"))
            assert seen.attributes.get("label") == expected


def test_the_nose_smells_the_mug_from_behind_it(can_file: Path) -> None:
    with desk_world(can_file) as world:

        def smell() -> np.ndarray:
            (reading,) = world.sense(NoseRequest())
            channels = sorted(k for k in reading.attributes if k.startswith("odour_"))
            return np.array([reading.attributes[k] for k in channels])

        away = smell()  # at the start, 1 m from the mug: the sensor's baseline
        x, y, _ = world.true_position("mug")
        world.apply(MoveTo(Pose2D(x - 0.45, y, 0.0)))
        near = smell()
        # every channel responds to the mug's compounds (z = 1 + b + g s + noise)
        assert (near > away + 0.1).all() and (near - away).mean() > 0.3


def test_only_graspable_objects_can_be_picked(can_file: Path) -> None:
    with desk_world(can_file) as world:
        world.apply(MoveTo(Pose2D(0.4, 0.0, 0.0)))
        robot = world.true_pose()
        for name, graspable in (("ball", False), ("can", True)):
            point = robot.to_frame(np.array([world.true_position(name)]))[0]
            result = world.apply(Grasp(tuple(float(c) for c in point)))
            assert result.success is graspable, (name, result.message)
        assert world.held_object() == "can"


def test_noise_is_on_by_default_and_seeded(can_file: Path) -> None:
    def hues(seed: int) -> tuple[float, ...]:
        with desk_world(can_file, seed=seed) as world:
            return tuple(
                p.attributes["hue"] for ps in by_category(world).values() for p in ps
            )

    assert hues(0) == hues(0)
    assert hues(0) != hues(1)


@pytest.mark.parametrize("world_class", [SuitcaseWorld, CoffeeWorld, ClutterWorld])
def test_scenarios_and_custom_worlds_share_one_code_path(world_class) -> None:
    assert issubclass(world_class, LaidOutWorld)
    # A custom world's default detector is the oracle (it has no trained one).
    with world_class(seed=5, detector="oracle") as scenario:
        expected = [
            (p.category, p.position, sorted(p.attributes.items()))
            for c in scenario.categories
            for p in scenario.sense(CameraRequest(c))
        ]
        twin = CustomWorld(scenario.layout, robot=scenario.robot_config, seed=5)
        with twin:
            got = [
                (p.category, p.position, sorted(p.attributes.items()))
                for c in twin.categories
                for p in twin.sense(CameraRequest(c))
            ]
            assert twin.expected_positions() == scenario.expected_positions()
    assert got == expected


def test_urdf_extents_are_measured_about_the_origin(can_file: Path) -> None:
    # pybullet's bounding boxes include its 2 mm collision margin.
    half = urdf_half_extents(can_file)
    assert half == pytest.approx((0.032, 0.032, 0.062), abs=1e-4)


def test_a_missing_urdf_names_the_file(tmp_path: Path) -> None:
    missing = tmp_path / "nope.urdf"
    with pytest.raises(ValueError, match=re.escape(str(missing))):
        urdf("x", "x", missing, (1, 1, 1, 1))
    with pytest.raises(ValueError, match=re.escape(str(missing))):
        urdf("x", "x", missing, (1, 1, 1, 1), half_extents=(0.1, 0.1, 0.1))


def test_an_unloadable_urdf_names_the_file(tmp_path: Path) -> None:
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot")
    with pytest.raises(ValueError, match=re.escape(str(broken))):
        urdf("x", "x", broken, (1, 1, 1, 1))


def test_bad_layouts_are_rejected() -> None:
    ball = sphere("ball", "ball", 0.05, (1, 0, 0, 1))
    crate = box("crate", "crate", (0.2, 0.2, 0.2), (1, 0, 0, 1))
    with pytest.raises(ValueError, match="not a surface"):
        Layout((Placed(crate, 1.0, 0.0), Placed(ball, 1.0, 0.0, on="crate")))
    with pytest.raises(ValueError, match="placed twice"):
        Layout((Placed(ball, 1.0, 0.0), Placed(ball, 2.0, 0.0)))
    with pytest.raises(ValueError, match="not placed"):
        Layout((Placed(ball, 1.0, 0.0),), expected={"cup": (0.0, 0.0)})
    with pytest.raises(ValueError, match="three equal radii"):
        ObjectSpec("b", "ball", "sphere", (0.1, 0.2, 0.1), (1, 0, 0, 1))
    with pytest.raises(ValueError, match="urdf file goes with shape 'urdf'"):
        ObjectSpec("b", "ball", "box", (0.1, 0.1, 0.1), (1, 0, 0, 1), urdf="b.urdf")


def test_a_missing_pddl_file_names_it(tmp_path: Path) -> None:
    layout = Layout((Placed(sphere("ball", "ball", 0.05, (1, 0, 0, 1)), 1.0, 0.0),))
    with pytest.raises(ValueError, match="domain.pddl"):
        CustomWorld(layout, pddl=(tmp_path / "domain.pddl", tmp_path / "p.pddl"))
    with CustomWorld(layout) as world, pytest.raises(FileNotFoundError):
        world.pddl_files()


def test_defaults_give_each_object_its_category_as_type() -> None:
    layout = Layout((Placed(sphere("ball", "ball", 0.05, (1, 0, 0, 1)), 1.0, 0.0),))
    with CustomWorld(layout) as world:
        assert world.descriptions() == {
            "ball": {"type": "ball", "predicates": frozenset()}
        }
        assert world.grounding() == {"ball": {}}
    given = {"ball": {"type": "ball", "predicates": frozenset({"red"})}}
    with CustomWorld(layout, descriptions=given) as world:
        assert world.descriptions() == given
        assert world.expected_positions() == {"ball": (1.0, 0.0)}


def test_the_sphere_silhouette_is_a_closed_polyhedron_inside_the_ball() -> None:
    tris = surface_triangles(ObjectSpec("b", "b", "sphere", (0.1,) * 3, (1, 0, 0, 1)))
    assert np.linalg.norm(tris, axis=-1).max() == pytest.approx(0.1)
    edges = {}
    for t in tris:
        for i in range(3):
            key = tuple(
                sorted((tuple(np.round(t[i], 9)), tuple(np.round(t[i - 1], 9))))
            )
            edges[key] = edges.get(key, 0) + 1
    assert set(edges.values()) == {2}  # every edge is shared by two faces: closed


def test_the_worlds_readme_example_runs(tmp_path: Path, monkeypatch) -> None:
    text = (ROOT / "worlds" / "README.md").read_text()
    section = text.split("## Bring your own world", 1)[1].split("\n## ", 1)[0]
    [example] = re.findall(r"```python\n(.*?)```", section, re.S)
    monkeypatch.chdir(ROOT)
    namespace: dict[str, object] = {}
    exec(compile(example, "worlds/README.md", "exec"), namespace)
    assert isinstance(namespace["world"], CustomWorld)
