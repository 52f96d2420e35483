"""Round trips and error reporting of the mesh file formats: LaWGS, STL ASCII/binary, VTK legacy."""

from __future__ import annotations

import numpy as np
import pytest

from aga_studio.physics import mesh_io
from aga_studio.physics.mesh import REGIONS, PanelMesh
from aga_studio.physics.mesh_io import LawgsObject, MeshFileError
from aga_studio.physics.waverider import build_waverider


@pytest.fixture(scope="module")
def shape():
    # blunted convex waverider of the paper's design space (l, w, r_n of Table 2 Soln 1)
    s = build_waverider(20.0, 4.1509, 6.0, 4.0, 0.5, 0.5, 0.10, n_stream=24, n_span=16)
    assert s.feasible
    return s


def _same_body(a: PanelMesh, b: PanelMesh, rel: float) -> None:
    assert b.is_watertight()
    assert b.volume_m3 == pytest.approx(a.volume_m3, rel=rel)
    assert b.wetted_area_m2 == pytest.approx(a.wetted_area_m2, rel=rel)
    assert b.base_area_m2 == pytest.approx(a.base_area_m2, rel=rel)
    assert b.planform_area_m2 == pytest.approx(a.planform_area_m2, rel=rel)


def test_lawgs_round_trip_with_symmetry_and_named_regions(shape, tmp_path):
    path = tmp_path / "waverider.wgs"
    mesh_io.write_lawgs(path, shape.lawgs_objects(), title="soln 1")
    text = path.read_text().splitlines()
    assert text[0] == "'soln 1'"
    assert text[1].startswith("'") and len(text[2].split()) == 14  # name line, then header
    back = mesh_io.import_mesh(path)
    # written with 13 significant digits: geometry back to 1e-9 (round-off of the text)
    _same_body(shape.mesh, back, rel=1e-9)
    assert back.n_vertices == shape.mesh.n_vertices  # right half mirrored and welded on y = 0
    assert back.region_counts() == shape.mesh.region_counts()  # regions from object names


def test_lawgs_without_symmetry_flag_is_an_open_half_and_refused(shape, tmp_path):
    path = tmp_path / "half.wgs"
    half = [LawgsObject(o.name, o.points, isyml=0) for o in shape.lawgs_objects()]
    mesh_io.write_lawgs(path, half)
    # the cut at y = 0 stays open: no volume, a wrong reference area, so not a body
    msg = _error(path, mesh_io.import_lawgs)
    assert "not closed" in msg and "watertight" in msg and "at object" in msg
    objects = mesh_io.lawgs_to_mesh([LawgsObject(o.name, o.points, isyml=1) for o in half])
    assert objects.watertight_report().boundary_edges == 0  # with its mirror image it closes


def test_lawgs_transformation_and_global_symmetry(shape, tmp_path):
    # p_global = S (R p + T), R = R_z(90 deg): x -> y, y -> -x (NASA TM 85767 convention)
    path = tmp_path / "moved.wgs"
    t, scale = (1.0, 2.0, 3.0), (2.0, 2.0, 2.0)
    objs = [
        LawgsObject(
            o.name, o.points, isyml=1, rotation_deg=(0.0, 0.0, 90.0), translation=t, scale=scale
        )
        for o in shape.lawgs_objects()
    ]
    mesh_io.write_lawgs(path, objs)
    back = mesh_io.import_lawgs(path)
    assert back.is_watertight()
    assert back.volume_m3 == pytest.approx(8.0 * shape.mesh.volume_m3, rel=1e-9)  # scale^3
    v0, v1 = shape.mesh.vertices, back.vertices
    # x range of the original becomes the y range, shifted by T and scaled
    assert v1[:, 1].min() == pytest.approx(2.0 * (v0[:, 0].min() + 2.0), abs=1e-9)
    assert v1[:, 1].max() == pytest.approx(2.0 * (v0[:, 0].max() + 2.0), abs=1e-9)
    assert v1[:, 2].min() == pytest.approx(2.0 * (v0[:, 2].min() + 3.0), abs=1e-9)
    # global symmetry instead of local gives the same closed body
    path2 = tmp_path / "global.wgs"
    mesh_io.write_lawgs(
        path2, [LawgsObject(o.name, o.points, isymg=1) for o in shape.lawgs_objects()]
    )
    _same_body(shape.mesh, mesh_io.import_lawgs(path2), rel=1e-9)


def test_lawgs_generic_mesh_export_and_region_map(shape, tmp_path):
    path = tmp_path / "generic.lawgs"
    mesh_io.write_lawgs(path, mesh_io.mesh_lawgs_objects(shape.mesh))
    back = mesh_io.import_mesh(path)
    _same_body(shape.mesh, back, rel=1e-9)
    assert back.region_counts() == shape.mesh.region_counts()
    # a region map renames objects: everything called 'upper' becomes 'lower'
    remapped = mesh_io.import_lawgs(path, region_map={"upper": "lower"})
    counts = remapped.region_counts()
    assert counts["upper"] == 0
    assert (
        counts["lower"] == shape.mesh.region_counts()["lower"] + shape.mesh.region_counts()["upper"]
    )


@pytest.mark.parametrize("binary", [False, True])
def test_stl_round_trip(shape, tmp_path, binary):
    path = tmp_path / ("b.stl" if binary else "a.stl")
    mesh_io.write_stl(path, shape.mesh, binary=binary)
    if binary:
        assert path.stat().st_size == 84 + 50 * shape.mesh.n_panels  # binary STL layout
    else:  # one solid: readers that stop after the first solid still get the whole body
        text = path.read_text()
        assert text.startswith("solid ") and text.count("endsolid") == 1
    back = mesh_io.import_mesh(path)
    # float32 coordinates in binary STL: 1e-6 relative; ASCII written with 13 digits: 1e-9
    _same_body(shape.mesh, back, rel=1e-6 if binary else 1e-9)
    assert back.n_vertices == shape.mesh.n_vertices
    if binary:  # regions in the attribute words; ASCII carries none (VTK and LaWGS keep them)
        assert back.region_counts() == shape.mesh.region_counts()
    else:
        assert back.region_counts()["base"] == shape.mesh.region_counts()["base"]


def test_stl_inward_file_is_flipped_and_untagged_gets_rule_regions(shape, tmp_path):
    inward = PanelMesh(shape.mesh.vertices, shape.mesh.faces[:, ::-1], shape.mesh.region)
    assert inward.volume_m3 < 0.0
    path = tmp_path / "inward.stl"
    mesh_io.write_stl(path, inward, binary=False)
    text = path.read_text()
    for name in REGIONS:  # strip the region names: the reader must fall back on the normal rule
        text = text.replace(f"solid {name}", "solid body")
    path.write_text(text)
    back = mesh_io.import_stl(path)
    assert back.volume_m3 == pytest.approx(shape.mesh.volume_m3, rel=1e-9)
    counts = back.region_counts()
    assert counts["upper"] > 0 and counts["lower"] > 0 and counts["base"] > 0
    # the rule recovers the base exactly (normals along +x) and the nose at the front
    assert counts["base"] == shape.mesh.region_counts()["base"]
    assert np.all(back.centroids[back.mask("nose"), 0] < 0.02 * 20.0)


def test_vtk_has_region_and_extra_cell_scalars(shape, tmp_path):
    path = tmp_path / "w.vtk"
    cp = np.linspace(0.0, 1.0, shape.mesh.n_panels)
    mesh_io.write_vtk(path, shape.mesh, {"cp": cp})
    lines = path.read_text().splitlines()
    assert lines[0] == "# vtk DataFile Version 3.0"
    assert lines[3] == "DATASET POLYDATA"
    assert f"POINTS {shape.mesh.n_vertices} double" in lines
    assert f"POLYGONS {shape.mesh.n_panels} {4 * shape.mesh.n_panels}" in lines
    assert f"CELL_DATA {shape.mesh.n_panels}" in lines
    i = lines.index("SCALARS region int 1")
    regions = np.array(lines[i + 2 : i + 2 + shape.mesh.n_panels], dtype=int)
    assert np.array_equal(regions, shape.mesh.region)
    j = lines.index("SCALARS cp double 1")
    assert np.allclose(np.array(lines[j + 2 : j + 2 + shape.mesh.n_panels], float), cp)
    with pytest.raises(ValueError, match="cp"):
        mesh_io.write_vtk(path, shape.mesh, {"cp": cp[:-1]})


# --- malformed files --------------------------------------------------------------------------


def _error(path, reader=mesh_io.import_mesh) -> str:
    with pytest.raises(MeshFileError) as info:
        reader(path)
    msg = str(info.value)
    assert isinstance(info.value, ValueError)
    assert "\n" not in msg
    assert str(path) in msg
    assert "found" in msg and "expected" in msg
    return msg


@pytest.fixture()
def lawgs_lines(tmp_path):
    """A small valid LaWGS file (one open object), as lines."""
    path = tmp_path / "ok.wgs"
    # side walls of a box: 2 contours (x = 0, x = 1) of 5 points around the square section;
    # written as title, name, header, then 3 records per contour (2 + 2 + 1 points)
    ring = np.array([[0, -1, -1], [0, -1, 1], [0, 1, 1], [0, 1, -1], [0, -1, -1]], float)
    walls = np.stack([ring, ring + [1.0, 0.0, 0.0]])
    mesh_io.write_lawgs(path, [LawgsObject("walls", walls)])
    return path.read_text().splitlines()


def test_valid_fixture_reads(lawgs_lines, tmp_path):
    path = tmp_path / "walls.wgs"
    path.write_text("\n".join(lawgs_lines) + "\n")
    title, objects = mesh_io.read_lawgs(path)
    assert title == "aga-studio" and objects[0].points.shape == (2, 5, 3)


def test_missing_file_names_the_file(tmp_path):
    for name in ("nothing.wgs", "nothing.stl"):
        msg = _error(tmp_path / name)
        assert "line 0" in msg and "no such file" in msg


def test_lawgs_truncated(lawgs_lines, tmp_path):
    path = tmp_path / "trunc.wgs"
    path.write_text("\n".join(lawgs_lines[:-2]) + "\n")
    msg = _error(path)
    assert f"line {len(lawgs_lines) - 1}" in msg and "end of file" in msg


def test_lawgs_non_numeric(lawgs_lines, tmp_path):
    lines = list(lawgs_lines)
    lines[4] = lines[4].replace(lines[4].split()[1], "abc", 1)
    path = tmp_path / "nonnum.wgs"
    path.write_text("\n".join(lines) + "\n")
    msg = _error(path)
    assert "line 5" in msg and "'abc'" in msg


@pytest.mark.parametrize("delta, fragment", [(1, "end of file"), (-1, "beyond the last point")])
def test_lawgs_wrong_point_count(lawgs_lines, tmp_path, delta, fragment):
    lines = list(lawgs_lines)
    head = lines[2].split()
    head[2] = str(int(head[2]) + delta)  # NPNT
    lines[2] = " ".join(head)
    path = tmp_path / "count.wgs"
    path.write_text("\n".join(lines) + "\n")
    msg = _error(path)
    assert fragment in msg and "line " in msg


def test_lawgs_extra_points_after_object(lawgs_lines, tmp_path):
    lines = list(lawgs_lines) + ["0 0 0 1 1 1"]  # numbers where the next object's name belongs
    path = tmp_path / "extra.wgs"
    path.write_text("\n".join(lines) + "\n")
    msg = _error(path)
    assert f"line {len(lines)}" in msg and "quoted object name" in msg


def test_lawgs_bad_header(lawgs_lines, tmp_path):
    lines = list(lawgs_lines)
    lines[2] = " ".join(lines[2].split()[:13])
    path = tmp_path / "header.wgs"
    path.write_text("\n".join(lines) + "\n")
    msg = _error(path)
    assert "line 3" in msg and "14 header values" in msg


def test_stl_ascii_malformed(shape, tmp_path):
    good = tmp_path / "good.stl"
    mesh_io.write_stl(good, shape.mesh, binary=False)
    lines = good.read_text().splitlines()
    # truncated inside a facet
    trunc = tmp_path / "trunc.stl"
    trunc.write_text("\n".join(lines[:40]) + "\n")
    assert "end of file" in _error(trunc)
    # non-numeric vertex on line 4
    bad = list(lines)
    bad[3] = "   vertex 1.0 two 3.0"
    nonnum = tmp_path / "nonnum.stl"
    nonnum.write_text("\n".join(bad) + "\n")
    msg = _error(nonnum)
    assert "line 4" in msg and "non-numeric" in msg
    # a fourth vertex in a facet (wrong point count)
    extra = list(lines)
    extra.insert(6, "   vertex 0 0 0")
    quad = tmp_path / "quad.stl"
    quad.write_text("\n".join(extra) + "\n")
    msg = _error(quad)
    assert "line 7" in msg and "endloop" in msg


def test_stl_binary_truncated(shape, tmp_path):
    good = tmp_path / "good.stl"
    mesh_io.write_stl(good, shape.mesh, binary=True)
    raw = good.read_bytes()
    cut = tmp_path / "cut.stl"
    cut.write_bytes(raw[: 84 + 50 * 10 + 7])  # 10 whole triangles and part of the 11th
    msg = _error(cut)
    assert "record 11" in msg and "bytes" in msg


def test_unknown_extension(tmp_path):
    path = tmp_path / "body.obj"
    path.write_text("v 0 0 0\n")
    assert "extension" in _error(path)
