"""Bad input raises ValueError with the CLI's messages; nothing panics."""

import pytest

import gough

BAD_TOML = 'name = "x"\n[[legs]]\nbase = [0, 0]\n'
FIVE_LEGS = "name = 'five'\n" + "".join(
    f"[[legs]]\nbase = [{i}, 0, 0]\nplatform = [0, {i}, 0]\nstroke = [1, 2]\n" for i in range(5)
)
BAD_STROKE = "name = 'bad'\n" + "".join(
    f"[[legs]]\nbase = [{i}, 0, 0]\nplatform = [0, {i}, 0]\nstroke = [3, 2]\n" for i in range(6)
)


def test_bad_eps(cli_error):
    with pytest.raises(ValueError, match="^eps must be a positive number of mm, got -1$"):
        gough.workspace(eps=-1)
    assert "--eps must be a positive number of mm, got -1" in cli_error("workspace", "--eps", "-1")
    with pytest.raises(ValueError, match="eps must be a positive number of mm, got 0"):
        gough.singularity(eps=0)
    with pytest.raises(ValueError, match="eps must be a positive number of mm, got NaN"):
        gough.workspace(eps=float("nan"))
    with pytest.raises(ValueError, match="eps must be a positive number of mm, got -2"):
        gough.msfs(method="paper", eps=-2)


def test_bad_tol(cli_error):
    with pytest.raises(ValueError, match="tol must be a positive number of mm, got 0") as e:
        gough.msfs(tol=0)
    assert str(e.value) in cli_error("msfs", "--tol", "0")


@pytest.mark.parametrize(
    "region,cli_region,message",
    [
        ([(5, 1), (0, 1), (0, 1)], "5:1,0:1,0:1", "region edge x is inverted or empty: 5 : 1"),
        ([(0, 1), (0, 1), (2, 2)], "0:1,0:1,2:2", "region edge z is inverted or empty: 2 : 2"),
        ([(0, float("inf")), (0, 1), (0, 1)], "0:inf,0:1,0:1", "region values must be finite"),
        ("0:1,0:1", "0:1,0:1", 'region must look like x0:x1,y0:y1,z0:z1, got "0:1,0:1"'),
    ],
)
def test_bad_region(cli_error, region, cli_region, message):
    with pytest.raises(ValueError) as e:
        gough.workspace(region=region)
    assert str(e.value) == message
    assert message in cli_error("workspace", "--region", cli_region)
    with pytest.raises(ValueError, match="region"):
        gough.msfs(region=region)


def test_bad_region_shape():
    for region in ([(0, 1), (0, 1)], [[0, 1, 2]] * 3, "nonsense", [("a", "b")] * 3):
        with pytest.raises(ValueError, match="region"):
            gough.workspace(region=region)


def test_empty_default_region():
    far = "name = 'far'\n" + "".join(
        f"[[legs]]\nbase = [{1000 * (i % 2)}, {100 * i}, 0]\nplatform = [0, {i}, 0]\nstroke = [1, 2]\n"
        for i in range(6)
    )
    robot = gough.Robot.from_toml(far)
    with pytest.raises(ValueError, match="the upper workspace component is empty"):
        gough.workspace(robot)


@pytest.mark.parametrize(
    "text,message",
    [
        (BAD_TOML, "robot file is not valid TOML for the schema"),
        (FIVE_LEGS, r"a robot needs exactly six \[\[legs\]\], found 5"),
        (BAD_STROKE, r"leg 1: stroke \[3, 2\] must satisfy 0 <= rho_min < rho_max"),
        ("name = 1", "robot file is not valid TOML"),
    ],
)
def test_bad_robot_toml(cli_error, tmp_path, text, message):
    with pytest.raises(ValueError, match=message) as e:
        gough.Robot.from_toml(text)
    f = tmp_path / "robot.toml"
    f.write_text(text)
    with pytest.raises(ValueError) as e2:
        gough.Robot.from_file(f)
    assert str(e2.value) == str(e.value)
    assert str(e.value) in cli_error("workspace", "--robot", str(f))


def test_missing_robot_file(cli_error, tmp_path):
    f = tmp_path / "missing.toml"
    with pytest.raises(ValueError, match="cannot read robot file .*missing.toml: No such file") as e:
        gough.Robot.from_file(f)
    assert str(e.value) in cli_error("workspace", "--robot", str(f))


def test_bad_orientation(cli_error):
    with pytest.raises(ValueError, match=r"rotation matrix is not orthonormal \(max \|QᵀQ − I\| = ") as e:
        gough.Orientation.matrix([[1, 0, 0], [0, 1, 0], [0, 0, 2]])
    assert str(e.value) in cli_error("workspace", "--rotation-matrix", "1,0,0,0,1,0,0,0,2")
    with pytest.raises(ValueError, match="rotation matrix has determinant -1, not \\+1"):
        gough.Orientation.matrix([[1, 0, 0], [0, 1, 0], [0, 0, -1]])
    with pytest.raises(ValueError, match="rotation matrix must be 3x3, got shape \\[2, 2\\]"):
        gough.Orientation.matrix([[1, 0], [0, 1]])
    with pytest.raises(ValueError, match="rotation matrix must be an array of numbers"):
        gough.Orientation.matrix("eye")
    with pytest.raises(ValueError, match="quaternion has zero norm") as e:
        gough.Orientation.quaternion(0, 0, 0, 0)
    assert str(e.value) in cli_error("workspace", "--quaternion", "0,0,0,0")
    with pytest.raises(ValueError, match="orientation values must be finite"):
        gough.Orientation.euler(float("nan"), 0, 0)
    with pytest.raises(ValueError, match='unknown Euler convention "xyz"') as e:
        gough.Orientation.euler(1, 2, 3, convention="xyz")
    assert str(e.value) in cli_error("workspace", "--euler", "1,2,3", "--euler-convention", "xyz")


def test_bad_options():
    with pytest.raises(ValueError, match=r'unknown workspace method "fast" \(contract \| plain\)'):
        gough.workspace(method="fast")
    with pytest.raises(ValueError, match="unknown singularity method"):
        gough.singularity(method="contract")
    with pytest.raises(ValueError, match='unknown order "random"'):
        gough.workspace(order="random")
    with pytest.raises(ValueError, match="max_boxes must be a non-negative integer, got -5"):
        gough.workspace(max_boxes=-5)
    with pytest.raises(ValueError, match="threads must be a non-negative integer"):
        gough.workspace(threads=-1)
    with pytest.raises(ValueError, match="time_limit must be a positive number of seconds"):
        gough.workspace(time_limit=0)
    with pytest.raises(ValueError, match='unknown msfs method "exact"'):
        gough.msfs(method="exact")
    with pytest.raises(ValueError, match='unknown det_method "fast"'):
        gough.msfs(method="paper", det_method="fast")
    with pytest.raises(ValueError, match="guess"):
        gough.msfs(method="paper", guess=[(1, 0), (0, 1), (0, 1)])
    with pytest.raises(ValueError, match="too small"):
        gough.workspace(eps=1e-300)
    with pytest.raises(TypeError):
        gough.workspace(robot="table4")
