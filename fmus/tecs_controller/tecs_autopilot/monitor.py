"""Sensor fault detection: which measured signals can be trusted, and what to fly on instead.

Standard library only (this runs inside the FMU). `SensorMonitor.update(dt, measurement)` checks
every measured signal once per step and gives the bitmask of the faulted ones (`faults`, bits as
in `signals.FAULT_BIT`), the measurement to fly on (`used`: faulted signals replaced by estimates
where there are any) and which loops can run (`core_ok`, `pitch_ok`, `throttle_ok`). The checks
(physical ranges, analytic redundancy of each signal with its rate, one-step physical bounds, the
speed of sound, thrust = throttle x max_thrust), the estimates flown on and the recovery are the
controller README's "Sensor faults"; the bounds are `SensorLimits`, each with its reason.
"""

from __future__ import annotations

import math
from operator import eq

from .numerics import out_of_range
from .signals import FAULT_BIT, PHYSICAL_RANGES, Measurement, SensorLimits

FIELDS = Measurement._fields
N = len(FIELDS)
ALTITUDE, AIRSPEED, GAMMA, AIRSPEED_RATE, PITCH, PITCH_RATE, MACH, MASS, THRUST, MAX_THRUST, ELEVATOR, THROTTLE = range(
    N
)
PAIRS = ((ALTITUDE, GAMMA), (AIRSPEED, AIRSPEED_RATE), (PITCH, PITCH_RATE))  # a signal and its rate's signal
_BITS = [FAULT_BIT[name] for name in FIELDS]
_STEP_BOUNDED = (ALTITUDE, AIRSPEED, PITCH, GAMMA, AIRSPEED_RATE, PITCH_RATE, ELEVATOR, THROTTLE, MASS)
_UNITS = ("m", "m/s", "rad", "m/s2", "rad", "rad/s", "", "kg", "N", "N", "rad", "")
_SLACK = 1e-9  # [s] for comparing accumulated times

# What the autopilot flies on while a signal is faulted (for the log)
FLOWN_ON = {
    "altitude": "flown on the last valid altitude plus the integral of V sin(gamma)",
    "true_airspeed": "flown on the last valid airspeed plus the integral of airspeed_rate",
    "flight_path_angle": "no estimate: the TECS core cannot run without it",
    "airspeed_rate": "no estimate: the TECS core cannot run without it",
    "pitch_angle": "flown on the last valid pitch angle plus the integral of pitch_rate",
    "pitch_rate": "the pitch damper flown on the pitch angle's rate of change",
    "mach": "flown on the airspeed over the last valid speed of sound",
    "mass": "flown on the last valid mass",
    "thrust": "the throttle loop flown on throttle x max_thrust",
    "max_thrust": "flown on the last valid max_thrust",
    "elevator": "not needed in flight",
    "throttle": "not needed in flight",
}


class _Pair:
    """A signal x and its rate: the redundancy bookkeeping."""

    __slots__ = ("x", "rate_signal", "rate", "moved", "missed", "disagreement", "check", "estimate", "estimate_ok")

    def __init__(self, x: int, rate_signal: int, value: float, rate: float | None):
        self.x, self.rate_signal = x, rate_signal
        self.rate = rate  # the previous step's rate (None: not available)
        self.moved = 0.0  # integral of a valid rate over x's current run of identical samples
        self.missed = 0.0  # sum of the residuals (of a valid x) over the rate's current run of identical samples
        self.disagreement = 0.0  # residuals summed with a memory of disagreement_time
        self.check = 0.0  # sum of the residuals while a faulted rate proves itself
        self.estimate = value  # x, or its dead reckoning while x is faulted
        self.estimate_ok = True  # the estimate has been integrated on a valid rate throughout

    def state(self) -> list:
        return [self.rate, self.moved, self.missed, self.disagreement, self.check, self.estimate, self.estimate_ok]

    def restore(self, s: list) -> None:
        self.rate, self.moved, self.missed, self.disagreement, self.check, self.estimate, self.estimate_ok = s


class SensorMonitor:
    """Fault detection on the measured signals. `start(m)` on a valid measurement, then `update`."""

    fast = True  # take the quiet step's pre-check (`_quiet`), and `_plausible` in the general path

    def __init__(self, limits: SensorLimits, ranges: dict | None = None):
        """`limits`: the detection bounds; `ranges`: the physical range (low, high) of each measured
        signal, SI (default `signals.PHYSICAL_RANGES`; an aircraft profile may give its own)."""
        self.limits = limits
        ranges = ranges or PHYSICAL_RANGES
        self.ranges = {name: (float(ranges[name][0]), float(ranges[name][1])) for name in FIELDS}
        self._lows = [self.ranges[name][0] for name in FIELDS]
        self._highs = [self.ranges[name][1] for name in FIELDS]
        self._bounds_dt, self._bounds = None, []  # the one-step bounds (_step_bounds) for one step size
        self.start(Measurement._make([1.0] * N))
        self.started = False

    def invalid(self, m: Measurement) -> int:
        """Bits of the signals that are not finite or outside their physical range."""
        mask = 0
        for value, low, high, bit in zip(m, self._lows, self._highs, _BITS):
            if not low <= value <= high:  # NaN fails too
                mask |= bit
        return mask

    def start(self, m: Measurement) -> None:
        """Begin on a valid measurement (at engagement)."""
        self.started = True
        self.time = 0.0
        self.faults = 0
        self.used = m
        self.core_ok = self.pitch_ok = self.throttle_ok = True
        self.last = list(m)  # the previous sample of every signal
        self.same_since = [0.0] * N  # first sample of each signal's current run of identical samples [s]
        self.faulted = [False] * N
        self.fault_time = [0.0] * N  # onset of the current fault [s]
        self.streak = [0.0] * N  # how long a faulted signal has been valid [s]
        self.reason = [""] * N  # why it was declared faulted
        rates = (m.true_airspeed * math.sin(m.flight_path_angle), m.airspeed_rate, m.pitch_rate)
        self.pairs = [_Pair(x, rate_signal, m[x], rate) for (x, rate_signal), rate in zip(PAIRS, rates)]
        self.sound_speed = self.sound_speed_at_run = m.true_airspeed / m.mach  # [m/s]
        self.share_at_run = m.thrust / m.max_thrust  # thrust / max_thrust when the throttle's run began
        self.throttle_at_run = m.throttle  # throttle when the thrust's run began
        self.last_good = list(m)  # last valid value of every signal

    def reasons(self) -> dict[str, str]:
        """Why each faulted signal was declared faulted."""
        return {FIELDS[k]: self.reason[k] for k in range(N) if self.faulted[k]}

    # -- the step ---------------------------------------------------------------------------

    def update(self, dt: float, m: Measurement) -> int:
        """Check a measurement sampled dt [s] after the previous one; return the fault bitmask."""
        if dt != self._bounds_dt:
            self._bounds_dt = dt
            self._bounds = self._step_bounds(dt)
            lim = self.limits
            # the constants of this step size, for the quiet step and the general path alike
            self._checks = list(zip(self._lows, self._highs, self._bounds))
            self._freeze = lim.freeze_time - _SLACK
            self._forget = 1.0 - dt / lim.disagreement_time
            self._spool_bound = lim.max_spool_rate * dt + lim.thrust_tolerance
        if self.fast and not self.faults and self._quiet(dt, m):
            return 0
        # the general path. With nothing faulted and every sample valid on its own, the step needs
        # no reasons for bad samples and no fault handling unless one of the checks below fires
        plain = self.fast and not self.faults and self._plausible(m)
        lim = self.limits
        t = self.time + dt
        self.time = t
        last, same_since, faulted = self.last, self.same_since, self.faulted
        previous_pitch = last[PITCH]
        same = list(map(eq, m, last))
        if False in same:
            for k in range(N):
                if not same[k]:
                    same_since[k] = t
        bad = [""] * N if plain else self._samples(m, t)  # why a sample is not valid on its own ("" if it is)

        # analytic redundancy; the airspeed first: the altitude's rate needs it
        altitude_pair, airspeed_pair, pitch_pair = self.pairs
        rate = None if bad[AIRSPEED_RATE] else m.airspeed_rate
        self._pair(airspeed_pair, m, same, bad, dt, t, rate, lim.airspeed_tolerance, "m/s")
        airspeed_ok = not faulted[AIRSPEED] or airspeed_pair.estimate_ok
        airspeed = m.true_airspeed if not faulted[AIRSPEED] else airspeed_pair.estimate
        rate = None if bad[GAMMA] or not airspeed_ok else airspeed * math.sin(m.flight_path_angle)
        self._pair(altitude_pair, m, same, bad, dt, t, rate, lim.altitude_tolerance, "m")
        rate = None if bad[PITCH_RATE] else m.pitch_rate
        self._pair(pitch_pair, m, same, bad, dt, t, rate, lim.pitch_tolerance, "rad")
        mach = self._mach(m, same, bad, dt, t, airspeed if airspeed_ok else None)
        max_thrust = m.max_thrust if not faulted[MAX_THRUST] else self.last_good[MAX_THRUST]
        self._thrust(m, same, bad, dt, t, max_thrust)
        self.last = m
        if True not in faulted:  # nothing faulted (the checks above fired none)
            self.last_good = m
            self.faults = 0
            self.core_ok = self.pitch_ok = self.throttle_ok = True
            self.used = m
            return 0
        self._alone(MASS, m, bad, dt, t)
        self._alone(MAX_THRUST, m, bad, dt, t)
        self._alone(ELEVATOR, m, bad, dt, t)

        faults = 0
        good = list(self.last_good)
        for k in range(N):
            if faulted[k]:
                faults |= _BITS[k]
            else:
                good[k] = m[k]
        self.last_good = good
        self.faults = faults

        # which loops can run, and on what
        altitude_ok = not faulted[ALTITUDE] or altitude_pair.estimate_ok
        if not faulted[PITCH_RATE]:
            pitch_ok = not faulted[PITCH] or pitch_pair.estimate_ok
            pitch_rate = m.pitch_rate
        else:  # the pitch angle's backward difference (half a step late): a smooth, integrated signal
            pitch_ok = not faulted[PITCH]
            pitch_rate = (m.pitch_angle - previous_pitch) / dt if pitch_ok else math.nan
        throttle_ok = not (faulted[THRUST] and faulted[THROTTLE])
        self.pitch_ok, self.throttle_ok = pitch_ok, throttle_ok
        self.core_ok = (
            pitch_ok
            and throttle_ok
            and altitude_ok
            and airspeed_ok
            and not faulted[GAMMA]
            and not faulted[AIRSPEED_RATE]
        )
        if not faults:
            self.used = m
            return 0
        prev = self.used
        altitude = altitude_pair.estimate if faulted[ALTITUDE] else m.altitude
        if not altitude_ok:  # no estimate: the last altitude flown on (the core is held)
            altitude = prev.altitude
        self.used = Measurement(
            altitude=altitude,
            true_airspeed=airspeed if airspeed_ok else prev.true_airspeed,
            flight_path_angle=m.flight_path_angle,
            airspeed_rate=m.airspeed_rate,
            pitch_angle=m.pitch_angle if not faulted[PITCH] else pitch_pair.estimate,
            pitch_rate=pitch_rate,
            mach=mach if mach is not None else prev.mach,
            mass=good[MASS],
            thrust=m.thrust if not faulted[THRUST] else m.throttle * max_thrust,
            max_thrust=max_thrust,
            elevator=good[ELEVATOR],
            throttle=good[THROTTLE],
        )
        return faults

    def _quiet(self, dt: float, m: Measurement) -> bool:
        """The quiet step's pre-check, with nothing faulted: if every sample is valid on its own
        (`_plausible`) and no check of the pairs, the speed of sound and the thrust can fire, do the
        step's bookkeeping as the general path would (the same operations in the same order) and
        return True; otherwise return False having changed nothing, and the general path takes the
        step. A check that comes near firing is left to the general path: a thrust that disagrees
        with throttle x max_thrust, a rate with no previous sample."""
        if not self._plausible(m):
            return False
        last, lim, since = self.last, self.limits, self.same_since
        h, v, g, vd, th, q, mach, _, thrust, max_thrust, _, throttle = m
        t = self.time + dt
        freeze, forget = self._freeze, self._forget
        isfinite = math.isfinite
        altitude_pair, airspeed_pair, pitch_pair = self.pairs
        new = []  # per pair: rate, moved, missed, disagreement, x
        for p, x, rate, tol in (
            (airspeed_pair, v, vd, lim.airspeed_tolerance),
            (altitude_pair, h, v * math.sin(g), lim.altitude_tolerance),
            (pitch_pair, th, q, lim.pitch_tolerance),
        ):
            previous_rate = p.rate
            if previous_rate is None:
                return False
            ix, ir = p.x, p.rate_signal
            x0 = last[ix]
            increment = 0.5 * dt * (rate + previous_rate)
            residual = (x - x0) - increment
            if not isfinite(residual):
                return False
            same_x = x == x0
            if same_x:
                moved = p.moved + increment
                if t - since[ix] >= freeze and abs(moved) > tol:  # frozen x
                    return False
            else:
                moved = 0.0
                if abs(residual) > tol:  # a jump of x
                    return False
            same_rate = m[ir] == last[ir]
            if same_rate:
                missed = p.missed + residual
                if t - since[ir] >= freeze and abs(missed) > tol:  # frozen rate
                    return False
            else:
                missed = 0.0
            disagreement = p.disagreement * forget + residual
            if abs(disagreement) > tol and not same_x and not same_rate:
                return False
            new.append((rate, moved, missed, disagreement, x))
        tol = lim.sound_speed_tolerance
        sound = v / mach
        same_mach = mach == last[MACH]
        sound_at_run = self.sound_speed_at_run if same_mach else sound
        if abs(sound - self.sound_speed) > tol:  # a Mach jump
            return False
        if same_mach and t - since[MACH] >= freeze and sound_at_run is not None and abs(sound - sound_at_run) > tol:
            return False  # a frozen Mach number
        share = thrust / max_thrust
        if not abs(share - throttle) <= lim.thrust_tolerance:  # thrust and throttle disagree
            return False

        # quiet: the general path's bookkeeping of a step with nothing faulted
        self.time = t
        same = list(map(eq, m, last))
        if False in same:
            for k in range(N):
                if not same[k]:
                    since[k] = t
        for p, (rate, moved, missed, disagreement, x) in zip((airspeed_pair, altitude_pair, pitch_pair), new):
            p.rate, p.moved, p.missed, p.disagreement, p.estimate, p.check = rate, moved, missed, disagreement, x, 0.0
        self.sound_speed, self.sound_speed_at_run = sound, sound_at_run
        if not same[THRUST]:
            self.throttle_at_run = throttle
        if not same[THROTTLE]:
            self.share_at_run = share
        self.last = self.last_good = self.used = m
        self.core_ok = self.pitch_ok = self.throttle_ok = True
        return True

    def _plausible(self, m: Measurement) -> bool:
        """The pre-check: every sample in its physical range and within its one-step bound (so
        `_samples` would find nothing), nothing else checked."""
        last = self.last
        for value, value0, (low, high, bound) in zip(m, last, self._checks):
            if not (low <= value <= high and abs(value - value0) <= bound):
                return False
        thrust, max_thrust = m.thrust, m.max_thrust
        return (
            abs(max_thrust - last[MAX_THRUST]) <= self.limits.thrust_tolerance * abs(self.last_good[MAX_THRUST])
            and abs((thrust - last[THRUST]) / max_thrust) <= self._spool_bound
        )

    def _samples(self, m: Measurement, t: float) -> list:
        """Why each sample is not valid on its own ("" if it is): not finite, outside its physical
        range, or a step beyond what the aircraft can do in one step (for a signal and its rate: the
        rate's physical range; thrust: the spool rate); a signal not faulted yet is declared faulted."""
        lim, faulted = self.limits, self.faulted
        bad = [""] * N
        lows, highs = self._lows, self._highs
        for k in range(N):
            value = m[k]
            if not lows[k] <= value <= highs[k]:  # NaN fails too
                bad[k] = out_of_range(value, lows[k], highs[k], kind="physical range")
        for k in _STEP_BOUNDED:
            self._bound(m, bad, k, self._bounds[k], _UNITS[k])
        self._bound(m, bad, MAX_THRUST, lim.thrust_tolerance * abs(self.last_good[MAX_THRUST]), "N")
        for k in range(N):
            if bad[k] and not faulted[k]:
                self._fault(k, f"{FIELDS[k]} = {m[k]:.6g} {bad[k]}", t)
        if not bad[THRUST]:  # the spool bound, on the max_thrust flown on
            max_thrust = m.max_thrust if not faulted[MAX_THRUST] else self.last_good[MAX_THRUST]
            step = (m.thrust - self.last[THRUST]) / max_thrust
            bound = self._spool_bound
            if not abs(step) <= bound:
                bad[THRUST] = f"jumped by {step:+.4g} x max_thrust in one step (bound {bound:.4g})"
                if not faulted[THRUST]:
                    self._fault(THRUST, f"thrust = {m.thrust:.6g} {bad[THRUST]}", t)
        return bad

    def _step_bounds(self, dt: float) -> list:
        """The one-step bounds of the signals for a step dt (inf: checked otherwise)."""
        lim, highs = self.limits, self._highs
        bounds = [math.inf] * N
        # the integrated signals: the physical range of their rates
        bounds[ALTITUDE], bounds[AIRSPEED], bounds[PITCH] = (
            highs[AIRSPEED] * dt,
            highs[AIRSPEED_RATE] * dt,
            highs[PITCH_RATE] * dt,
        )
        bounds[GAMMA] = lim.max_path_rate * dt
        bounds[AIRSPEED_RATE] = lim.max_airspeed_jerk * dt
        bounds[PITCH_RATE] = lim.max_pitch_acceleration * dt
        bounds[ELEVATOR] = lim.max_elevator_rate * dt + lim.pitch_tolerance
        bounds[THROTTLE] = lim.max_spool_rate * dt + lim.thrust_tolerance
        bounds[MASS] = lim.mass_tolerance
        return bounds

    # -- the checks -------------------------------------------------------------------------

    def _fault(self, k: int, reason: str, t: float) -> None:
        self.faulted[k], self.fault_time[k], self.streak[k], self.reason[k] = True, t, 0.0, reason

    def _valid(self, k: int, valid: bool, dt: float) -> bool:
        """Count a faulted signal's valid time; True when it has been valid long enough (cleared)."""
        self.streak[k] = self.streak[k] + dt if valid else 0.0
        if self.streak[k] >= self.limits.confirmation_time - _SLACK:
            self.faulted[k], self.streak[k], self.reason[k] = False, 0.0, ""
            return True
        return False

    def _frozen(self, same: list, k: int, t: float) -> bool:
        """Signal k has been bit-identical for freeze_time."""
        return same[k] and t - self.same_since[k] >= self._freeze

    def _grown(self, tolerance: float, k: int, t: float) -> float:
        """A substitute's tolerance once signal k has been faulted for a while: its estimate may
        have drifted by what an undetected rate offset (tolerance / disagreement_time) gives."""
        return tolerance * (1.0 + (t - self.fault_time[k]) / self.limits.disagreement_time)

    def _bound(self, m: Measurement, bad: list, k: int, bound: float, unit: str) -> None:
        """A step of signal k beyond `bound` since its previous sample: the sample is not valid."""
        if bad[k]:
            return
        step = m[k] - self.last[k]
        if not abs(step) <= bound:  # also when the previous sample was not finite
            bad[k] = f"jumped by {step:+.4g} {unit} in one step (bound {bound:.4g})"

    def _pair(
        self, p: _Pair, m: Measurement, same: list, bad: list, dt: float, t: float, rate, tol: float, unit: str
    ) -> None:
        """Check a signal x against its rate (None: no valid rate sample)."""
        faulted = self.faulted
        ix, ir = p.x, p.rate_signal
        x, same_x, same_rate, x_faulted, rate_faulted = m[ix], same[ix], same[ir], faulted[ix], faulted[ir]
        previous_rate = p.rate
        increment = None if rate is None or previous_rate is None else 0.5 * dt * (rate + previous_rate)
        residual = None
        if increment is not None and not bad[ix]:
            residual = (x - self.last[ix]) - increment
            if not math.isfinite(residual):  # the previous sample was not
                residual = None
        p.rate = rate
        if not same_x or rate_faulted:
            p.moved = 0.0
        elif increment is not None:
            p.moved += increment
        p.missed = p.missed + residual if same_rate and residual is not None and not x_faulted else 0.0
        frozen_x = same_x and self._frozen(same, ix, t) and abs(p.moved) > tol
        frozen_rate = same_rate and self._frozen(same, ir, t) and abs(p.missed) > tol

        if not x_faulted and not rate_faulted:
            lim = self.limits
            if residual is not None:
                p.disagreement = p.disagreement * self._forget + residual
                name, rate_name = FIELDS[ix], FIELDS[ir]
                if abs(residual) > tol and not same_x:
                    self._fault(ix, f"{name} jumped by {residual:+.4g} {unit} from its rate's integral", t)
                    p.missed = 0.0
                elif frozen_x:
                    self._fault(ix, f"{name} frozen at {x:.6g} while its rate moved it by {p.moved:+.4g} {unit}", t)
                    p.estimate, p.estimate_ok = x + p.moved, True  # dead reckoning from the freeze on
                    return
                elif frozen_rate:
                    what = f"{name} moved {p.missed:+.4g} {unit} more than it says"
                    self._fault(ir, f"{rate_name} frozen at {m[ir]:.6g}: {what}", t)
                elif abs(p.disagreement) > tol and not same_x and not same_rate:
                    what = f"{p.disagreement:+.4g} {unit} over {lim.disagreement_time:g} s"
                    self._fault(ir, f"{rate_name} disagrees with {name}: {what}", t)
            if not faulted[ix]:
                p.estimate, p.check = x, 0.0
                return

        if faulted[ix]:
            if self.fault_time[ix] == t:  # onset: the estimate is x's last valid value
                p.estimate_ok = True
            if increment is None or faulted[ir]:
                p.estimate_ok = False
            else:
                p.estimate += increment
            if p.estimate_ok:
                close = abs(x - p.estimate) <= self._grown(tol, ix, t)
            else:  # no estimate to compare with: x must agree with its (valid) rate step by step
                close = residual is not None and not faulted[ir] and abs(residual) <= tol
            if self._valid(ix, not bad[ix] and close and not frozen_x, dt):
                p.estimate, p.estimate_ok, p.disagreement, p.missed = x, True, 0.0, 0.0
        else:
            p.estimate = x

        if faulted[ir]:
            valid = not bad[ir]
            if valid and not faulted[ix]:  # the rate must agree with x for the confirmation time
                if residual is None:
                    valid = False
                else:
                    p.check += residual
                    valid = abs(p.check) <= tol and not frozen_rate
            if not valid:
                p.check = 0.0
            if self._valid(ir, valid, dt):
                p.check = p.disagreement = 0.0

    def _mach(self, m: Measurement, same: list, bad: list, dt: float, t: float, airspeed) -> float | None:
        """Check mach against the speed of sound; the Mach number to fly on (None: none)."""
        tol = self.limits.sound_speed_tolerance
        sound = None if airspeed is None or bad[MACH] else airspeed / m.mach
        if not same[MACH]:
            self.sound_speed_at_run = sound
        frozen = (
            same[MACH]
            and self._frozen(same, MACH, t)
            and sound is not None
            and self.sound_speed_at_run is not None
            and abs(sound - self.sound_speed_at_run) > tol
        )
        if not self.faulted[MACH]:
            if sound is None:  # no airspeed to check it with
                return m.mach
            if abs(sound - self.sound_speed) > tol:
                what = f"a speed of sound of {sound:.6g} m/s after {self.sound_speed:.6g} m/s"
                self._fault(MACH, f"mach = {m.mach:.6g} jumped: {what}", t)
            elif frozen:
                self._fault(MACH, f"mach frozen at {m.mach:.6g} while the airspeed moved", t)
            else:
                self.sound_speed = sound
                return m.mach
        valid = sound is not None and abs(sound - self.sound_speed) <= self._grown(tol, MACH, t) and not frozen
        if self._valid(MACH, valid, dt):
            self.sound_speed = sound
            return m.mach
        return None if airspeed is None else airspeed / self.sound_speed

    def _thrust(self, m: Measurement, same: list, bad: list, dt: float, t: float, max_thrust: float) -> None:
        """Check thrust against throttle x max_thrust (its spool bound: `_samples`)."""
        lim, faulted = self.limits, self.faulted
        tol = lim.thrust_tolerance
        share = None if bad[THRUST] else m.thrust / max_thrust
        if not same[THRUST]:
            self.throttle_at_run = m.throttle
        if not same[THROTTLE]:
            self.share_at_run = share
        consistent = None  # None: cannot be checked
        if share is not None and not bad[THROTTLE] and not faulted[MAX_THRUST]:
            consistent = abs(share - m.throttle) <= tol
        frozen_thrust = same[THRUST] and self._frozen(same, THRUST, t) and not bad[THROTTLE]
        frozen_thrust = frozen_thrust and abs(m.throttle - self.throttle_at_run) > tol
        frozen_throttle = same[THROTTLE] and self._frozen(same, THROTTLE, t)
        frozen_throttle = frozen_throttle and share is not None and self.share_at_run is not None
        frozen_throttle = frozen_throttle and abs(share - self.share_at_run) > tol
        if consistent is False and not faulted[THRUST] and not faulted[THROTTLE]:
            if frozen_thrust:
                self._fault(THRUST, f"thrust frozen at {m.thrust:.6g} N while the throttle moved", t)
            elif frozen_throttle:
                self._fault(THROTTLE, f"throttle frozen at {m.throttle:.6g} while thrust / max_thrust moved", t)
            elif not same[THRUST] and not same[THROTTLE]:
                what = f"thrust / max_thrust = {share:.4g}, throttle = {m.throttle:.4g}"
                self._fault(THRUST, f"thrust disagrees with throttle x max_thrust: {what}", t)
        if faulted[THRUST]:
            valid = share is not None and not frozen_thrust and (faulted[THROTTLE] or consistent is not False)
            self._valid(THRUST, valid, dt)
        if faulted[THROTTLE]:
            valid = not bad[THROTTLE] and not frozen_throttle and (faulted[THRUST] or consistent is not False)
            self._valid(THROTTLE, valid, dt)

    def _alone(self, k: int, m: Measurement, bad: list, dt: float, t: float) -> None:
        """Recovery of a signal checked on its own (mass, max_thrust, elevator)."""
        if not self.faulted[k]:
            return
        valid = not bad[k]
        if valid and k == MASS:
            valid = abs(m.mass - self.last_good[MASS]) <= self._grown(self.limits.mass_tolerance, k, t)
        elif valid and k == MAX_THRUST:
            good = self.last_good[MAX_THRUST]
            valid = abs(m.max_thrust - good) <= self._grown(self.limits.thrust_tolerance * good, k, t)
        self._valid(k, valid, dt)

    # -- state ------------------------------------------------------------------------------

    def get_state(self) -> dict:
        """The monitor's state, a JSON-serializable dict (copies: it does not change as the monitor runs)."""
        return {
            "scalars": [self.started, self.time, self.faults, self.core_ok, self.pitch_ok, self.throttle_ok],
            "used": list(self.used),
            "signals": [  # copies: the lists change in place as the monitor runs on
                list(x) for x in (self.last, self.same_since, self.faulted, self.fault_time, self.streak, self.reason)
            ],
            "pairs": [p.state() for p in self.pairs],
            "runs": [self.sound_speed, self.sound_speed_at_run, self.share_at_run, self.throttle_at_run],
            "last_good": list(self.last_good),
        }

    def set_state(self, s: dict) -> None:
        """Set the monitor back to a state from `get_state`."""
        self.started, self.time, self.faults, self.core_ok, self.pitch_ok, self.throttle_ok = s["scalars"]
        self.used = Measurement._make(s["used"])
        self.last, self.same_since, self.faulted, self.fault_time, self.streak, self.reason = (
            list(x) for x in s["signals"]
        )
        for pair, saved in zip(self.pairs, s["pairs"]):
            pair.restore(saved)
        self.sound_speed, self.sound_speed_at_run, self.share_at_run, self.throttle_at_run = s["runs"]
        self.last_good = list(s["last_good"])
