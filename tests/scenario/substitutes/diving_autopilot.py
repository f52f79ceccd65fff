"""A substitute autopilot that flies the plant out of its valid domain, for the tests of what a host
sees when the plant refuses a step: from its first valid measurement it holds the trim elevator
plus a nose-down offset and full throttle, so that the aircraft dives until the plant refuses the
step that would take it past its Mach limit."""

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
NOSE_DOWN = 0.05  # elevator offset from the trim [rad], positive trailing edge down


class DivingAutopilot(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.altitude_setpoint, self.airspeed_setpoint = 7000.0, 168.6
        for name in MEASURED:
            setattr(self, name, 0.0)
        self.elevator_command, self.throttle_command = 0.0, 0.0
        self.trim_elevator = None
        for name in ("altitude_setpoint", "airspeed_setpoint", *MEASURED):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in ("elevator_command", "throttle_command"):
            self.register_variable(Real(name, causality=Fmi2Causality.output, initial=Fmi2Initial.exact))

    def exit_initialization_mode(self):
        self.elevator_command, self.throttle_command = self.elevator, self.throttle

    def do_step(self, current_time, step_size):
        if self.trim_elevator is None and self.true_airspeed > 10.0:
            self.trim_elevator = self.elevator
        if self.trim_elevator is not None:
            self.elevator_command, self.throttle_command = self.trim_elevator + NOSE_DOWN, 1.0
        return True
