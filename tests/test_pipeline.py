"""The pipeline's own behaviour around the derivation (not its maths: the other tests)."""
from __future__ import annotations

import gc

import pytest
from talon_robotics.derive import pipeline


def test_the_pipeline_pauses_the_cycle_collector_and_restores_it():
    """pipeline.without_cycle_collection: paused inside, as it was after (enabled or not),
    also when the function raises."""
    seen = []
    paused = pipeline.without_cycle_collection(lambda fail: seen.append(gc.isenabled()) or fail and 1 / 0)
    assert gc.isenabled()
    paused(False)
    assert gc.isenabled() and seen == [False]
    with pytest.raises(ZeroDivisionError):
        paused(True)
    assert gc.isenabled()
    gc.disable()
    try:
        paused(False)
        assert not gc.isenabled()
    finally:
        gc.enable()
