"""How a robot carries out a planner's command: holonomic (the paper's) or unicycle.

Every planner returns, each decision cycle, one displacement per robot (and, for a robot
that holds, perhaps a new heading). The simulator carries it out by the robot's
``kinematics``; the planners are not told which (the same command reaches every model), so a
comparison of planners under one model is on equal terms.

* ``holonomic`` (the default, as the paper simulates): the robot moves along the
  displacement in a straight line, capped at its step ``max_speed * dt``, and faces along
  it; a robot that holds turns to the heading asked for at once.
* ``unicycle`` (differential drive): the robot moves only along its heading, at a forward
  speed ``v`` in [0, max_speed] and a turn rate ``omega`` in [-w, w]
  (``max_angular_speed``), and neither changes by more than ``max_acceleration * dt`` and
  ``max_angular_acceleration * dt`` from one cycle to the next. The command becomes
  (v, omega) the way ir-sim's ``omni_to_diff`` maps a holonomic velocity (and navground's
  differential-drive kinematics its twist): the heading error ``e`` to the displacement's
  direction (to the asked heading, for a robot that holds) is turned at the fastest rate
  that still lands on it braking by ``alpha dt`` a cycle (``_landing_rate``: the whole
  error in one cycle if it can be; no overshoot), at most w; the forward speed is the
  displacement's speed times ``max(cos e, 0)`` (nothing forward of a goal behind). Then both
  are limited by the accelerations. A robot starts at rest, and a robot that arrives or is
  parked at speed brakes to rest (``Drive.coasting``).

  The cycle's motion is the exact arc of constant (v, omega), drawn through ``substeps``
  points on it (``sim.substeps``, default 4); the robot's true path is the chain of chords
  between them, and the simulator's continuous safety check runs on each chord. A chord
  stays within ``v h (omega h) / 8`` of the arc (h = dt / substeps): 0.0015 R at the
  defaults' largest speed and turn rate.

Defaults (radius R; the paper's R is 1.1 m, for the KUKA KMP 1500's 2000 x 800 mm
footprint, section 5): the store of references we work from holds no KUKA data sheet with
speed or acceleration limits, so the defaults come from published figures for the same
class of platform and are written down with them in docs/kinematics.md:

====================================  =========  ==========================================
max_angular_speed                     1.5 rad/s  ir-sim's default ``w_max`` in omni_to_diff
max_acceleration                      2 R/s^2    2.2 m/s^2 at R = 1.1 m; Neobotix gives 2.4
                                                 m/s^2 for its MP-500 differential drive
max_angular_acceleration              3 rad/s^2  the full turn rate in 0.5 s (two cycles)
====================================  =========  ==========================================

A holonomic robot ignores the three limits (they are kept, so that ``--kinematics`` can
switch a file's fleet between the models).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.geometry import wrap_angle
from .parsing import AUTO, ScenarioError, is_auto, keys, num

__all__ = ["Kinematics", "Drive", "parse_kinematics", "kinematics_dict", "MODELS",
           "HOLONOMIC", "UNICYCLE", "SUBSTEPS", "unicycle_command", "arc_chord",
           "FleetLimits"]

HOLONOMIC, UNICYCLE = "holonomic", "unicycle"
MODELS = (HOLONOMIC, UNICYCLE)
W_MAX = 1.5          # rad/s: ir-sim's omni_to_diff default
ACCEL_R = 2.0        # R/s^2: 2.2 m/s^2 at the paper's R = 1.1 m (Neobotix MP-500: 2.4)
ALPHA_MAX = 3.0      # rad/s^2: the full turn rate in half a second
SUBSTEPS = 4         # chords per cycle of a unicycle's arc
_FIELDS = ("max_angular_speed", "max_acceleration", "max_angular_acceleration")


@dataclass(frozen=True)
class Kinematics:
    """A robot's motion model (module docstring); AUTO limits are filled by ``resolve``."""

    model: str = HOLONOMIC
    max_angular_speed: float = AUTO         # rad/s
    max_acceleration: float = AUTO          # scenario units / s^2
    max_angular_acceleration: float = AUTO  # rad/s^2

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ScenarioError(f"kinematics: unknown model {self.model!r}; choose "
                                f"{' or '.join(MODELS)}")
        for f in _FIELDS:
            v = getattr(self, f)
            if not is_auto(v) and not (isinstance(v, int | float) and v > 0
                                       and np.isfinite(v)):
                raise ScenarioError(f"kinematics.{f} must be a finite number > 0, got {v!r}")

    def resolve(self, radius: float) -> Kinematics:
        """The limits left AUTO filled for a robot of ``radius``."""
        fill = {"max_angular_speed": W_MAX, "max_acceleration": ACCEL_R * radius,
                "max_angular_acceleration": ALPHA_MAX}
        return Kinematics(self.model, *(fill[f] if is_auto(getattr(self, f))
                                        else float(getattr(self, f)) for f in _FIELDS))


def parse_kinematics(v, where: str) -> Kinematics:
    """``holonomic``, ``unicycle`` or a mapping ``{model: ..., max_angular_speed: ...,
    max_acceleration: ..., max_angular_acceleration: ...}`` (limits > 0)."""
    if isinstance(v, str):
        v = {"model": v}
    keys(v, {"model", *_FIELDS}, where)
    model = v.get("model", HOLONOMIC)
    if model not in MODELS:
        raise ScenarioError(f"{where}: unknown kinematics {model!r}; choose "
                            f"{' or '.join(MODELS)}")
    return Kinematics(model, *(num(v[f], f"{where}.{f}", positive=True) if f in v else AUTO
                               for f in _FIELDS))


def kinematics_dict(k: Kinematics) -> dict:
    return {"model": k.model, **{f: getattr(k, f) for f in _FIELDS}}


def _landing_rate(e, dw, dt):
    """The fastest turn rate that still lands exactly on an error ``e`` >= 0 braking by
    ``dw`` a cycle: turning w now and w - dw, w - 2 dw, ... over n more cycles covers
    dt ((n + 1) w - dw n (n + 1) / 2), and braking to rest after them needs w <= (n + 1)
    dw; the least such n is the least m = n + 1 with m (m + 1) / 2 >= e / (dw dt)."""
    m = np.maximum(np.ceil((np.sqrt(1.0 + 8.0 * e / (dw * dt)) - 1.0) / 2.0 - 1e-12), 1.0)
    return e / (m * dt) + dw * (m - 1) / 2


def unicycle_command(disp, turned, headings, v0, w0, vmax, wmax, accel, alpha, dt):
    """(v, omega) that carry out displacements ``disp`` (..., 2) over ``dt`` from headings
    ``headings`` at speeds (v0, w0), within the limits (module docstring); arrays broadcast
    over leading axes. ``turned``: the heading asked of a robot that holds (None: keep)."""
    dist = np.hypot(disp[..., 0], disp[..., 1])
    want = np.arctan2(disp[..., 1], disp[..., 0])
    keep = headings if turned is None else np.asarray(turned, float)
    want = np.where(dist > 0, want, keep)
    e = wrap_angle(want - headings)
    rate = np.minimum(_landing_rate(np.abs(e), alpha * dt, dt), wmax)
    v_des = dist / dt * np.maximum(np.cos(e), 0.0)
    dv, dw = accel * dt, alpha * dt
    v = np.clip(np.clip(v_des, v0 - dv, v0 + dv), 0.0, vmax)
    w = np.clip(np.clip(np.sign(e) * rate, w0 - dw, w0 + dw), -wmax, wmax)
    return v, w


def arc_chord(v, w, headings, t):
    """The displacement (..., 2) of driving the arc (v, omega) for ``t`` from ``headings``:
    its chord, ``2 v / omega sin(omega t / 2)`` long at the mid-way heading."""
    length = v * t * np.sinc(w * t / (2 * np.pi))
    mid = headings + 0.5 * w * t
    return np.stack([length * np.cos(mid), length * np.sin(mid)], axis=-1)


class FleetLimits:
    """Each robot's model and limits as (N,) arrays: ``uni`` (a unicycle), ``vmax``,
    ``wmax``, ``accel``, ``alpha``; the simulator's ``Drive`` and the planners' motion
    model read the same ones."""

    def __init__(self, robots):
        ks = [r.kinematics for r in robots]
        self.uni = np.array([k.model == UNICYCLE for k in ks])
        self.uni.flags.writeable = False  # a robot's model is fixed: ``any`` is known
        self._any = bool(self.uni.any())
        self.vmax = np.array([r.max_speed for r in robots], dtype=float)
        self.wmax = np.array([k.max_angular_speed for k in ks], dtype=float)
        self.accel = np.array([k.max_acceleration for k in ks], dtype=float)
        self.alpha = np.array([k.max_angular_acceleration for k in ks], dtype=float)


class Drive(FleetLimits):
    """The fleet's drive state over a run: each unicycle's forward speed and turn rate.
    ``move`` turns one cycle's commands into the true path (``substeps + 1`` points)."""

    def __init__(self, robots, dt: float, substeps: int):
        super().__init__(robots)
        n = len(self.uni)
        self.dt, self.m = float(dt), int(substeps)
        self.v = np.zeros(n)
        self.w = np.zeros(n)
        self.vel_h = np.zeros((n, 2))

    @property
    def any(self) -> bool:
        """Whether any robot is a unicycle (asked several times a cycle)."""
        return self._any

    def command(self, disp, turned, headings, active):
        """(v, omega) of each robot from its displacement ``disp`` (capped) and, for one
        that holds, its asked heading ``turned`` (None: none asked)."""
        v, w = unicycle_command(disp, turned, headings, self.v, self.w, self.vmax,
                                self.wmax, self.accel, self.alpha, self.dt)
        return np.where(active, v, 0.0), np.where(active, w, 0.0)

    def move(self, pos, headings, disp, turned, active):
        """One cycle: the path (substeps + 1, N, 2) and the headings at its end. Holonomic
        robots move in a straight line (split into the same substeps) and face along the
        move (or turn to ``turned`` if they hold), as without this class."""
        m, h = self.m, self.dt / self.m
        v, w = self.command(disp, turned, headings, active)
        self.v, self.w = np.where(self.uni, v, 0.0), np.where(self.uni, w, 0.0)
        self.vel_h = np.where(self.uni[:, None], 0.0, disp / self.dt)  # holonomic: exact
        uni = self.uni
        path = np.empty((m + 1, *pos.shape))
        path[0] = pos
        th = headings.copy()
        for s in range(1, m + 1):
            path[s] = np.where(uni[:, None], path[s - 1] + arc_chord(v, w, th, h),
                               pos + disp * (s / m))
            th = np.where(uni, th + w * h, th)
        end = wrap_angle(th)
        if turned is not None:
            end = np.where(~uni & active, np.asarray(turned, dtype=float), end)
        moved = ~uni & (np.linalg.norm(disp, axis=1) > 0)
        end[moved] = np.arctan2(disp[moved, 1], disp[moved, 0])
        return path, end

    def turn_rates(self) -> np.ndarray:
        """(N,) each unicycle's turn rate now (zero for the others)."""
        return self.w * self.uni

    def velocities(self, headings) -> np.ndarray:
        """(N, 2) each robot's velocity now: a unicycle's along its heading, a holonomic
        robot's the displacement it made last cycle over dt."""
        ahead = np.column_stack([np.cos(headings), np.sin(headings)])
        return self.vel_h + (self.v * self.uni)[:, None] * ahead

    def coasting(self, active) -> np.ndarray:
        """(N,) unicycles that have arrived or been parked but are still moving: they brake
        to rest (asked to hold) within their limits, moving and checked like the others."""
        return self.uni & ~active & ((self.v > 0) | (self.w != 0))


