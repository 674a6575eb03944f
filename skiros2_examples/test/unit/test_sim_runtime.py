"""The simulator's plumbing without pybullet: the work queue, the pacer and the rate limiter (fake clocks)."""

import threading

import pytest

from skiros2_examples.sim.core.pacing import Pacer, RateLimiter
from skiros2_examples.sim.core.work_queue import WorkQueue


class FakeClock:
    def __init__(self):
        self.now = 100.0
        self.slept = []

    def __call__(self):
        return self.now

    def sleep(self, seconds):
        self.slept.append(seconds)
        self.now += seconds


def test_work_queue_runs_calls_on_the_running_thread_and_hands_back_results_and_errors():
    queue = WorkQueue()
    seen = []
    ok = queue.submit(lambda sim: (seen.append(threading.current_thread().name), sim * 2)[1])
    bad = queue.submit(lambda sim: 1 / 0)

    def run():
        assert queue.run_pending(21) == 2

    worker = threading.Thread(target=run, name="sim-thread")
    worker.start()
    worker.join(5)
    assert ok.result(1) == 42 and seen == ["sim-thread"]
    with pytest.raises(ZeroDivisionError):
        bad.result(1)
    assert queue.run_pending(0) == 0


def test_work_queue_fails_what_is_left_when_the_simulation_stops():
    queue = WorkQueue()
    pending = queue.submit(lambda sim: None)
    queue.fail_pending("the simulation stopped")
    with pytest.raises(RuntimeError, match="stopped"):
        pending.result(1)


def test_pacer_sleeps_to_follow_wall_time_at_the_factor():
    clock = FakeClock()
    pacer = Pacer(2.0, clock=clock, sleep=clock.sleep)
    pacer.pace(0.0)
    for step in range(1, 241):
        pacer.pace(step / 240)                       # one simulated second
    assert clock.now - 100.0 == pytest.approx(0.5)   # twice as fast as wall time


def test_pacer_does_not_sleep_at_factor_zero_and_measures_the_factor():
    clock = FakeClock()
    pacer = Pacer(0.0, clock=clock, sleep=clock.sleep, window=1.0)
    for step in range(2001):
        pacer.pace(step / 240)
        clock.now += 0.0005                          # the machine steps at 2000 steps/s
    assert clock.slept == []
    assert pacer.measured == pytest.approx(2000 / 240, rel=0.01)


def test_pacer_that_fell_behind_goes_on_from_where_it_is():
    clock = FakeClock()
    pacer = Pacer(1.0, clock=clock, sleep=clock.sleep, max_lag=0.25)
    pacer.pace(0.0)
    clock.now += 2.0                                 # the machine stalled for 2 s
    pacer.pace(0.01)
    pacer.pace(0.02)
    assert clock.slept and clock.slept[-1] == pytest.approx(0.01)   # no burst to catch up


def test_pacer_refuses_a_negative_factor():
    with pytest.raises(ValueError, match="real_time_factor"):
        Pacer(-1.0)


def test_rate_limiter_keeps_the_rate_in_simulated_time_and_caps_it_in_wall_time():
    clock = FakeClock()
    limiter = RateLimiter(100.0, clock=clock)
    fired = 0
    for step in range(240):                          # one simulated second at 240 Hz, in one wall second
        clock.now += 1 / 240
        fired += limiter.due(step / 240)
    assert fired == 100
    fast = RateLimiter(100.0, clock=clock)
    fired = 0
    for step in range(2400):                         # ten simulated seconds in one wall second
        clock.now += 1 / 2400
        fired += fast.due(step / 240)
    assert 100 <= fired <= 126                       # at most 1.25 times the rate per wall second
