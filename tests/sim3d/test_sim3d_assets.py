"""Every scene compiles and steps 1 s under pseudo-random hand motions without MuJoCo warnings
(as Menagerie's model_test), and every asset folder has its files (model_dir_test)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from lfo.sim3d import scene as scene_mod
from lfo.sim3d.scene import ASSETS_DIR, Scene, build_scene, compile_model
from lfo.utils.errors import InputError

# isort: split
import mujoco  # noqa: E402  (after lfo.sim3d: MUJOCO_GL is chosen there)

SCENES = sorted(ASSETS_DIR.glob("*/scene*.xml"))
FOLDERS = sorted(p for p in ASSETS_DIR.iterdir() if p.is_dir())


def _warnings(data: mujoco.MjData) -> dict[str, int]:
    return {mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(data.warning) if w.number}


def _step_randomly(model: mujoco.MjModel, data: mujoco.MjData, seconds: float = 1.0, seed: int = 0) -> None:
    """Pseudo-random controls in each actuator's range, held for 0.1 s each."""
    rng = np.random.default_rng(seed)
    lo, hi = model.actuator_ctrlrange.T if model.nu else (np.zeros(0), np.zeros(0))
    steps = int(round(seconds / model.opt.timestep))
    hold = max(1, int(round(0.1 / model.opt.timestep)))
    for i in range(steps):
        if model.nu and i % hold == 0:
            data.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(model, data)


def test_scenes_found():
    assert {p.parent.name for p in SCENES} >= {"table", "cube", "hand", "kinect", "scene"}


@pytest.mark.parametrize("path", SCENES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_scene_xml_compiles_and_steps(path: Path):
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    _step_randomly(model, data)
    assert not _warnings(data), f"{path}: MuJoCo warnings {_warnings(data)}"
    assert np.all(np.isfinite(data.qpos))


def test_composed_scene_steps_under_random_hand_motion():
    sc = Scene.build()
    sc.set_blocks([[0.2, 0.1, 0.3], [-0.3, -0.1, -0.5]])
    # Hand targets over the whole table at and above cube height (it hits the cubes now and then).
    rng = np.random.default_rng(1)
    for i in range(int(1.0 / 0.1)):
        x, y = rng.uniform(-0.7, 0.7, 2)
        sc.set_hand_target(x, y, rng.uniform(0.1, 0.5), rng.uniform(-3, 3))
        if i == 5:
            sc.grip(0)
        sc.step(int(round(0.1 / sc.model.opt.timestep)))
    assert sc.data.time == pytest.approx(1.0, abs=0.01)
    assert not sc.warnings(), sc.warnings()
    assert np.all(np.isfinite(sc.data.qpos))


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_asset_folder_lint(folder: Path):
    names = {p.name for p in folder.iterdir()}
    for required in ("README.md", "CHANGELOG.md", "scene.xml"):
        assert required in names, f"{folder.name}/: missing {required}"
    if folder.name != "scene":
        assert f"{folder.name}.xml" in names, f"{folder.name}/: missing {folder.name}.xml"
    for xml in folder.glob("*.xml"):
        text = xml.read_text(encoding="utf-8")
        assert text.lstrip().startswith("<!--"), f"{folder.name}/{xml.name}: should open with a comment saying what it is"
    extra = names - {"README.md", "CHANGELOG.md", "assets", "markers.json"} - {p.name for p in folder.glob("*.xml")}
    assert not extra, f"{folder.name}/: unexpected files {sorted(extra)}"


def test_markers_file_matches_textures():
    meta = json.loads((ASSETS_DIR / "cube" / "markers.json").read_text())
    ids = [i for b in meta["blocks"] for i in b["faces"].values()]
    assert len(ids) == len(set(ids)) == 12, "every face of both cubes needs its own marker id"
    for block in meta["blocks"]:
        for marker_id in block["faces"].values():
            png = ASSETS_DIR / "cube" / "assets" / f"marker_{marker_id}.png"
            assert png.is_file(), f"cube/: {png.name} missing (run scripts/make_marker_textures.py)"
            assert png.stat().st_size < 4096, f"cube/: {png.name} is {png.stat().st_size} bytes, keep textures small"
            assert len(block["codes"][str(marker_id)]) == 25
    assert abs(meta["glyph_side"] - 0.0875) < 0.002


def test_scene_names_and_sizes():
    model = compile_model(build_scene(table=(-0.5, -0.4, 0.5, 0.4)))
    assert model.geom("top").size[:2] == pytest.approx([0.5, 0.4])
    assert model.geom("cube_a/collision").size == pytest.approx([0.0762] * 3)
    tex_b = model.texture("cube_b/cube_faces")
    tex_a = model.texture("cube_a/cube_faces")
    pa = model.tex_data[model.tex_adr[tex_a.id]: model.tex_adr[tex_a.id] + 3 * 244 * 244 * 6]
    pb = model.tex_data[model.tex_adr[tex_b.id]: model.tex_adr[tex_b.id] + 3 * 244 * 244 * 6]
    assert not np.array_equal(pa, pb), "the two cubes must carry different markers"


def test_missing_asset_is_a_clear_error(tmp_path):
    copy = tmp_path / "mjcf"
    shutil.copytree(ASSETS_DIR, copy)
    (copy / "cube" / "cube.xml").unlink()
    with pytest.raises(InputError, match="missing asset cube/cube.xml"):
        build_scene(assets_dir=copy)
    (copy / "cube" / "cube.xml").write_text((ASSETS_DIR / "cube" / "cube.xml").read_text())
    (copy / "cube" / "assets" / "marker_7.png").unlink()
    with pytest.raises(InputError, match="marker_7.png"):
        build_scene(assets_dir=copy)


def test_empty_table_extent_refused():
    with pytest.raises(InputError, match="empty"):
        build_scene(table=(0.5, 0.0, 0.4, 1.0))
    assert scene_mod.BLOCKS == ("cube_a", "cube_b")


def test_marker_textures_reproduce(tmp_path):
    import importlib.util

    script = ASSETS_DIR.parents[1] / "scripts" / "make_marker_textures.py"
    spec = importlib.util.spec_from_file_location("make_marker_textures", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    files = module.write_textures(tmp_path)
    assert len(files) == 13
    for f in files:
        committed = ASSETS_DIR / "cube" / f.relative_to(tmp_path)
        assert committed.read_bytes() == f.read_bytes(), f"cube/{committed.name} differs from the generator's output"
