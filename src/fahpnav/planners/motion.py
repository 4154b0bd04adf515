"""What a robot will really do with a command: the planner's copy of the simulator's
kinematics (``fahpnav.sim.kinematics``), so that FAHP-CGT's game checks the moves robots
make, not the ones they ask for.

A holonomic robot carries out its displacement exactly. A unicycle turns toward it at a
limited rate and drives along its heading, and neither speed changes faster than its
accelerations allow: asked to hold, a robot at speed brakes over ``v / a`` seconds and
goes on meanwhile. The planner knows each robot's limits (its scenario) and reads its speed
and turn rate (``State.velocities`` and ``State.turn_rates``: odometry) each cycle.
"""

from __future__ import annotations

import numpy as np

from ..sim.kinematics import FleetLimits, arc_chord, unicycle_command

__all__ = ["Motion"]


def _braking(v, dv):
    """sum over k >= 1 of max(v - k dv, 0): the speeds of the cycles after this one while
    braking from ``v`` by ``dv`` a cycle (times dt: the distance still covered)."""
    n = np.maximum(np.ceil(v / dv - 1e-9) - 1, 0)
    return np.maximum(n * (v - 0.5 * dv * (n + 1)), 0.0)


class Motion(FleetLimits):
    """The fleet's kinematic limits (the simulator's), for ``predict``."""

    def __init__(self, scenario):
        super().__init__(scenario.robots)
        self.dt = float(scenario.dt)

    def _commands(self, state, idx, step):
        """(uni, headings, v, omega, braking per cycle) of robots ``idx`` for each command
        ``step`` (n, S, 2), broadcast to (n, S); None when none of them is a unicycle or the
        state carries no odometry."""
        vel, rates = state.velocities, state.turn_rates
        uni = self.uni[idx]
        if vel is None or rates is None or not uni.any():
            return None
        col = (slice(None), None)
        head = np.asarray(state.headings, float)[idx][col]
        v0 = np.hypot(vel[idx, 0], vel[idx, 1])[col]
        dv = self.accel[idx][col] * self.dt
        v, w = unicycle_command(step, None, head, v0, np.asarray(rates)[idx][col],
                                self.vmax[idx][col], self.wmax[idx][col],
                                self.accel[idx][col], self.alpha[idx][col], self.dt)
        return uni, head, v, w, dv

    def _braking_path(self, idx, head, v, w):
        """(n, S, 2) the displacement of braking to rest (asked to hold: forward speed and
        turn rate brought to zero within the limits) from heading ``head`` at (v, w),
        cycle by cycle as the simulator does it, the turn going on as it decays."""
        col = (slice(None), None)
        vmax, wmax = self.vmax[idx][col], self.wmax[idx][col]
        accel, alpha = self.accel[idx][col], self.alpha[idx][col]
        cycles = int(np.ceil(max(float(np.max(v / (accel * self.dt), initial=0.0)),
                                 float(np.max(np.abs(w) / (alpha * self.dt), initial=0.0)))
                             - 1e-9))
        zero = np.zeros((*np.shape(v), 2))
        out, th = zero.copy(), np.broadcast_to(head, np.shape(v)).astype(float)
        for _ in range(cycles):
            v, w = unicycle_command(zero, None, th, v, w, vmax, wmax, accel, alpha, self.dt)
            out += arc_chord(v, w, th, self.dt)
            th = th + w * self.dt
        return out

    def _stopping(self, idx, head, v, w):
        """This cycle's chord of (v, w) from ``head``, and that chord followed by braking
        to rest (``_braking_path``)."""
        chord = arc_chord(v, w, head, self.dt)
        return chord, chord + self._braking_path(idx, head + w * self.dt, v, w)

    def chords(self, state, idx, step):
        """(n, S, 2) the displacement robots ``idx`` make this cycle when commanded
        ``step`` (n, S, 2): the chord of a unicycle's arc, ``step`` itself for a holonomic
        robot (and when the state carries no odometry)."""
        got = self._commands(state, idx, step)
        if got is None:
            return step
        uni, head, v, w, _ = got
        return np.where(uni[:, None, None], arc_chord(v, w, head, self.dt), step)

    def predict(self, state, idx, step):
        """What robots ``idx`` do with each strategy's command ``step`` (n, S, 2): this
        cycle's displacement (n, S, 2) and for how many cycles it goes on (n, S; inf: for
        good) -- the model FAHP-CGT's game checks over its horizon -- and the motions of
        this cycle checked as well (None when they are ``step``): the stopping path, this
        cycle's true displacement followed by braking to rest, and that true displacement
        alone (the chord of its arc, ``chords``'). The horizon's move runs along the
        direction asked, where the robot is turning, and the stopping path's braking makes
        it one straight interval of the pair timed only roughly: a unicycle turning behind
        another met it within the cycle by neither (a corridor of 4 unicycles, seed 2:
        a pair 0.5 px deep), which the chord's own test sees.

        A unicycle's displacement is as long as its forward speed allows (the braking or
        acceleration limit, and slower the further it must turn), along the direction
        asked (it turns there over the next cycles; along its heading when it holds); asked
        to hold, it brakes, and goes on for as many cycles as it takes to cover its braking
        distance at this cycle's speed. Holonomic robots (and a state that carries no
        odometry): ``step`` itself, for good."""
        forever = np.full(step.shape[:2], np.inf)
        got = self._commands(state, idx, step)
        if got is None:
            return step, forever, None
        uni, head, v, w, dv = got
        chord, stopping = self._stopping(idx, head, v, w)
        length = np.hypot(chord[..., 0], chord[..., 1])
        asked = np.hypot(step[..., 0], step[..., 1])
        along = np.where(asked[..., None] > 0, step, np.stack(
            [np.cos(head), np.sin(head)], axis=-1) * np.ones_like(asked)[..., None])
        unit = along / np.maximum(np.hypot(along[..., 0], along[..., 1]), 1e-300)[..., None]
        moves = np.where(uni[:, None, None], unit * length[..., None], step)
        # holding: braking from v covers sum_k max(v - k a dt, 0) dt beyond this cycle: go
        # on at v for that far
        more = _braking(v, dv) * self.dt
        cycles = np.where(length > 0, 1 + np.ceil(np.maximum(more, 0) /
                                                  np.maximum(length, 1e-300)), 1.0)
        stop = uni[:, None] & (asked <= 0)
        # this cycle's chord and then braking to rest, as the simulator brakes: the game
        # checks it as one straight motion of the pair over one interval (its timing and
        # curve approximated), so that a pair meets in a game while both can still stop
        first = np.where(uni[:, None, None], stopping, step)
        return moves, np.where(stop, cycles, forever), (first, np.where(uni[:, None, None],
                                                                        chord, step))

    def stopping_ends(self, state, idx, step):
        """Where robots ``idx`` get to carrying out ``step`` (n, K, 2) this cycle (the
        chord of the arc) and where they could be brought to rest at the earliest after it
        (``_braking_path``), both relative to where they are now -- an admissible move
        leaves room to stop, the dynamic window's rule -- and (n, K) which commands move
        the robot no distance at all (a unicycle asked to go more than pi/2 off its
        heading only turns); None when no robot of ``idx`` is a unicycle or the state
        carries no odometry. Holonomic robots: ``step``, twice."""
        got = self._commands(state, idx, step)
        if got is None:
            return None
        uni, head, v, w, _ = got
        chord, stop = self._stopping(idx, head, v, w)
        on = uni[:, None, None]
        return (np.where(on, chord, step), np.where(on, stop, step),
                uni[:, None] & (v <= 1e-6 * self.vmax[idx][:, None]))
