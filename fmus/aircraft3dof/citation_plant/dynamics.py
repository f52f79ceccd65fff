"""Equations (1)-(4) of the paper with actuators and fuel burn, and their fixed-step integration.

State, in this order (SI, radians):

    u, w        body-axis velocity components [m/s]
    q           pitch rate [rad/s]
    x, z        Earth-frame position of the centre of gravity, z down [m]
    theta       pitch angle [rad]
    fuel        fuel mass [kg]
    elevator    elevator deflection, output of the servo [rad]
    power       engine power setting, output of the spool lag [1]; thrust = power * T_max(h, M)

Inputs are the elevator and throttle commands. The angle-of-attack rate terms make equations (1)
implicit in alpha_dot; the lift term is linear in it, so it is solved in closed form.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from . import aerodynamics, propulsion
from .atmosphere import G0, density_and_sound_speed
from .data import AircraftData

STATE_NAMES = ("u", "w", "q", "x", "z", "theta", "fuel", "elevator", "power")
N_STATES = len(STATE_NAMES)
# Integration, on equal substeps of at most MAX_SUBSTEP [s] (one per 0.02 s communication step):
# the two actuators exactly (a first-order lag, the servo's rate limited, behind a command held over
# the substep), the airframe by Heun's method (the explicit trapezoidal rule, second order) on them.
# Its first stage is the derivative evaluated for the outputs, so a step costs one evaluation more
# (classical RK4, the integration before, cost three). Against
# RK4 on 1 ms substeps over the four scenarios it moves the altitude by at most 7.6e-4 m and the
# airspeed by 5.0e-5 m/s, 1/21 and 1/40 of the bound chosen, 1 % of the finest figures the
# requirements judge (benchmarks/integration_error.py; the plant README has the table).
MAX_SUBSTEP = 0.02
# NamedTuples built every step: tuple.__new__ spares them their keyword-handling constructor
_new = tuple.__new__


class FlightCondition(NamedTuple):
    """What the state implies: the quantities a sensor or a pilot would read (a NamedTuple: it is
    built once per step)."""

    altitude: float  # h = -z [m]
    true_airspeed: float  # V [m/s]
    angle_of_attack: float  # alpha [rad]
    flight_path_angle: float  # gamma = theta - alpha [rad]
    mach: float  # [1]
    airspeed_rate: float  # dV/dt [m/s2]
    climb_rate: float  # dh/dt [m/s]
    thrust: float  # T [N]
    max_thrust: float  # T_max(h, M) [N]
    drag: float  # D [N]
    mass: float  # m [kg]
    fuel_flow: float  # [kg/s]


class Dynamics:
    """Right-hand side of the plant's equations for one aircraft, zero-fuel mass and fuel setting.

    Parameters
    ----------
    data : AircraftData
        The aircraft.
    zero_fuel_mass : float
        Mass without fuel [kg]; the state's fuel mass is added to it.
    fuel_burn : bool
        Whether the engines consume fuel (mass and Iyy then vary).
    """

    def __init__(self, data: AircraftData, zero_fuel_mass: float, fuel_burn: bool):
        self.data = data
        self.zero_fuel_mass = zero_fuel_mass
        self.fuel_burn = fuel_burn
        self._terms, self._actuators_after = _terms_function(data, zero_fuel_mass, fuel_burn)

    def derivative(self, s, elevator_command: float, throttle_command: float) -> tuple:
        """State derivative at state `s` for commands within their limits."""
        return self._terms(s, elevator_command, throttle_command, False)

    def evaluate(self, s, elevator_command: float, throttle_command: float) -> tuple:
        """State derivative and flight condition at state `s` for commands within their limits."""
        derivative, terms = self._terms(s, elevator_command, throttle_command, True)
        return derivative, _new(FlightCondition, terms)

    def step(self, s, dt: float, elevator_command: float, throttle_command: float, start_derivative=None) -> list:
        """Advance the state by `dt` [s] on equal substeps of at most `MAX_SUBSTEP` (0.02 s).

        Each substep h: the elevator and the power setting at its end, e1 and p1, exactly (their
        equations do not depend on the airframe's state); the airframe's states by Heun's method,
        s + h/2 (k1 + k2), k1 the derivative at s and k2 at the Euler predictor with the
        actuators at e1 and p1. The commands are held over the step (zero-order hold) and must be
        within their limits. `start_derivative`, the derivative at `s` for any commands (the
        caller evaluated it for the outputs), spares the first stage's evaluation.
        """
        n = max(1, math.ceil(dt / MAX_SUBSTEP - 1e-9))
        h = dt / n
        half = 0.5 * h
        terms, actuators_after = self._terms, self._actuators_after
        de, dt_ = elevator_command, throttle_command
        for i in range(n):
            k1 = start_derivative if i == 0 and start_derivative is not None else terms(s, de, dt_, False)
            elevator, power = actuators_after(s[7], s[8], de, dt_, h)
            # the stage's state s + h k1 with the actuators at the substep's end: their k1 replaced
            # by the secant over it
            k1 = (*k1[:7], (elevator - s[7]) / h, (power - s[8]) / h)
            k2 = terms(s, de, dt_, False, h, k1)
            s = _heun_update(s, half, k1, k2, elevator, power)
        return list(s)


# The update's state arithmetic, written out per state component (for the RK4 update before it, a
# list comprehension over zip cost three times as much).
def _heun_update(s, half: float, a, b, elevator: float, power: float) -> tuple:
    """The airframe's Heun combination s + h/2 (a + b) of the two stage derivatives (`half` is
    h/2 [s]), with the actuators' exact `elevator` [rad] and `power` [1]."""
    s0, s1, s2, s3, s4, s5, s6 = s[:7]
    a0, a1, a2, a3, a4, a5, a6 = a[:7]
    b0, b1, b2, b3, b4, b5, b6 = b[:7]
    return (
        s0 + half * (a0 + b0),
        s1 + half * (a1 + b1),
        s2 + half * (a2 + b2),
        s3 + half * (a3 + b3),
        s4 + half * (a4 + b4),
        s5 + half * (a5 + b5),
        s6 + half * (a6 + b6),
        elevator,
        power,
    )


def _terms_function(data: AircraftData, zero_fuel_mass: float, fuel_burn: bool):  # noqa: PLR0915
    """Build the right-hand side with the aircraft's constants bound (it runs twice per 0.02 s step).

    `terms(s, elevator_command, throttle_command, with_condition)` returns the derivative, or the
    derivative and the raw fields of a FlightCondition when `with_condition` is true;
    `terms(s, elevator_command, throttle_command, False, c, k)` the derivative at the state s + c k
    (a stage's, c [s]), each component s_i + c k_i as the stage would form it (the position x,
    which the derivative does not depend on, left out).
    """
    sqrt, atan2, sin, cos = math.sqrt, math.atan2, math.sin, math.cos
    coefficients = aerodynamics.coefficient_model(data)
    max_thrust = propulsion.max_thrust_model(data)
    fuel_flow = propulsion.fuel_flow_model(data)
    engine_out_drag = propulsion.engine_out_drag_model(data)
    atmosphere = density_and_sound_speed
    s_ref, chord = data.wing_area, data.mean_aerodynamic_chord
    cos_mu, sin_mu, e_t = cos(data.thrust_line_angle), sin(data.thrust_line_angle), data.thrust_eccentricity
    cl_ad, cm_ad = data.cl_alpha_dot, data.cm_alpha_dot
    iyy0, diyy = data.iyy_empty, (data.iyy_full - data.iyy_empty) / data.max_fuel_mass
    tau_e, rate_e, tau_t = data.elevator_time_constant, data.elevator_rate_limit, data.engine_time_constant

    exp = math.exp
    servo_band = rate_e * tau_e  # [rad] the servo is rate limited while further than this from its command

    def actuators_after(elevator, power, elevator_command, throttle_command, h):
        """The elevator [rad] and power setting [1] h [s] later, exactly, the commands held: the
        solution of `actuator_rates`' equations (the servo at its rate limit while further than
        `servo_band` from its command, then first order; the spool lag first order)."""
        gap = elevator_command - elevator
        if gap > servo_band or gap < -servo_band:  # at the rate limit
            limit = rate_e if gap > 0.0 else -rate_e
            t_limit = (abs(gap) - servo_band) / rate_e  # [s] until within the band
            if h <= t_limit:
                elevator = elevator + limit * h
            else:
                elevator = elevator_command - limit * tau_e * exp(-(h - t_limit) / tau_e)
        else:
            elevator = elevator_command - gap * exp(-h / tau_e)
        return elevator, throttle_command - (throttle_command - power) * exp(-h / tau_t)

    def actuator_rates(elevator, power, elevator_command, throttle_command):
        """Elevator servo (first order, rate limited) and engine spool lag."""
        elevator_rate = (elevator_command - elevator) / tau_e
        if elevator_rate > rate_e:
            elevator_rate = rate_e
        elif elevator_rate < -rate_e:
            elevator_rate = -rate_e
        return elevator_rate, (throttle_command - power) / tau_t

    def terms(s, elevator_command, throttle_command, with_condition, c=0.0, k=None):
        u, w, q, _x, z, theta, fuel, elevator, power = s
        if k is not None:  # the state ahead by c along k: s + c k (one tuple fewer per stage)
            u_k, w_k, q_k, _x_k, z_k, theta_k, fuel_k, elevator_k, power_k = k
            u, w, q, z, theta = u + c * u_k, w + c * w_k, q + c * q_k, z + c * z_k, theta + c * theta_k
            fuel, elevator, power = fuel + c * fuel_k, elevator + c * elevator_k, power + c * power_k
        rho, sound_speed = atmosphere(-z)
        v2 = u * u + w * w
        v = sqrt(v2)
        alpha = atan2(w, u)
        mach = v / sound_speed
        qbar = 0.5 * rho * v2
        qbar_s = qbar * s_ref
        chord_hat = chord / (2.0 * v)

        cl, cd, cm = coefficients(alpha, mach, q * chord_hat, 0.0, elevator)
        t_max = max_thrust(rho, mach)
        thrust = power * t_max if fuel > 0.0 else 0.0
        mass = zero_fuel_mass + fuel

        lift = qbar_s * cl
        drag = qbar_s * cd  # > 0: adding the two engines' zero engine-out drag would not change it
        if engine_out_drag is not None:
            drag += engine_out_drag(qbar, thrust)
        cos_a = u / v
        sin_a = w / v
        weight = mass * G0
        fx = -drag * cos_a + lift * sin_a + thrust * cos_mu - weight * sin(theta)
        fz = -drag * sin_a - lift * cos_a - thrust * sin_mu + weight * cos(theta)
        u_dot = fx / mass - q * w
        w_dot = fz / mass + q * u

        # Lift due to alpha_dot: dL/m = k_ad alpha_dot with alpha_dot = (u w_dot - w u_dot) / V^2,
        # so alpha_dot = alpha_dot(without that lift) / (1 + k_ad / V).
        k_ad = qbar_s * cl_ad * chord_hat / mass
        alpha_dot = (u * w_dot - w * u_dot) / v2 / (1.0 + k_ad / v)
        u_dot += k_ad * alpha_dot * sin_a
        w_dot -= k_ad * alpha_dot * cos_a
        moment = qbar_s * chord * (cm + cm_ad * alpha_dot * chord_hat) + thrust * e_t
        q_dot = moment / (iyy0 + diyy * fuel)

        gamma = theta - alpha
        x_dot = v * cos(gamma)
        z_dot = -v * sin(gamma)
        flow = fuel_flow(thrust, power, mach, sound_speed) if fuel_burn else 0.0

        elevator_rate, power_rate = actuator_rates(elevator, power, elevator_command, throttle_command)

        derivative = (u_dot, w_dot, q_dot, x_dot, z_dot, q, -flow, elevator_rate, power_rate)
        if not with_condition:
            return derivative
        condition = (-z, v, alpha, gamma, mach, (u * u_dot + w * w_dot) / v, -z_dot, thrust, t_max, drag, mass, flow)
        return derivative, condition

    return terms, actuators_after
