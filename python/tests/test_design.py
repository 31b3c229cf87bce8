"""Optimum design from Python: the same bracket and member as ``gough design optimize``, the
optimum's robot re-certified, the map's points, and bad input refused."""

import pytest

import gough
from conftest import ROOT

TWO = str(ROOT / "designs" / "semi-regular-2.toml")


def test_optimize_matches_the_cli_and_its_robot_holds_the_bracket(cli):
    r = gough.design_optimize(TWO, tol=1e-2)
    doc, _ = cli("design", "optimize", TWO, "--tol", "1e-2")
    assert r["objective"] == doc["objective"]
    assert r["design"] == doc["design"]
    assert r["nominal"] == doc["nominal"] and r["evaluated"] == doc["evaluated"]
    assert r["converged"] is True and doc["converged"] is True
    lo, hi = r["objective"]["lo"], r["objective"]["hi"]
    assert 0 < lo <= hi and hi - lo <= 1e-2 * hi
    # The optimum robot's own certified MSFS (over the design's tilt set and region) is at
    # least lo: lo is a certified lower bound of that member's ball.
    robot = r["robot"]
    assert isinstance(robot, gough.Robot)
    s = gough.msfs(
        robot,
        orientation_set=gough.OrientationSet.tilt_torsion(10, (0, 0)),
        region=[(-250, 250), (-250, 250), (300, 700)],
        tol=1e-4,
    )
    assert s.radius[1] >= lo - 1e-9
    # Every member certified lies under hi.
    assert all(e["objective"]["lo"] <= hi for e in r["evaluated"])
    assert r["nominal"]["objective"]["lo"] < lo


def test_a_budget_leaves_a_valid_unconverged_bracket():
    r = gough.design_optimize(TWO, tol=1e-6, max_boxes=40)
    assert r["converged"] is False and "budget" in r["stop"]
    assert r["objective"]["lo"] <= r["objective"]["hi"]


def test_map_points_follow_the_grid():
    m = gough.design_map(TWO, ["base_radius"], [3], tol=1e-2)
    assert m["vary"] == ["base_radius"]
    assert m["axes"] == [[120.0, 140.0, 160.0]]
    assert [p["values"] for p in m["points"]] == [[120.0], [140.0], [160.0]]
    assert all(p["lo"] <= p["hi"] for p in m["points"])
    best = m["points"][m["best"]]
    assert best["lo"] == max(p["lo"] for p in m["points"])
    assert set(m["others"]) >= {"platform_radius", "base_half_angle"}


def test_bad_design_input_is_refused(tmp_path):
    with pytest.raises(ValueError):
        gough.design_optimize(str(tmp_path / "missing.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text(open(TWO).read().replace('family = "semi-regular"', 'family = "hexagonal"'))
    with pytest.raises(ValueError, match="family"):
        gough.design_optimize(str(bad))
    with pytest.raises(ValueError):
        gough.design_map(TWO, ["no_such_parameter"], [3])
