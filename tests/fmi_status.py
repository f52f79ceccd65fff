"""The FMI status of one call, fmi2OK and fmi2Warning included (fmpy raises only above a warning)."""

from __future__ import annotations

from fmpy.fmi1 import FMICallException

STATUS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")


def status(slave, method: str, *args, **kwargs) -> str:
    """Call `slave.<method>(*args, **kwargs)` (an fmpy FMU2Slave) and return the status of the last
    FMI function it called, by name ("OK", "WARNING", "DISCARD", "ERROR", "FATAL")."""
    calls: list[str] = []
    slave.fmiCallLogger = calls.append
    try:
        getattr(slave, method)(*args, **kwargs)
    except FMICallException as error:
        return STATUS[error.status]
    finally:
        slave.fmiCallLogger = None
    return calls[-1].rsplit(" -> ", 1)[1]
