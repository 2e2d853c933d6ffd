import argparse
import json
import warnings

import matplotlib.image as mpimg
import numpy as np
import pytest

import worlds
from executor.commands import bench_perception
from worlds import make_world, render
from worlds.connection import connect, has_display
from worlds.render import encode_png


@pytest.mark.parametrize("view", ["overview", "robot"])
def test_render_writes_a_png_of_the_scene(tmp_path, view: str) -> None:
    with make_world("suitcase", seed=0) as world:
        path = render(world, tmp_path / f"{view}.png", view=view, width=160, height=120)
    image = mpimg.imread(path)
    assert image.shape[:2] == (120, 160)
    assert np.std(image[..., :3]) > 0.02  # not a blank frame


def test_render_rejects_an_unknown_view(tmp_path) -> None:
    with (
        make_world("clutter", n=1, seed=0) as world,
        pytest.raises(ValueError, match="view"),
    ):
        render(world, tmp_path / "x.png", view="top")


def test_gui_without_a_display_warns_and_runs_headless(monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    if has_display():
        pytest.skip("this platform always has a display")
    with pytest.warns(RuntimeWarning, match="no display.*headless"):
        client = connect(gui=True)
    import pybullet as p

    assert p.getConnectionInfo(client)["connectionMethod"] == p.DIRECT
    p.disconnect(physicsClientId=client)


def test_headless_connect_is_silent() -> None:
    import pybullet as p

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        client = connect(gui=False)
    p.disconnect(physicsClientId=client)


def bench_args(**overrides) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    bench_perception.add_arguments(parser)
    args = parser.parse_args([])
    for key, value in overrides.items():
        setattr(args, key, value)
    return args


def test_bench_perception_prints_its_figures_as_json(capsys) -> None:
    assert bench_perception.run(bench_args(json=True, objects=3, cycles=2)) == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result) >= {"hz", "objects", "width", "height"}
    assert result["objects"] == 3 and result["width"] == 320 and result["hz"] > 0


@pytest.mark.parametrize(
    "argv", [["--objects", "0"], ["--cycles", "0"], ["--width", "2"]]
)
def test_bench_perception_bad_input_is_refused_naming_the_flag(argv, capsys) -> None:
    parser = argparse.ArgumentParser()
    bench_perception.add_arguments(parser)
    with pytest.raises(SystemExit) as error:
        parser.parse_args(argv)
    assert error.value.code == 2
    assert f"argument {argv[0]}: must be in" in capsys.readouterr().err


def test_bench_perception_prints_a_readable_line(capsys) -> None:
    assert bench_perception.run(bench_args(objects=2, cycles=2)) == 0
    out = capsys.readouterr().out
    assert out.startswith("perception (pixels): ")
    assert "2 objects detected at 320x240" in out and "oracle" in out


def test_gui_with_a_display_no_x_server_answers_warns_and_runs_headless(
    monkeypatch,
) -> None:
    import sys

    if not sys.platform.startswith("linux"):
        pytest.skip("the X server is probed on Linux")
    monkeypatch.setenv("DISPLAY", ":9731")  # no server there: pybullet would exit(1)
    with pytest.warns(RuntimeWarning, match="no X server answers.*headless"):
        client = connect(gui=True)
    import pybullet as p

    assert p.getConnectionInfo(client)["connectionMethod"] == p.DIRECT
    p.disconnect(physicsClientId=client)


def test_make_world_with_gui_but_no_display_runs_headless(monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    if has_display():
        pytest.skip("this platform always has a display")
    with pytest.warns(RuntimeWarning, match="headless"):
        world = make_world("clutter", n=1, seed=0, gui=True)
    with world:
        assert world.sense(worlds.CameraRequest("thing"))


@pytest.mark.parametrize(
    "image",
    [np.zeros((4, 4), np.uint8), np.zeros((4, 4, 4), np.uint8), np.zeros((4, 4, 3))],
)
def test_encode_png_rejects_what_is_not_rgb8(image: np.ndarray) -> None:
    with pytest.raises(ValueError, match="uint8"):
        encode_png(image)


def test_encoded_png_decodes_to_the_same_pixels(tmp_path) -> None:
    rgb = np.random.default_rng(0).integers(0, 256, (5, 7, 3), dtype=np.uint8)
    path = tmp_path / "x.png"
    path.write_bytes(encode_png(rgb))
    assert np.array_equal(
        (mpimg.imread(path)[..., :3] * 255).round().astype(np.uint8), rgb
    )
