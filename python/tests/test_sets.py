"""Orientation sets from Python: the same documents as the CLI, degenerate sets, errors."""

import re

import numpy as np
import pytest

import gough

REGION = [(-100, 100), (-100, 100), (480, 560)]
REGION_CLI = "-100:100,-100:100,480:560"
SET = gough.OrientationSet.euler_range((-3, 3), (-3, 3), (-3, 3))


def strip_elapsed(text):
    return re.sub(r'"elapsed_s": ?[0-9.eE+-]+', '"elapsed_s":0', text)


@pytest.mark.parametrize("mode", ["total", "inclusive"])
def test_set_workspace_equals_cli(cli, mode):
    p = gough.workspace(orientation_set=SET, mode=mode, region=REGION, eps=8.0)
    doc, text = cli(
        "workspace", "--euler-range", "-3:3,-3:3,-3:3", "--mode", mode,
        "--region", REGION_CLI, "--eps", "8",
    )
    assert strip_elapsed(p.to_json()) == strip_elapsed(text)
    assert doc["orientation_set"] == SET.to_dict()
    assert p.mode == mode and p.orientation_set == SET


def test_tilt_torsion_singularity_equals_cli(cli):
    s = gough.OrientationSet.tilt_torsion(4.0, (10.0, 20.0))
    p = gough.singularity(orientation_set=s, region=REGION, eps=16.0)
    _, text = cli(
        "singularity", "--tilt-max", "4", "--torsion", "10:20",
        "--region", REGION_CLI, "--eps", "16",
    )
    assert strip_elapsed(p.to_json()) == strip_elapsed(text)
    assert s.kind == "tilt-torsion" and p.mode is None


def test_degenerate_set_is_the_single_orientation():
    one = gough.workspace(orientation=gough.Orientation.euler(2, -1, 3), region=REGION, eps=8.0)
    s = gough.OrientationSet.euler_range((2, 2), (-1, -1), (3, 3))
    assert s.is_degenerate
    deg = gough.workspace(orientation_set=s, region=REGION, eps=8.0)
    assert np.array_equal(one.boxes, deg.boxes)
    assert np.array_equal(one.classes, deg.classes)


def test_total_inside_inclusive():
    t = gough.workspace(orientation_set=SET, region=REGION, eps=8.0)
    i = gough.workspace(orientation_set=SET, mode="inclusive", region=REGION, eps=8.0)
    assert t.volume[0] <= i.volume[1]
    assert t.volume[1] >= t.volume[0] > 0


def test_msfs_over_a_set_is_below_the_identity_bracket():
    one = gough.msfs()
    s = gough.msfs(orientation_set=gough.OrientationSet.euler_range((-1, 1), (-1, 1), (-1, 1)))
    assert s.feasible
    assert s.radius[0] <= one.radius[1]
    assert s.to_dict()["orientation_set"]["kind"] == "euler-range"


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: gough.OrientationSet.euler_range((5, -5), (0, 0), (0, 0)), "inverted"),
        (lambda: gough.OrientationSet.euler_range((0, 0), (0, float("nan")), (0, 0)), "finite"),
        (lambda: gough.OrientationSet.euler_range((0, 0), (0, 0), (-180, 181)), "360"),
        (lambda: gough.OrientationSet.tilt_torsion(-1.0), "tilt"),
        (lambda: gough.workspace(mode="total", eps=16.0), "orientation_set"),
        (lambda: gough.workspace(orientation_set=SET, mode="some", eps=16.0), "total | inclusive"),
        (
            lambda: gough.workspace(
                orientation=gough.Orientation.identity(), orientation_set=SET, eps=16.0
            ),
            "not both",
        ),
    ],
)
def test_bad_sets_raise_value_error(call, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        call()


def without_elapsed(doc):
    return {k: v for k, v in doc.items() if k != "elapsed_s"}


@pytest.mark.parametrize(
    "kwargs, args",
    [
        (dict(), []),
        (dict(shape="cone", torsion=(-10.0, 10.0)), ["--shape", "cone", "--torsion=-10:10"]),
        (dict(psi=15.0), ["--psi", "15"]),
    ],
)
def test_orientation_workspace_equals_cli(cli_path, tmp_path, kwargs, args):
    import json
    import subprocess

    py = gough.orientation_workspace((30.0, -20.0, 530.0), **kwargs)
    out = tmp_path / "o.json"
    subprocess.run(
        [str(cli_path), "orientation", "--at=30,-20,530", *args, "-q", "-o", str(out)],
        check=True,
        capture_output=True,
    )
    assert without_elapsed(py) == without_elapsed(json.loads(out.read_text()))
    assert py["alpha"]["hi"] - py["alpha"]["lo"] <= 1e-6


def test_orientation_workspace_bad_input():
    with pytest.raises(ValueError, match=re.escape("(box | cone)")):
        gough.orientation_workspace((0, 0, 520), shape="ball")
    with pytest.raises(ValueError, match="psi"):
        gough.orientation_workspace((0, 0, 520), shape="cone", psi=3.0)
    with pytest.raises(ValueError, match="finite"):
        gough.orientation_workspace((float("inf"), 0, 520))
