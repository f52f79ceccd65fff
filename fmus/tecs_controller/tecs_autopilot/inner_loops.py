"""Aircraft-dependent inner loops with scheduled gains (paper, Fig. 2 right).

- Throttle controller: thrust command to throttle with thrust feedback,
  throttle_c = I + K_P (T_c - T), dI/dt = K_I (T_c - T). A PI: the designed derivative gain is
  zero (the engine is a first-order lag whose pole the PI's zero cancels).
- Pitch controller: pitch command to elevator with pitch-rate damping,
  elevator_c = elevator_0 - [K_P (theta_c - theta) + I] + K_q q,  dI/dt = K_I (theta_c - theta)
  (elevator trailing edge down pitches the nose down, hence the minus sign).

Both integrators are clamped so the command stays within its travel (no wind-up).
"""

from __future__ import annotations

from .tecs_core import clamp


class ThrottleLoop:
    def __init__(self) -> None:
        self.integral = 0.0

    def engage(self, throttle: float) -> None:
        self.integral = throttle

    def resume(self, throttle: float, thrust_command: float, thrust: float, k_p: float) -> None:
        """After a hold: the next command continues from `throttle`."""
        self.integral = throttle - k_p * (thrust_command - thrust)

    def update(self, dt: float, thrust_command: float, thrust: float, k_p: float, k_i: float) -> float:
        error = thrust_command - thrust
        proportional = k_p * error
        self.integral = clamp(self.integral + dt * k_i * error, -proportional, 1.0 - proportional)
        return clamp(proportional + self.integral, 0.0, 1.0)


class PitchLoop:
    def __init__(self) -> None:
        self.base = 0.0  # elevator at engagement [rad]
        self.integral = 0.0

    def engage(self, elevator: float) -> None:
        self.base, self.integral = elevator, 0.0

    def resume(
        self, elevator: float, pitch_command: float, pitch: float, pitch_rate: float, k_p: float, k_q: float
    ) -> None:
        """After a hold: the next command continues from `elevator`."""
        self.base, self.integral = elevator + k_p * (pitch_command - pitch) - k_q * pitch_rate, 0.0

    def update(
        self,
        dt: float,
        pitch_command: float,
        pitch: float,
        pitch_rate: float,
        k_p: float,
        k_i: float,
        k_q: float,
        travel: tuple[float, float],
    ) -> float:
        error = pitch_command - pitch
        rest = self.base - k_p * error + k_q * pitch_rate  # the command without the integral
        integral = self.integral + dt * k_i * error
        # elevator = rest - integral must stay within the travel
        self.integral = clamp(integral, rest - travel[1], rest - travel[0])
        return rest - self.integral
