"""``prosim.export``: PLY, glTF, VTK and OBJ files read back by trimesh and pyvista give
the colours, radiosities and patch data that were written (issue 24)."""
import numpy as np
import pytest
import trimesh

from prosim import Material, solve
from prosim.errors import ProsimError
from prosim.export import export
from prosim.geometry import split_quads
from prosim.formfactors import form_factors
from prosim.patches.smoothing import vertex_radiosity
from prosim.records import Patches, Solution
from prosim.render.exposure import view_exposure
from prosim.render.tonemap import tone_map
from prosim.testing import box_faces

LAMP = Material("lamp", reflectance=0.0, emission=(4.0, 3.0, 2.0))
RED = Material("red", reflectance=(0.7, 0.2, 0.2))
WHITE = Material("white", reflectance=(0.7, 0.7, 0.7))


@pytest.fixture(scope="module")
def solution():
    faces = box_faces(np.zeros(3), np.ones(3), 3, inward=True)      # 54 quads, 9 a face
    # the lamp: the middle of the ceiling (faces -x, +x, -y, +y, -z, +z); the -x wall red
    materials = [LAMP if k == 49 else RED if k < 9 else WHITE for k in range(len(faces))]
    patches = Patches.from_polygons(faces, materials)
    return solve(patches, form_factors(patches, "analytic"), "direct")


def expected(solution):
    points, corners, values = vertex_radiosity(solution.patches, solution.radiosity)
    # the exposure of the picture from the scene's camera, as prosim run's pictures
    return points, corners, values, tone_map(values, view_exposure(solution.patches,
                                                                   solution.radiosity))


def test_ply_and_glb_carry_the_colours_and_the_raw_radiosity(solution, tmp_path):
    points, corners, values, colours = expected(solution)
    assert len(np.unique(colours, axis=0)) > 5                 # a picture, not one colour
    ply = trimesh.load(export(solution, tmp_path / "a.ply"), process=False)
    assert np.allclose(ply.vertices, points, atol=1e-6)
    assert np.array_equal(ply.visual.vertex_colors[:, :3], colours)
    raw = ply.metadata["_ply_raw"]["vertex"]["data"]
    back = np.stack([raw[f"radiosity_{b}"] for b in "rgb"], axis=1)
    assert np.allclose(back, values, rtol=1e-6)
    assert np.array_equal(ply.faces, split_quads(corners)[0])
    glb = trimesh.load(solution.export(tmp_path / "a.glb"), process=False, force="mesh")
    assert np.array_equal(glb.visual.vertex_colors[:, :3], colours)
    assert np.allclose(glb.vertex_attributes["_RADIOSITY"], values, rtol=1e-6)


def test_vtp_has_the_patches_with_their_data(solution, tmp_path):
    import pyvista as pv

    mesh = pv.read(export(solution, tmp_path / "a.vtp"))
    patches = solution.patches
    assert mesh.n_cells == patches.n                            # quads kept
    assert np.allclose(mesh.cell_data["radiosity"], solution.radiosity)
    assert np.allclose(mesh.cell_data["irradiance"], solution.irradiance)
    assert np.array_equal(mesh.cell_data["patch"], np.arange(patches.n))
    assert np.array_equal(mesh.cell_data["material"], patches.material)
    assert np.allclose(mesh.cell_data["area"], patches.areas)
    assert np.allclose(mesh.point_data["vertex radiosity"], expected(solution)[2])
    names = [str(name) for name in mesh.field_data["material names"]]
    assert names == [m.name for m in patches.materials]
    # the radiosity is the lamp's emission plus what the walls reflect: B = E + rho H
    rho = np.array([m.reflectance for m in patches.materials])[patches.material]
    emission = np.array([m.emission for m in patches.materials])[patches.material]
    assert np.allclose(mesh.cell_data["radiosity"],
                       emission + rho * mesh.cell_data["irradiance"], rtol=1e-9)


def test_obj_vertex_colours(solution, tmp_path):
    points, _, _, colours = expected(solution)
    obj = trimesh.load(export(solution, tmp_path / "a.obj"), process=False)
    assert len(obj.vertices) == len(points)
    assert np.abs(obj.visual.vertex_colors[:, :3].astype(int) - colours).max() <= 1


def test_bad_names_and_existing_files_are_refused(solution, tmp_path):
    with pytest.raises(ProsimError, match=r"\.ply, \.glb, \.vtp, \.obj"):
        export(solution, tmp_path / "a.stl")
    target = tmp_path / "a.ply"
    target.write_text("mine")
    with pytest.raises(ProsimError, match="exists"):
        export(solution, target)
    assert target.read_text() == "mine"
    export(solution, target, force=True)
    assert target.stat().st_size > 100
    bare = Solution(solution.radiosity, solution.areas, "direct")
    with pytest.raises(ProsimError, match="no patches"):
        export(bare, tmp_path / "b.ply")
