"""A substitute plant for the swappability test: a point-mass longitudinal model in wind axes with
a pitch degree of freedom, written independently of citation_plant (simplified coefficients, no
stall, no Mach effects, explicit Euler on 5 ms substeps). It meets the Aircraft3DoF contract's
inputs and the outputs the autopilot and the setpoint source read, and starts trimmed."""

import math

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real

G, RHO0 = 9.80665, 1.225
S, CHORD, IYY = 30.0, 2.0, 32000.0
CL_ALPHA, ALPHA0, CD0, K = 5.0, -0.02, 0.022, 0.047
CM0, CM_ALPHA, CM_Q, CM_DE = 0.03, -0.6, -15.0, -1.2
T0, TAU_ENGINE, TAU_SERVO = 22000.0, 1.5, 0.05
OUTPUTS = (
    "altitude",
    "true_airspeed",
    "flight_path_angle",
    "airspeed_rate",
    "pitch_angle",
    "pitch_rate",
    "mach",
    "mass",
    "thrust",
    "max_thrust",
    "elevator",
    "throttle",
)


def density(h):
    t = 288.15 - 0.0065 * min(h, 11000.0)
    return RHO0 * (t / 288.15) ** 4.256


class PointMassPlant(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.initial_altitude, self.initial_airspeed, self.initial_mass = 7000.0, 168.6, 6000.0
        self.fuel_burn = False
        self.elevator_command, self.throttle_command = 0.0, 0.5
        for name in ("initial_altitude", "initial_airspeed", "initial_mass"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(
            Boolean("fuel_burn", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        )
        self._trim()
        for name in ("elevator_command", "throttle_command"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in OUTPUTS:
            self.register_variable(
                Real(name, causality=Fmi2Causality.output, initial=Fmi2Initial.exact, getter=lambda n=name: self.out[n])
            )

    def _trim(self):
        h, v, m = self.initial_altitude, self.initial_airspeed, self.initial_mass
        qs = 0.5 * density(h) * v * v * S
        cl = m * G / qs
        alpha = cl / CL_ALPHA + ALPHA0
        elevator = -(CM0 + CM_ALPHA * alpha) / CM_DE
        thrust = qs * (CD0 + K * cl * cl)
        self.x = [v, 0.0, h, alpha, 0.0, thrust / self._tmax(h), elevator]  # V, gamma, h, theta, q, power, de
        self.elevator_command, self.throttle_command = elevator, self.x[5]
        self._outputs(0.0)

    def _tmax(self, h):
        return T0 * (density(h) / RHO0) ** 0.8

    def _rates(self, x, de_c, dt_c):
        v, gamma, h, theta, q, power, de = x
        m = self.initial_mass
        alpha = theta - gamma
        qbar_s = 0.5 * density(h) * v * v * S
        cl = CL_ALPHA * (alpha - ALPHA0)
        lift, drag = qbar_s * cl, qbar_s * (CD0 + K * cl * cl)
        thrust = power * self._tmax(h)
        v_dot = (thrust * math.cos(alpha) - drag) / m - G * math.sin(gamma)
        gamma_dot = (lift + thrust * math.sin(alpha) - m * G * math.cos(gamma)) / (m * v)
        moment = qbar_s * CHORD * (CM0 + CM_ALPHA * alpha + CM_Q * q * CHORD / (2 * v) + CM_DE * de)
        return [
            v_dot,
            gamma_dot,
            v * math.sin(gamma),
            q,
            moment / IYY,
            (dt_c - power) / TAU_ENGINE,
            (de_c - de) / TAU_SERVO,
        ], thrust

    def _outputs(self, v_dot):
        v, gamma, h, theta, q, power, de = self.x
        self.out = {
            "altitude": h,
            "true_airspeed": v,
            "flight_path_angle": gamma,
            "airspeed_rate": v_dot,
            "pitch_angle": theta,
            "pitch_rate": q,
            "mach": v / 320.0,
            "mass": self.initial_mass,
            "thrust": power * self._tmax(h),
            "max_thrust": self._tmax(h),
            "elevator": de,
            "throttle": power,
        }

    def exit_initialization_mode(self):
        self._trim()

    def do_step(self, current_time, step_size):
        n = max(1, round(step_size / 0.005))
        de_c = min(max(self.elevator_command, -0.35), 0.26)
        dt_c = min(max(self.throttle_command, 0.0), 1.0)
        for _ in range(n):
            rates, _ = self._rates(self.x, de_c, dt_c)
            self.x = [a + step_size / n * b for a, b in zip(self.x, rates)]
        self._outputs(self._rates(self.x, de_c, dt_c)[0][0])
        return True
