"""`gough export` files read by an independent reader (meshio), checked against the JSON paving."""

import json
import re
import subprocess
import xml.etree.ElementTree as ET
import zlib

import numpy as np
import pytest

meshio = pytest.importorskip("meshio")

CLASS_CODE = {"inner": 0, "outer": 1, "boundary": 2, "pending": 3}


def run(cli_path, *args):
    p = subprocess.run(
        [str(cli_path), *args, "--quiet"], check=True, capture_output=True, text=True
    )
    return p.stdout


def cell_bounds(points, cells):
    """(x0, x1, y0, y1, z0, z1) of each hexahedron, from its 8 points."""
    pts = points[cells]  # (n, 8, 3)
    lo, hi = pts.min(axis=1), pts.max(axis=1)
    return [tuple(v) for v in np.stack([lo, hi], axis=2).reshape(len(cells), 6)]


@pytest.fixture(scope="module")
def exported(cli_path, tmp_path_factory):
    d = tmp_path_factory.mktemp("export")
    ws = tmp_path_factory.mktemp("json") / "ws.json"
    run(cli_path, "workspace", "--eps", "16", "-o", str(ws))
    # The whole singular cover: at identity it lies outside the clip box of the workspace.
    out = run(cli_path, "export", "--eps", "16", "--no-clip", "--out-dir", str(d))
    return d, json.loads(ws.read_text()), out


def test_vtu_matches_the_json_paving(exported):
    d, ws, out = exported
    m = meshio.read(d / "workspace.vtu")
    assert [c.type for c in m.cells] == ["hexahedron"]
    cells = m.cells[0].data
    want = [b for b in ws["boxes"] if b["class"] in ("boundary", "pending")]
    assert len(cells) == len(want) == ws["counts"]["boundary"] + ws["counts"]["pending"]
    assert f"workspace.vtu ({len(want)} boxes)" in out
    cls = m.cell_data["class"][0]
    assert sorted(cls.tolist()) == sorted(CLASS_CODE[b["class"]] for b in want)
    assert m.cell_data["depth"][0].tolist() != []
    # Every cell is a JSON box, bit for bit (Float64 points), and with its class.
    got = dict(zip(cell_bounds(m.points, cells), cls.tolist()))
    json_boxes = {tuple(b["box"]): CLASS_CODE[b["class"]] for b in want}
    assert got == json_boxes
    # Field data: the robot's name and eps, as UTF-8 bytes and a number.
    assert bytes(m.field_data["robot"].astype(np.uint8)).decode() == ws["robot"]["name"]
    assert bytes(m.field_data["orientation"].astype(np.uint8)).decode() == "identity"
    assert float(m.field_data["eps"][0]) == ws["eps"]
    assert bytes(m.field_data["method"].astype(np.uint8)).decode() == ws["method"]


def test_singular_vtu_has_boundary_cells(exported):
    d, _, out = exported
    m = meshio.read(d / "singularity.vtu")
    n = int(re.search(r"singularity\.vtu \((\d+) boxes\)", out).group(1))
    assert len(m.cells[0].data) == n > 0
    assert set(m.cell_data["class"][0].tolist()) == {CLASS_CODE["boundary"]}


def read_vtp(path):
    """A tiny independent reader of the .vtp written by gough (meshio has no .vtp reader):
    raw appended data, UInt64 headers, zlib blocks."""
    raw = path.read_bytes()
    i = raw.index(b'<AppendedData encoding="raw">')
    head = raw[:i].decode() + "</VTKFile>"
    blob = raw[i:].split(b"_", 1)[1]
    root = ET.fromstring(head)
    assert root.get("compressor") == "vtkZLibDataCompressor"
    types = {"Float64": np.float64, "Int64": np.int64}

    def array(name):
        a = next(e for e in root.iter("DataArray") if e.get("Name") == name)
        off = int(a.get("offset"))
        nb = int(np.frombuffer(blob[off : off + 8], np.uint64)[0])
        sizes = np.frombuffer(blob[off + 24 : off + 24 + 8 * nb], np.uint64)
        pos, data = off + 24 + 8 * nb, b""
        for s in sizes:
            data += zlib.decompress(blob[pos : pos + int(s)])
            pos += int(s)
        return np.frombuffer(data, types[a.get("type")])

    return root, array("Points").reshape(-1, 3), array("connectivity"), array("offsets")


def test_ball_vtp_and_pvd(exported, cli_path, tmp_path):
    d, _, _ = exported
    msfs = tmp_path / "msfs.json"
    run(cli_path, "msfs", "-o", str(msfs))
    m = json.loads(msfs.read_text())
    c, r = np.array(m["center"]), m["radius"]["lo"]
    root, pts, conn, offs = read_vtp(d / "msfs-ball.vtp")
    assert root.find("PolyData/Piece").get("NumberOfPolys") == str(len(offs))
    assert np.all(np.diff(np.concatenate([[0], offs])) == 3), "triangles"
    assert np.allclose(np.linalg.norm(pts - c, axis=1), r, rtol=1e-9)
    assert conn.max() < len(pts)
    _, tp, _, voffs = read_vtp(d / "msfs-points.vtp")
    assert len(tp) == len(voffs) == len(m["touching_points"])
    pvd = ET.parse(d / "gough.pvd").getroot()
    files = [e.get("file") for e in pvd.iter("DataSet")]
    assert files == ["workspace.vtu", "singularity.vtu", "msfs-ball.vtp", "msfs-points.vtp"]
    assert all((d / f).exists() for f in files)


def test_legacy_vtk_and_ply_are_read_by_meshio(cli_path, tmp_path):
    run(cli_path, "export", "--eps", "16", "--format", "vtk-legacy", "--out-dir", str(tmp_path))
    ws = meshio.read(tmp_path / "workspace.vtk")
    assert ws.cells[0].type == "hexahedron"
    ball = meshio.read(tmp_path / "msfs-ball.vtk")
    assert [c.type for c in ball.cells] == ["triangle"]
    pts = meshio.read(tmp_path / "msfs-points.vtk")
    assert [c.type for c in pts.cells] == ["vertex"]
    p = tmp_path / "ply"
    run(cli_path, "export", "--eps", "16", "--format", "ply", "--out-dir", str(p))
    ply = meshio.read(p / "workspace.ply")
    assert [c.type for c in ply.cells] == ["quad"]
    n = len(ws.cells[0].data)
    assert len(ply.cells[0].data) == 6 * n
    # Per-face colour of the boundary class, and the class code, as face properties.
    assert set(ply.cell_data["class"][0].tolist()) == {2}
    assert {ply.cell_data[k][0][0] for k in ("red", "green", "blue")} <= set(range(256))
    assert meshio.read(p / "msfs-ball.ply").cells[0].type == "triangle"
