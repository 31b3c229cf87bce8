"""The Python API: numpy shapes and dtypes, attributes, class codes, reprs."""

from pathlib import Path

import numpy as np
import pytest

import gough

REGION = [(-150, 150), (-150, 150), (400, 560)]


@pytest.fixture(scope="module")
def ws():
    return gough.workspace(gough.Robot.table4(), gough.Orientation.euler(10, 5, 0), region=REGION, eps=4.0)


def test_arrays(ws):
    n = len(ws)
    assert n > 0
    assert ws.boxes.shape == (n, 6) and ws.boxes.dtype == np.float64
    assert ws.classes.shape == (n,) and ws.classes.dtype == np.uint8
    assert ws.depths.shape == (n,) and ws.depths.dtype == np.uint32
    assert not ws.boxes.flags.writeable
    with pytest.raises(ValueError):
        ws.boxes[0, 0] = 1.0
    # Every box is inside the region and not inverted.
    b = ws.boxes
    assert (b[:, 0::2] <= b[:, 1::2]).all()
    lo = np.array([r[0] for r in REGION], dtype=float)
    hi = np.array([r[1] for r in REGION], dtype=float)
    assert (b[:, 0::2] >= lo).all() and (b[:, 1::2] <= hi).all()


def test_counts_and_classes(ws):
    c = ws.counts
    assert set(c) == {"inner", "outer", "boundary", "pending"}
    kept = np.bincount(ws.classes, minlength=4)
    assert kept[gough.INNER] == c["inner"]
    assert kept[gough.BOUNDARY] == c["boundary"]
    assert kept[gough.PENDING] == c["pending"] == 0
    assert kept[gough.OUTER] == 0 and c["outer"] > 0  # outer boxes are not kept by default
    assert ws.converged
    assert gough.CLASS_NAMES == ("inner", "outer", "boundary", "pending")
    assert [gough.INNER, gough.OUTER, gough.BOUNDARY, gough.PENDING] == [0, 1, 2, 3]


def test_volume_bracket(ws):
    lo, hi = ws.volume
    b = ws.boxes
    vol = np.prod(b[:, 1::2] - b[:, 0::2], axis=1)
    assert 0 < lo < hi
    assert lo == pytest.approx(vol[ws.classes == gough.INNER].sum(), rel=1e-9)
    assert hi == pytest.approx(vol.sum(), rel=1e-9)


def test_include_outer():
    p = gough.workspace(eps=16.0, include_outer=True)
    assert np.bincount(p.classes, minlength=4)[gough.OUTER] == p.counts["outer"] > 0
    assert len(p) == sum(p.counts.values())


def test_budget_gives_pending():
    p = gough.workspace(eps=1.0, max_boxes=1000)
    assert not p.converged and p.counts["pending"] > 0
    assert (p.classes == gough.PENDING).sum() == p.counts["pending"]
    t = gough.workspace(eps=0.5, time_limit=0.2, max_boxes=None, order="dfs")
    assert not t.converged


def test_attributes(ws):
    assert ws.command == "workspace" and ws.method == "contract" and ws.order == "bfs"
    assert ws.eps == 4.0
    assert ws.region == tuple(tuple(float(v) for v in r) for r in REGION)
    assert not ws.region_is_default
    assert ws.threads >= 1 and ws.elapsed_s >= 0 and ws.processed > 0
    assert ws.robot == gough.Robot.table4()
    assert ws.orientation.label == "euler zyx (phi=10, theta=5, psi=0) deg"
    assert repr(ws).startswith("Paving(workspace contract, eps=4, inner=")


def test_defaults_are_table4_identity_default_region():
    p = gough.workspace(eps=32.0)
    assert p.robot.name == "table4"
    assert p.orientation.label == "identity"
    assert p.region_is_default and p.region == gough.default_region()


def test_singularity_classes():
    p = gough.singularity(orientation=gough.Orientation.euler(30, -40, 30), eps=8.0)
    assert p.command == "singularity" and p.method == "bernstein"
    assert p.counts["boundary"] > 0  # det J = 0 crosses the default region there


def test_region_forms():
    a = gough.workspace(eps=16.0, region=REGION)
    b = gough.workspace(eps=16.0, region=np.array(REGION, dtype=float))
    c = gough.workspace(eps=16.0, region="-150:150,-150:150,400:560")
    d = gough.workspace(eps=16.0, region=(-150, 150, -150, 150, 400, 560))
    for p in (b, c, d):
        np.testing.assert_array_equal(a.boxes, p.boxes)


def test_robot():
    r = gough.Robot.table4()
    assert r.name == "table4"
    assert len(r.legs) == 6
    assert set(r.legs[0]) == {"base", "platform", "stroke"}
    assert r.legs[0]["stroke"] == (454.5, 504.5)
    assert r.max_ball_bound == 25.0
    assert repr(r) == "Robot(name='table4', legs=6)"


def test_orientation():
    q = gough.Orientation.identity()
    assert q.label == "identity"
    np.testing.assert_array_equal(q.rotation, np.eye(3))
    assert q.enclosure.shape == (3, 3, 2)
    e = gough.Orientation.euler(10, 5, 0)
    assert (e.enclosure[..., 0] <= e.rotation).all() and (e.rotation <= e.enclosure[..., 1]).all()
    m = gough.Orientation.matrix(np.eye(3))
    assert m.label == "matrix [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]"
    qq = gough.Orientation.quaternion(1, 0, 0, 0)
    np.testing.assert_allclose(qq.rotation, np.eye(3))
    assert repr(e) == "Orientation('euler zyx (phi=10, theta=5, psi=0) deg')"


def test_msfs_attributes():
    s = gough.msfs(gough.Robot.table4(), gough.Orientation.identity())
    assert s.method == "certified" and s.feasible and s.converged
    assert len(s.center) == 3
    assert len(s.active) == len(s.touching_points) == 6
    assert s.tol == 1e-6 and s.eps is None
    assert s.radius_upper_bound == s.radius[1]
    assert s.singular_relevant is False
    assert s.region_is_default and not s.ball_in_region
    assert repr(s).startswith("MsfsResult(method='certified', center=(")
    assert s.to_dict()["command"] == "msfs"


def test_msfs_infeasible_region():
    s = gough.msfs(region=[(2000, 2100), (0, 10), (0, 10)])
    assert not s.feasible and s.center is None and s.radius is None
    assert s.converged
    p = gough.msfs(region=[(2000, 2100), (0, 10), (0, 10)], method="paper", eps=8.0)
    assert not p.feasible and p.radius is None


def test_gil_released_during_paving():
    import threading
    import time

    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    t = threading.Thread(target=tick)
    t.start()
    try:
        gough.workspace(eps=0.5, time_limit=1.0, max_boxes=None, order="dfs")
    finally:
        stop.set()
        t.join()
    assert len(ticks) > 20  # the other thread ran while the paving did


def test_det_identically_zero():
    q = gough.Orientation.matrix([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    p = gough.singularity(orientation=q, eps=2.0)
    assert len(p) == 1 and p.classes[0] == gough.BOUNDARY
    assert "det J vanishes identically" in p.note
    assert gough.workspace(orientation=q, eps=16.0).note is None
    s = gough.msfs(orientation=q)
    assert not s.feasible and "det J vanishes identically" in s.reason
    assert gough.msfs().reason is None


def test_region_default_names_the_default_used():
    assert gough.workspace(eps=32.0).region_default == "upper component"
    assert gough.workspace(region=REGION, eps=32.0).region_default is None
    # Three legs hang from a frame above the floor joints: the upper component is empty.
    robot = gough.Robot.from_file(Path(__file__).parents[2] / "robots" / "floor-and-frame.toml")
    p = gough.workspace(robot, eps=20.0)
    assert p.region_is_default and p.region_default == "whole workspace"
    assert p.region == gough.default_region(robot)
    assert p.counts["inner"] > 0


def test_split_levels():
    """Every split level gives a valid paving: the default (2) and 1 differ in their boxes,
    their volume brackets overlap, and levels outside 1 to 4 are refused."""
    robot, o = gough.Robot.table4(), gough.Orientation.euler(10, 5, 0)
    one = gough.workspace(robot, o, region=REGION, eps=4.0, split_levels=1)
    two = gough.workspace(robot, o, region=REGION, eps=4.0)
    assert two.depths.max() >= one.depths.max()
    assert len(one) != len(two)
    (a, b), (c, d) = one.volume, two.volume
    assert max(a, c) <= min(b, d)
    s = gough.singularity(robot, o, region=REGION, eps=8.0, split_levels=3)
    assert s.converged
    for bad in (0, 5):
        with pytest.raises(ValueError, match="split_levels"):
            gough.workspace(split_levels=bad)
