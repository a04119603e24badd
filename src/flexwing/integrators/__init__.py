"""Time integrators behind one interface (``Integrator.registry``), see :mod:`.methods`.

:class:`Integrator` (:mod:`.base`) holds settings; the run's state is explicit
(:meth:`Integrator.start`); the compiled step loops live in :mod:`._explicit`,
:mod:`._sdirk` and :mod:`._radau` and share :mod:`._common`; tableaux are data
(:mod:`.tableau`). :mod:`.run` is the one run driver.
"""

from ._common import STATS_FIELDS, STATUS_TEXT
from .base import Integrator, SimulationError, Trajectory
from .methods import DEFAULT
from .run import Run, integrate

__all__ = ["DEFAULT", "STATS_FIELDS", "STATUS_TEXT", "Integrator", "Run",
           "SimulationError", "Trajectory", "integrate"]
