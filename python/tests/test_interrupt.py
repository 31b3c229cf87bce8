"""Ctrl-C (SIGINT) interrupts a long paving with KeyboardInterrupt."""

import os
import signal
import threading
import time

import pytest

import gough


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="needs SIGINT")
def test_sigint_interrupts_paving():
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.5, interrupt)
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            # Far more than a few seconds of work without the interrupt.
            gough.workspace(eps=0.05, order="dfs", max_boxes=None)
    finally:
        timer.cancel()
    assert sent, "the paving ended before the signal"
    # Generous guard: the run stops at the next chunk of boxes, well within this.
    assert time.monotonic() - sent[0] < 30
    assert time.monotonic() - start < 60
    # Still usable afterwards.
    p = gough.workspace(eps=16.0)
    assert p.converged


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="needs SIGINT")
def test_sigint_interrupts_certified_msfs():
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    robot = gough.Robot.from_file(os.path.join(os.path.dirname(__file__), "..", "..", "robots", "generic.toml"))
    timer = threading.Timer(1.0, interrupt)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            # tol 1e-12 needs far more than a minute of search.
            gough.msfs(robot, tol=1e-12, max_boxes=10**9)
    finally:
        timer.cancel()
    assert sent, "the search ended before the signal"
    assert time.monotonic() - sent[0] < 30


def test_msfs_time_limit_gives_the_bracket_so_far():
    robot = gough.Robot.from_file(os.path.join(os.path.dirname(__file__), "..", "..", "robots", "generic.toml"))
    s = gough.msfs(robot, tol=1e-12, max_boxes=10**9, time_limit=0.5)
    assert not s.converged
    lo, hi = s.radius
    # Independent reference (data/reference/msfs.json, case f): r* = 51.10257153.
    assert lo <= 51.10257153 <= hi <= 61.71
