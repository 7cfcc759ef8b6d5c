"""Scenes from mesh and CAD files (issue 24): STL, OBJ with material groups, PLY, glTF and
STEP through ``from_mesh``, TOML (``mesh = "file"``) and the command line; closed-form
checks on what comes out."""
import numpy as np
import pytest
import trimesh

from prosim import Material, form_factors, make_patches, solve
from prosim.cli import main
from prosim.errors import SceneError
from prosim.scene import from_mesh, load_scene

GLOW = Material("glow", reflectance=0.5, emission=1.0)
GREY = Material("grey", reflectance=0.6)
LAMP = Material("lamp", reflectance=0.0, emission=5.0)

OBJ = """mtllib room.mtl
v 0 0 0
v 2 0 0
v 2 2 0
v 0 2 0
v 0 0 2
v 2 0 2
v 2 2 2
v 0 2 2
usemtl floor
f 1 4 3
f 1 3 2
usemtl walls
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
usemtl lamp
f 5 6 7
f 5 7 8
"""
MTL = "newmtl floor\nKd 0.5 0.5 0.5\nnewmtl walls\nKd 0.7 0.7 0.7\nnewmtl lamp\nKd 1 1 1\n"


def room_with_a_box():
    """A 4 x 4 x 3 room (its inside the air) and a 1 x 1 x 1 box standing on its floor."""
    room = trimesh.creation.box((4, 4, 3))
    room.apply_translation((2, 2, 1.5))
    box = trimesh.creation.box((1, 1, 1))
    box.apply_translation((2, 2, 0.5))
    return trimesh.util.concatenate([room, box])


def furnace(scene):
    patches = make_patches(scene, max_edge=1.0)
    return patches, solve(patches, form_factors(patches, "analytic"), "direct")


@pytest.mark.parametrize("suffix", [".stl", ".ply", ".glb", ".obj"])
def test_a_closed_box_in_any_format_is_a_furnace(suffix, tmp_path):
    # a uniform closed box: B = E / (1 - rho) = 2 at every patch
    path = tmp_path / f"cube{suffix}"
    trimesh.creation.box((2, 2, 2)).export(path)
    scene = from_mesh(path, GLOW).build()
    patches, solution = furnace(scene)
    assert patches.areas.sum() == pytest.approx(24.0, rel=1e-12)
    assert np.allclose(solution.radiosity, 2.0, rtol=1e-9)
    # normals point into the air, the box's inside
    assert (np.einsum("ij,ij->i", patches.normals, -patches.centroids) > 0).all()


def test_contact_with_the_floor_is_removed(tmp_path):
    path = tmp_path / "room.stl"
    room_with_a_box().export(path)
    environment = from_mesh(path, GLOW)
    assert environment.name == "room" and len(environment.objects) == 1
    patches = make_patches(environment.build(), max_edge=1.0)
    # the room's inside (16 + 16 + 4 x 12) less the footprint, plus the box's five faces
    assert patches.areas.sum() == pytest.approx(80 - 1 + 5, rel=1e-12)


def test_obj_material_groups_take_their_materials(tmp_path):
    (tmp_path / "room.obj").write_text(OBJ)
    (tmp_path / "room.mtl").write_text(MTL)
    materials = {"floor": Material("floor", reflectance=0.5),
                 "walls": Material("walls", reflectance=0.7), "lamp": LAMP}
    patches = make_patches(from_mesh(tmp_path / "room.obj", materials).build(), max_edge=0.5)
    area = {m.name: patches.areas[patches.material == k].sum()
            for k, m in enumerate(patches.materials)}
    assert area == pytest.approx({"floor": 4.0, "walls": 16.0, "lamp": 4.0}, rel=1e-12)
    assert np.allclose(patches.normals[patches.material == patches.materials.index(LAMP)],
                       [0, 0, -1])                           # the ceiling faces down
    with pytest.raises(SceneError, match=r"no material for the groups \['walls'\]"):
        from_mesh(tmp_path / "room.obj", {"floor": GREY, "lamp": LAMP})


def test_step_solids_through_build123d(tmp_path):
    import build123d as bd

    room = bd.Pos(2, 2, 1.5) * bd.Box(4, 4, 3)
    box = bd.Pos(2, 2, 0.5) * bd.Box(1, 1, 1)
    path = tmp_path / "room.step"
    bd.export_step(bd.Compound([room, box]), str(path))
    patches = make_patches(from_mesh(path, GLOW).build(), max_edge=1.0)
    assert patches.areas.sum() == pytest.approx(84.0, rel=1e-9)


def test_toml_and_the_command_line(tmp_path, capsys):
    (tmp_path / "room.obj").write_text(OBJ)
    (tmp_path / "room.mtl").write_text(MTL)
    toml = tmp_path / "room.toml"
    toml.write_text('# the OBJ room\nmesh = "room.obj"\n[materials.floor]\nreflectance = 0.5\n'
                    '[materials.walls]\nreflectance = 0.7\n'
                    '[materials.lamp]\nreflectance = 0\nemission = 5\n')
    scene = load_scene(toml)
    assert scene.name == "room" and {m.name for m in scene.materials} == {"floor", "walls",
                                                                          "lamp"}
    (tmp_path / "room.mtl").write_text(MTL.replace("newmtl lamp\nKd 1 1 1\n", "newmtl lamp\n"))
    assert main(["run", str(tmp_path / "room.obj"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "mesh = 'room.obj'" in err and "no Kd for ['lamp']" in err
    assert all(f"'{group}'" in err.split("groups (")[1] for group in ("floor", "walls", "lamp"))
    assert main(["run", str(toml), "--out", str(tmp_path / "o"), "-k", "resolution=16"]) == 0
    toml.write_text('mesh = "room.obj"\n[materials.floor]\nreflectance = 0.5\n')
    with pytest.raises(SceneError,
                       match=r"room.toml:1: mesh = 'room.obj': .*no material.*\[materials.NAME\]"):
        load_scene(toml)


def test_an_obj_whose_mtl_gives_every_group_kd_runs_as_it_is(tmp_path):
    (tmp_path / "room.obj").write_text(OBJ)
    (tmp_path / "room.mtl").write_text(MTL.replace("Kd 1 1 1", "Kd 0 0 0\nKe 5 4 3"))
    scene = load_scene(tmp_path / "room.obj")
    lamp = next(m for m in scene.materials if m.name == "lamp")
    walls = next(m for m in scene.materials if m.name == "walls")
    assert np.allclose(lamp.emission, [5, 4, 3]) and np.allclose(walls.reflectance, 0.7)
    assert np.allclose(walls.emission, 0)
    assert main(["run", str(tmp_path / "room.obj"), "--out", str(tmp_path / "o"),
                 "-k", "resolution=16"]) == 0
    with pytest.raises(SceneError, match="takes no parameters"):
        load_scene(tmp_path / "room.obj", size=2)


def test_open_meshes_and_other_files_are_refused(tmp_path):
    box = trimesh.creation.box((1, 1, 1))
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-1], process=False)
    with pytest.raises(SceneError, match="is not closed"):
        from_mesh(open_box, GLOW).build()
    (tmp_path / "a.dxf").write_text("")
    with pytest.raises(SceneError, match=r"not a mesh or STEP file"):
        from_mesh(tmp_path / "a.dxf", GLOW)
    with pytest.raises(SceneError, match="no such file"):
        from_mesh(tmp_path / "none.stl", GLOW)
    with pytest.raises(SceneError, match="a prosim Material or a mapping"):
        from_mesh(box, "white")
