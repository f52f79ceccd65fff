"""Hypothesis strategies for hostile-setpoint flights: the package's generator
(`tecs_cosim.hostile_flights`, the same one the `hostile` campaign kind draws from with a seed)
drawing from hypothesis, so that hypothesis explores its space and shrinks a failing case."""

from __future__ import annotations

from hypothesis import assume
from hypothesis import strategies as st

from tecs_cosim import hostile_flights
from tecs_cosim.flight_properties import FlightCase


class HypothesisDraw:
    """The generator's `Draw` on a hypothesis `draw`."""

    def __init__(self, draw):
        self._draw = draw

    def floats(self, low: float, high: float) -> float:
        return self._draw(st.floats(low, high))

    def integers(self, low: int, high: int) -> int:
        return self._draw(st.integers(low, high))

    def booleans(self) -> bool:
        return self._draw(st.booleans())

    def assume(self, condition: bool) -> None:
        assume(condition)


@st.composite
def flight_cases(draw) -> FlightCase:
    """A random program or a resilience pattern (`hostile_flights.flight_case`)."""
    return hostile_flights.flight_case(HypothesisDraw(draw))
