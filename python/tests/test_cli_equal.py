"""The Python results equal the CLI's JSON documents on the same inputs."""

import json
import re

import numpy as np
import pytest

import gough
from conftest import ROOT


def without_elapsed(doc):
    return {k: v for k, v in doc.items() if k != "elapsed_s"}


def assert_same_document(py_doc, cli_doc):
    assert set(py_doc) == set(cli_doc)
    assert without_elapsed(py_doc) == without_elapsed(cli_doc)


def strip_elapsed(text):
    return re.sub(r'"elapsed_s": ?[0-9.eE+-]+', '"elapsed_s":0', text)


PAVINGS = [
    (
        "workspace",
        dict(
            orientation=gough.Orientation.euler(10, 5, 0),
            region=[(-150, 150), (-150, 150), (400, 560)],
            eps=2.0,
        ),
        ["--euler", "10,5,0", "--region", "-150:150,-150:150,400:560", "--eps", "2"],
    ),
    (
        "workspace",
        dict(eps=16.0, method="plain", order="dfs", include_outer=True),
        ["--eps", "16", "--method", "plain", "--order", "dfs", "--include-outer"],
    ),
    (
        "workspace",
        dict(
            orientation=gough.Orientation.quaternion(0.9, 0.1, -0.2, 0.3),
            eps=4.0,
            max_boxes=20000,
        ),
        ["--quaternion", "0.9,0.1,-0.2,0.3", "--eps", "4", "--max-boxes", "20000"],
    ),
    (
        "singularity",
        dict(orientation=gough.Orientation.euler(30, -40, 30), eps=8.0),
        ["--euler", "30,-40,30", "--eps", "8"],
    ),
    (
        "singularity",
        dict(
            orientation=gough.Orientation.euler(30, -40, 30),
            region="0:300,-200:100,300:500",
            eps=4.0,
            method="centered",
            threads=1,
        ),
        [
            "--euler", "30,-40,30", "--region", "0:300,-200:100,300:500", "--eps", "4",
            "--method", "centered", "--threads", "1",
        ],
    ),
]


TORSION_90 = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]  # det J vanishes identically (Table IV)
PAVINGS.append(
    (
        "singularity",
        dict(orientation=gough.Orientation.matrix(TORSION_90), eps=4.0),
        ["--rotation-matrix", "0,-1,0,1,0,0,0,0,1", "--eps", "4"],
    )
)


@pytest.mark.parametrize("command,kwargs,args", PAVINGS)
def test_paving_equals_cli(cli, command, kwargs, args):
    cli_doc, cli_text = cli(command, *args)
    fn = getattr(gough, command)
    ws = fn(gough.Robot.table4(), **kwargs)
    text = ws.to_json()
    py_doc = json.loads(text)
    assert_same_document(py_doc, cli_doc)
    # Same text, not only the same values.
    assert strip_elapsed(text) == strip_elapsed(cli_text)
    # The numpy arrays are the same boxes, number for number.
    boxes = cli_doc["boxes"]
    assert ws.boxes.shape == (len(boxes), 6)
    np.testing.assert_array_equal(ws.boxes, np.array([b["box"] for b in boxes]).reshape(-1, 6))
    names = [gough.CLASS_NAMES[c] for c in ws.classes]
    assert names == [b["class"] for b in boxes]
    assert ws.depths.tolist() == [b["depth"] for b in boxes]
    assert ws.counts == cli_doc["counts"]
    assert ws.volume == (cli_doc["volume"]["inner"], cli_doc["volume"]["inner_plus_boundary"])
    assert ws.converged == cli_doc["converged"]
    assert ws.threads == cli_doc["threads"]
    assert ws.processed == cli_doc["processed"]
    assert ws.note == cli_doc.get("note")
    assert ws.to_dict() == py_doc


def test_rotation_matrix_equals_cli(cli):
    m = gough.Orientation.euler(0, 0, 90).rotation.round(12)
    m[np.abs(m) < 1e-12] = 0.0
    flat = ",".join(repr(float(v)) for v in m.ravel())
    cli_doc, _ = cli("workspace", "--rotation-matrix", flat, "--eps", "16")
    ws = gough.workspace(gough.Robot.table4(), gough.Orientation.matrix(m), eps=16)
    assert_same_document(ws.to_dict(), cli_doc)
    # A nested list gives the same orientation as the numpy array.
    q = gough.Orientation.matrix(m.tolist())
    assert q.label == cli_doc["orientation"]["label"]


def test_robot_file_equals_cli(cli):
    path = ROOT / "robots" / "generic.toml"
    robot = gough.Robot.from_file(path)
    cli_doc, _ = cli("workspace", "--robot", str(path), "--eps", "16")
    assert_same_document(gough.workspace(robot, None, eps=16).to_dict(), cli_doc)
    assert json.loads(robot.to_json()) == cli_doc["robot"]
    assert gough.Robot.from_toml(path.read_text()) == robot


MSFS = [
    (dict(), []),
    (dict(orientation=gough.Orientation.euler(30, -40, 30), tol=1e-4), ["--euler", "30,-40,30", "--tol", "1e-4"]),
    (
        dict(region=[(-100, 100), (-100, 100), (500, 540)], ball_in_region=True),
        ["--region", "-100:100,-100:100,500:540", "--ball-in-region"],
    ),
    (
        dict(region=[(-300, 300), (-300, 300), (510, 530)], method="paper", eps=8.0),
        ["--region", "-300:300,-300:300,510:530", "--method", "paper", "--eps", "8"],
    ),
    (
        dict(
            region=[(-300, 300), (-300, 300), (510, 530)],
            method="paper",
            eps=8.0,
            guess=[(-10, 10), (-10, 10), (515, 525)],
        ),
        [
            "--region", "-300:300,-300:300,510:530", "--method", "paper", "--eps", "8",
            "--guess", "-10:10,-10:10,515:525",
        ],
    ),
]


MSFS += [
    (dict(orientation=gough.Orientation.matrix(TORSION_90)), ["--rotation-matrix", "0,-1,0,1,0,0,0,0,1"]),
    (dict(region=[(2000, 2100), (0, 10), (0, 10)]), ["--region", "2000:2100,0:10,0:10"]),
]


@pytest.mark.parametrize("kwargs,args", MSFS)
def test_msfs_equals_cli(cli, kwargs, args):
    cli_doc, cli_text = cli("msfs", *args)
    s = gough.msfs(gough.Robot.table4(), kwargs.pop("orientation", None), **kwargs)
    text = s.to_json()
    py_doc = json.loads(text)
    assert_same_document(py_doc, cli_doc)
    assert strip_elapsed(text) == strip_elapsed(cli_text)
    assert s.method == cli_doc["method"]
    assert s.feasible == cli_doc["feasible"]
    assert s.reason == cli_doc.get("reason")
    if not s.feasible:
        assert s.center is None and s.radius is None and cli_doc["center"] is None
        return
    assert s.center == tuple(cli_doc["center"])
    r = cli_doc["radius"]
    assert s.radius == (r["lo"], r["hi"])
    if s.method == "certified":
        assert s.active == cli_doc["active"]
        assert s.touching_points == [tuple(p) for p in cli_doc["touching_points"]]
        assert s.converged == cli_doc["converged"]
    else:
        assert s.active == [] and s.touching_points == []
        assert s.converged


def test_default_region_is_the_cli_one(cli):
    cli_doc, _ = cli("workspace", "--eps", "32")
    assert gough.default_region() == tuple(tuple(e) for e in cli_doc["region"])
