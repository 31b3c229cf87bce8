"""The README's Table IV MSFS and the paper's case."""

import gough


def test_table4_msfs():
    s = gough.msfs(gough.Robot.table4(), gough.Orientation.identity(), tol=1e-6)
    lo, hi = s.radius
    # README: r ≈ 24.99985, [24.99985262, 24.99985360]; the bound (rho_max - rho_min)/2 = 25.
    assert round(lo, 5) == round(hi, 5) == 24.99985
    assert 24.9998 <= lo and hi <= 25.0
    assert hi - lo <= 1e-6
    assert s.converged
    assert sorted(s.active) == sorted(
        [f"leg {i} at rho_min" for i in (1, 6)] + [f"leg {i} at rho_max" for i in (2, 3, 4, 5)]
    )


def test_paper_case_region():
    (x, y, _) = gough.default_region()
    region = [x, y, (510, 530)]
    cert = gough.msfs(region=region)
    lo, hi = cert.radius
    # README (Examples): r in [20.1979538, 20.1979546] at (0, -0.003, 530), four legs at rho_min.
    assert 20.197953 <= lo <= hi <= 20.197955
    assert abs(cert.center[2] - 530.0) < 1e-6
    assert sorted(a for a in cert.active if a.endswith("rho_min")) == cert.active and len(cert.active) == 4
    paper = gough.msfs(region=region, method="paper", eps=8.0)
    assert paper.feasible and paper.radius[1] is None
    # The paper's greedy radius cannot exceed the certified upper bound.
    assert paper.radius[0] <= hi
