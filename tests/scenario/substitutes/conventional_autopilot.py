"""A substitute autopilot for the swappability test: a conventional SISO pair, written for the test
and independent of tecs_autopilot. Altitude hold on the elevator (altitude and vertical-speed
feedback to a pitch command, pitch and pitch-rate feedback to the elevator) and an autothrottle
(PI on the airspeed error with acceleration damping). It engages on its first valid measurement."""

import math

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Real

MEASURED = (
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
K_H, K_HDOT = 0.002, 0.012  # pitch command per m of altitude error [rad/m], per m/s of climb rate
K_THETA, K_Q = 0.6, 0.11  # elevator per rad of pitch error, per rad/s of pitch rate
K_V, K_VI, K_VDOT = 0.05, 0.004, 0.15  # throttle per m/s, per m, per m/s2


class ConventionalAutopilot(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.altitude_setpoint, self.airspeed_setpoint = 7000.0, 168.6
        for name in MEASURED:
            setattr(self, name, 0.0)
        self.elevator_command, self.throttle_command = 0.0, 0.0
        self.engaged = False
        for name in ("altitude_setpoint", "airspeed_setpoint", *MEASURED):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in ("elevator_command", "throttle_command"):
            self.register_variable(Real(name, causality=Fmi2Causality.output, initial=Fmi2Initial.exact))

    def _engage(self):
        self.theta0, self.elevator0, self.throttle0 = self.pitch_angle, self.elevator, self.throttle
        self.speed_integral = 0.0
        self.engaged = True

    def exit_initialization_mode(self):
        if self.true_airspeed > 10.0:
            self._engage()
            self.elevator_command, self.throttle_command = self.elevator, self.throttle

    def do_step(self, current_time, step_size):
        if not (self.true_airspeed > 10.0 and all(math.isfinite(getattr(self, n)) for n in MEASURED)):
            return True  # hold
        if not self.engaged:
            self._engage()
        climb_rate = self.true_airspeed * math.sin(self.flight_path_angle)
        theta_c = self.theta0 + K_H * (self.altitude_setpoint - self.altitude) - K_HDOT * climb_rate
        elevator = self.elevator0 + K_THETA * (self.pitch_angle - theta_c) + K_Q * self.pitch_rate
        error = self.airspeed_setpoint - self.true_airspeed
        self.speed_integral += error * step_size
        throttle = self.throttle0 + K_V * error + K_VI * self.speed_integral - K_VDOT * self.airspeed_rate
        self.elevator_command = min(max(elevator, -0.35), 0.26)
        self.throttle_command = min(max(throttle, 0.0), 1.0)
        return True
