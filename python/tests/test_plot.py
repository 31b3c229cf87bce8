"""plot_slice draws with matplotlib (skipped when matplotlib is not installed)."""

import pytest

import gough


def test_plot_slice(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    ws = gough.workspace(gough.Robot.table4(), gough.Orientation.euler(10, 5, 0), eps=8.0)
    ax = ws.plot_slice(z=520)
    assert len(ax.collections) >= 2  # inner and boundary boxes
    out = tmp_path / "slice.png"
    ax.figure.savefig(out)
    assert out.stat().st_size > 1000
    ax2 = gough.plot_slice(ws, 520, classes=["boundary"])
    assert len(ax2.collections) == 1
    with pytest.raises(ValueError, match="unknown class names"):
        ws.plot_slice(520, classes=["middle"])
