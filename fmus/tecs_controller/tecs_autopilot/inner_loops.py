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

from .schedule import InnerGains
from .tecs_core import clamp


class ThrottleLoop:
    """The throttle controller. It keeps its last command, `throttle` [1], which is what it holds
    while it cannot run and where it resumes from.

    Parameters
    ----------
    throttle : float
        The command before the first step [1].
    """

    def __init__(self, throttle: float = 0.0) -> None:
        self.integral = 0.0
        self.throttle = throttle

    def engage(self, throttle: float) -> None:
        """Start bumpless from the throttle `throttle` [1]."""
        self.integral = throttle
        self.throttle = throttle

    def resume(self, thrust_command: float, thrust: float, k_p: float) -> None:
        """After a hold: the next command continues from the held one.

        Parameters
        ----------
        thrust_command, thrust : float
            T_c and the thrust fed back [N].
        k_p : float
            Proportional gain [1/N].
        """
        self.integral = self.throttle - k_p * (thrust_command - thrust)

    def update(self, dt: float, thrust_command: float, thrust: float, gains: InnerGains) -> float:
        """One step of `dt` [s]: the throttle command [1] for T_c `thrust_command` and the thrust
        `thrust` [N], with the scheduled gains."""
        error = thrust_command - thrust
        proportional = gains.throttle_kp * error
        self.integral = clamp(self.integral + dt * gains.throttle_ki * error, -proportional, 1.0 - proportional)
        self.throttle = clamp(proportional + self.integral, 0.0, 1.0)
        return self.throttle


class PitchLoop:
    """The pitch controller with its pitch-rate damper. It keeps its last command, `elevator`
    [rad], which is what it holds while it cannot run and where it resumes from.

    Parameters
    ----------
    elevator : float
        The command before the first step [rad].
    """

    def __init__(self, elevator: float = 0.0) -> None:
        self.base = 0.0  # elevator at engagement [rad]
        self.integral = 0.0
        self.elevator = elevator

    def engage(self, elevator: float) -> None:
        """Start bumpless from the elevator `elevator` [rad]."""
        self.base, self.integral = elevator, 0.0
        self.elevator = elevator

    def resume(self, pitch_command: float, pitch: float, pitch_rate: float, gains: InnerGains) -> None:
        """After a hold: the next command continues from the held one.

        Parameters
        ----------
        pitch_command, pitch : float
            theta_c and the pitch angle fed back [rad].
        pitch_rate : float
            Pitch rate fed back [rad/s].
        gains : InnerGains
            The scheduled gains.
        """
        error = pitch_command - pitch
        self.base, self.integral = self.elevator + gains.pitch_kp * error - gains.pitch_kq * pitch_rate, 0.0

    def update(
        self, dt: float, pitch_command: float, pitch: float, pitch_rate: float, gains: InnerGains, travel: tuple
    ) -> float:
        """One step of `dt` [s]: the elevator command [rad].

        Parameters
        ----------
        dt : float
            Step [s].
        pitch_command, pitch : float
            theta_c and the pitch angle fed back [rad].
        pitch_rate : float
            Pitch rate fed back [rad/s].
        gains : InnerGains
            The scheduled gains.
        travel : tuple
            The elevator command's (low, high) [rad].
        """
        error = pitch_command - pitch
        rest = self.base - gains.pitch_kp * error + gains.pitch_kq * pitch_rate  # the command without the integral
        integral = self.integral + dt * gains.pitch_ki * error
        # elevator = rest - integral must stay within the travel
        self.integral = clamp(integral, rest - travel[1], rest - travel[0])
        self.elevator = rest - self.integral
        return self.elevator
