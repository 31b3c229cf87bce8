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
