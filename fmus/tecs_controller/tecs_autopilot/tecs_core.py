"""Outer loop and TECS core: aircraft-independent (paper section 3, Fig. 2, equations (5)-(8)).

Both core channels have one form, a PI whose proportional term acts on the feedback only (no
zeros from the command) and whose integral acts on the error:

    u = K_P x + I,   dI/dt = K_I (x_c - x)

- thrust:  x = E_dot = V_dot/g + gamma,  u = T_c / W;
- pitch:   x = gamma - V_dot/g = -L_dot,  u = theta_c (before the inner loop's normalization).

With the paper's gains (K_P = -0.65, K_I = +0.20286) this is the sign convention that works
(docs/sign-conventions.md): the pitch channel acts on -L_dot, i.e. the error is feedback minus command in L_dot.
"""

from __future__ import annotations

from .signals import G0, Limits, TecsGains


def clamp(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else (hi if x > hi else x)


def outer_loop(
    setpoint_altitude: float,
    airspeed_command: float,
    altitude: float,
    true_airspeed: float,
    gains: TecsGains,
    limits: Limits,
) -> tuple[float, float]:
    """Flight path angle command gamma_c [rad] and normalized acceleration command (V_dot/g)_c [1].

    gamma_c = K_h (h_c - h) / max(V_c, V) and (V_dot/g)_c = K_V (V_c - V) / g, each limited.
    The paper divides by V_c; an aircraft much faster than its command (a hostile airspeed
    setpoint) would then sink or climb faster than K_h (h_c - h), and start its altitude capture
    too late: the larger of the two speeds keeps the vertical speed within the command.
    """
    gamma_c = gains.k_h * (setpoint_altitude - altitude) / max(airspeed_command, true_airspeed)
    accel_c = gains.k_v * (airspeed_command - true_airspeed) / G0
    g_max, a_max = limits.max_flight_path_angle, limits.max_acceleration / G0
    return clamp(gamma_c, -g_max, g_max), clamp(accel_c, -a_max, a_max)


class EnergyChannel:
    """u = K_P x + I, dI/dt = K_I (x_c - x), with I clamped so that u stays in [lo, hi]."""

    def __init__(self) -> None:
        self.integral = 0.0
        self.at_upper = False  # the integral sits at the clamp that keeps u <= hi
        self.at_lower = False

    def engage(self, output: float, feedback: float, k_p: float, keep_flags: bool = False) -> None:
        """Start bumpless: u = output at this feedback. keep_flags: resume after a hold, the clamp
        flags (hence the control priority) as they were."""
        self.integral = output - k_p * feedback
        if not keep_flags:
            self.at_upper = self.at_lower = False

    def transfer(self, old_feedback: float, new_feedback: float, k_p: float, new_k_p: float | None = None) -> None:
        """Change the feedback signal (and the proportional gain to new_k_p, if given) without a jump
        in u (bumpless mode switch)."""
        if new_k_p is None:
            self.integral += k_p * (old_feedback - new_feedback)
        else:
            self.integral += k_p * old_feedback - new_k_p * new_feedback

    def update(self, dt: float, command: float, feedback: float, k_p: float, k_i: float, lo: float, hi: float) -> float:
        proportional = k_p * feedback
        integral = self.integral + dt * k_i * (command - feedback)
        upper, lower = hi - proportional, lo - proportional
        self.at_upper = integral >= upper
        self.at_lower = integral <= lower
        self.integral = clamp(integral, lower, upper)
        return proportional + self.integral

    def state(self) -> list:
        return [self.integral, self.at_upper, self.at_lower]

    def restore(self, saved: list) -> None:
        self.integral, self.at_upper, self.at_lower = saved
