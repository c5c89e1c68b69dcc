"""The channels: a constant latency, first in first out, through the event queue."""

from __future__ import annotations

import pytest
import simpy
from hypothesis import given, settings
from hypothesis import strategies as st

from des_robot.runtime import Channel


def test_channel_delivers_after_its_latency_in_send_order():
    env = simpy.Environment()
    got = []
    ch = Channel(env, 0.25, lambda m: got.append((env.now, m)), name="a->b")

    def sender(env):
        ch.send("first")
        ch.send("second")
        yield env.timeout(1.0)
        ch.send("third")

    env.process(sender(env))
    env.run()
    assert got == [(0.25, "first"), (0.25, "second"), (1.25, "third")]
    assert ch.sent == 3


def test_zero_latency_channel_still_goes_through_the_event_queue():
    env = simpy.Environment()
    got = []
    ch = Channel(env, 0.0, got.append)
    ch.send("x")
    assert got == []  # not delivered inside the sender's step
    env.run()
    assert got == ["x"]


@pytest.mark.parametrize("latency", [-1.0, -1e-9])
def test_channel_refuses_a_negative_latency(latency):
    with pytest.raises(ValueError, match=r"channel 'c->s': latency must be >= 0"):
        Channel(simpy.Environment(), latency, print, name="c->s")


@settings(max_examples=30, deadline=None)
@given(gaps=st.lists(st.floats(0.0, 2.0), min_size=1, max_size=12),
       latency=st.floats(0.0, 1.0))
def test_channel_is_fifo_with_constant_delay(gaps, latency):
    env = simpy.Environment()
    got = []
    ch = Channel(env, latency, lambda m: got.append((env.now, m)))
    sent = []

    def sender(env):
        for i, gap in enumerate(gaps):
            yield env.timeout(gap)
            sent.append(env.now)
            ch.send(i)

    env.process(sender(env))
    env.run()
    assert [m for _, m in got] == list(range(len(gaps)))
    assert [t for t, _ in got] == pytest.approx([s + latency for s in sent])
