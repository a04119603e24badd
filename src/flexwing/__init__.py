"""flexwing: flexible flapping wings with 2D ANCF beams (Silva & Bueno, Drones 2024)."""

__version__ = "0.1.0"

# numba's cache in a folder per version of the kernel sources (never stale), set before the
# kernel modules below are imported and decorated, and restored after them
from . import _numba_cache  # noqa: E402

_numba_cache_previous = _numba_cache.configure(__path__[0])

from . import flapping  # noqa: E402
from .config import Config, ConfigError, load_config, preset_names  # noqa: E402
from .equations import Formulation, System  # noqa: E402
from .forces.aero import AeroModel  # noqa: E402
from .forces.damping import DampingModel  # noqa: E402
from .forces.loads import Gravity  # noqa: E402
from .integrators import Integrator, SimulationError, integrate  # noqa: E402
from .modal import Modes, cantilever_frequencies, first_bending_frequency, modal_analysis  # noqa: E402
from .simulation import simulate  # noqa: E402
from .wing import POINTS, ElasticModel, PointMass, WingModel  # noqa: E402

_numba_cache.restore(_numba_cache_previous)
del _numba_cache_previous

#: Names imported on first use (module ``__getattr__``): the result files need xarray and
#: h5netcdf, which a run that writes no file does not (a lean start).
_LAZY = {"ResultFileError": "io", "load": "io", "save": "io"}

__all__ = [
    "AeroModel",
    "Config",
    "ConfigError",
    "DampingModel",
    "ElasticModel",
    "Formulation",
    "Gravity",
    "Integrator",
    "Modes",
    "POINTS",
    "PointMass",
    "ResultFileError",
    "SimulationError",
    "System",
    "WingModel",
    "__version__",
    "cantilever_frequencies",
    "first_bending_frequency",
    "flapping",
    "integrate",
    "load",
    "load_config",
    "modal_analysis",
    "preset_names",
    "save",
    "simulate",
]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'flexwing' has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value  # once: later lookups do not come here
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
