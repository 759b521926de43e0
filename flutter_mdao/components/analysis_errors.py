"""How the components hand the numerics' domain errors to OpenMDAO's solvers."""

from __future__ import annotations

from contextlib import contextmanager

import openmdao.api as om

from flutter_mdao.errors import MachLimitError


@contextmanager
def mach_limit_as_analysis_error(where: str = ""):
    """Re-raise a :class:`MachLimitError` as ``om.AnalysisError`` from it.

    OpenMDAO's solvers and drivers handle an AnalysisError (a DOE case is recorded as failed, a trim's
    retreat halves its step) and pass its cause on, where ``is_mach_limit`` finds it (status
    "mach_limit"). ``where`` (e.g. "at Ω = 80 rad/s") goes into the message.
    """
    try:
        yield
    except MachLimitError as exc:
        raise om.AnalysisError(f"tip Mach limit{' ' + where if where else ''}: {exc}") from exc
