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
# Longest RK4 substep [s]: one substep per 0.02 s communication step. Against a 1 ms reference
# over the four scenarios it moves the altitude by at most 8e-7 m and the airspeed by 7e-8 m/s
# (benchmarks/integration_error.py; the plant README has the table).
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
        self._terms, self._actuator_rates = _terms_function(data, zero_fuel_mass, fuel_burn)

    def derivative(self, s, elevator_command: float, throttle_command: float) -> tuple:
        """State derivative at state `s` for commands within their limits."""
        return self._terms(s, elevator_command, throttle_command, False)

    def evaluate(self, s, elevator_command: float, throttle_command: float) -> tuple:
        """State derivative and flight condition at state `s` for commands within their limits."""
        derivative, terms = self._terms(s, elevator_command, throttle_command, True)
        return derivative, _new(FlightCondition, terms)

    def step(self, s, dt: float, elevator_command: float, throttle_command: float, start_derivative=None) -> list:
        """Advance the state by `dt` [s] with classical RK4 on equal substeps of at most
        `MAX_SUBSTEP` (0.02 s).

        The commands are held over the step (zero-order hold) and must be within their limits.
        `start_derivative`, the derivative at `s` for any commands (the caller evaluated it for the
        outputs), spares the first stage's evaluation: only the actuator rates depend on the
        commands, and they are recomputed.
        """
        n = max(1, math.ceil(dt / MAX_SUBSTEP - 1e-9))
        h = dt / n
        half = 0.5 * h
        sixth = h / 6.0
        terms = self._terms
        de, dt_ = elevator_command, throttle_command
        for i in range(n):
            if i == 0 and start_derivative is not None:
                k1 = (*start_derivative[:7], *self._actuator_rates(s[7], s[8], de, dt_))
            else:
                k1 = terms(s, de, dt_, False)
            k2 = terms(s, de, dt_, False, half, k1)  # at the stage's state s + h/2 k1
            k3 = terms(s, de, dt_, False, half, k2)
            k4 = terms(s, de, dt_, False, h, k3)
            s = _rk4_update(s, sixth, k1, k2, k3, k4)
        return list(s)


# The RK4 combination's state arithmetic, written out per state component: a list comprehension
# over zip costs three times as much for nine components. Same operations in the same order.
def _rk4_update(s, sixth: float, a, b, c, d) -> tuple:
    """The RK4 combination s + h/6 (a + d + 2 (b + c)) of the four stage derivatives; `sixth` is
    h/6 [s]."""
    s0, s1, s2, s3, s4, s5, s6, s7, s8 = s
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = a
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = b
    c0, c1, c2, c3, c4, c5, c6, c7, c8 = c
    d0, d1, d2, d3, d4, d5, d6, d7, d8 = d
    return (
        s0 + sixth * (a0 + d0 + 2.0 * (b0 + c0)),
        s1 + sixth * (a1 + d1 + 2.0 * (b1 + c1)),
        s2 + sixth * (a2 + d2 + 2.0 * (b2 + c2)),
        s3 + sixth * (a3 + d3 + 2.0 * (b3 + c3)),
        s4 + sixth * (a4 + d4 + 2.0 * (b4 + c4)),
        s5 + sixth * (a5 + d5 + 2.0 * (b5 + c5)),
        s6 + sixth * (a6 + d6 + 2.0 * (b6 + c6)),
        s7 + sixth * (a7 + d7 + 2.0 * (b7 + c7)),
        s8 + sixth * (a8 + d8 + 2.0 * (b8 + c8)),
    )


def _terms_function(data: AircraftData, zero_fuel_mass: float, fuel_burn: bool):  # noqa: PLR0915
    """Build the right-hand side with the aircraft's constants bound (it runs 4 times per 0.02 s step).

    `terms(s, elevator_command, throttle_command, with_condition)` returns the derivative, or the
    derivative and the raw fields of a FlightCondition when `with_condition` is true;
    `terms(s, elevator_command, throttle_command, False, c, k)` the derivative at the state s + c k
    (an RK4 stage's, c [s]), each component s_i + c k_i as the stage would form it (the position x,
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

    return terms, actuator_rates
