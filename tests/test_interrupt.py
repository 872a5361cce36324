"""A signal during a time loop is recorded, not raised mid-step; the error it ends in travels between processes."""

import pickle
import signal

import pytest

from sphbench.run.interrupt import Interrupted, StopRequests


def test_a_signal_is_recorded_and_the_previous_handler_restored():
    before = signal.getsignal(signal.SIGINT)
    with StopRequests() as stop:
        signal.raise_signal(signal.SIGINT)   # no KeyboardInterrupt here
        assert stop.requested == signal.SIGINT
    assert signal.getsignal(signal.SIGINT) is before


def test_a_second_signal_interrupts_at_once():
    """The second signal gets the behaviour from before: Python's KeyboardInterrupt here, set explicitly, as a
    test worker's process may carry another test's (or its runner's) SIGINT handler."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            with StopRequests():
                signal.raise_signal(signal.SIGINT)
                signal.raise_signal(signal.SIGINT)
    finally:
        signal.signal(signal.SIGINT, previous)


def test_interrupted_says_where_its_checkpoint_is_and_survives_pickling():
    err = pickle.loads(pickle.dumps(Interrupted(signal.SIGTERM, 0.5, 120, "results/x.h5.checkpoint")))
    assert err.exit_status == 143 and err.step == 120
    assert str(err) == ("interrupted at t = 0.5 s (step 120); checkpoint: results/x.h5.checkpoint; rerun the same "
                        "command to resume")
    assert "starts afresh" in str(Interrupted(signal.SIGINT, 0.5, 120, None))
