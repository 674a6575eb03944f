"""Pacing the simulation against the wall clock: ``real_time_factor`` 1 runs simulated time as fast as wall time,
2 twice as fast, 0 as fast as the machine can; the achieved factor is measured over a sliding window.
"""

import time

__all__ = ["Pacer", "RateLimiter"]


class Pacer:
    """Sleeps so that simulated time advances ``factor`` times as fast as wall time.

    A simulation that falls behind (a slow machine) is not made to catch up by running unpaced: the schedule is
    moved, so that it goes on at the factor from where it is (at most ``max_lag`` seconds behind).
    """

    def __init__(self, factor, clock=time.monotonic, sleep=time.sleep, max_lag=0.25, window=2.0):
        if factor < 0:
            raise ValueError(f"real_time_factor must be 0 (as fast as possible) or positive, got {factor}")
        self.factor = float(factor)
        self._clock, self._sleep, self.max_lag, self.window = clock, sleep, max_lag, window
        self._origin_wall = None
        self._origin_sim = 0.0
        self._mark = None
        self.measured = 0.0

    def pace(self, sim_time):
        """Called after each step with the simulated time; sleeps when ahead of schedule."""
        now = self._clock()
        if self._origin_wall is None:
            self._origin_wall, self._origin_sim, self._mark = now, sim_time, (now, sim_time)
            return
        if now - self._mark[0] >= self.window:
            self.measured = (sim_time - self._mark[1]) / (now - self._mark[0])
            self._mark = (now, sim_time)
        if self.factor == 0.0:
            return
        due = self._origin_wall + (sim_time - self._origin_sim) / self.factor
        if due > now:
            self._sleep(due - now)
        elif now - due > self.max_lag:
            self._origin_wall, self._origin_sim = now, sim_time


class RateLimiter:
    """True ``rate`` times per second of simulated time, and at most 1.25 times ``rate`` per second of wall time.

    Publishing by simulated time alone would flood the other nodes when the simulation runs faster than real
    time; by wall time alone, simulated-time subscribers would see gaps when it runs slower.
    """

    def __init__(self, rate, clock=time.monotonic):
        self.period = 1.0 / rate
        self._clock = clock
        self._next_sim = 0.0
        self._next_wall = 0.0

    def due(self, sim_time):
        now = self._clock()
        if sim_time + 1e-9 < self._next_sim or now < self._next_wall:
            return False
        self._next_sim = max(self._next_sim + self.period, sim_time)
        self._next_wall = now + 0.8 * self.period
        return True
