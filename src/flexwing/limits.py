"""The largest sizes a configuration may ask for, and why (no numba or pydantic here).

They are sized for the machine flexwing is run on, a workstation or laptop with 8 to 16 GiB
of memory and a few cores, and checked when the configuration is validated, before anything
is allocated:

* ``mesh.elements <= MAX_ELEMENTS``: the modal analysis (of every run: f1 sets the flapping
  frequency) solves a dense eigenproblem of the ``4 (n_e + 1)`` nodal coordinates, and a run
  steps through bending modes whose count, and axial modes whose stiffness, grow with n_e.
  Measured on 2 shared cores: the modes of 50, 100, 200, 400 elements take 2.2, 6.2, 15,
  53 s; Model 1's 6 s run at 100 elements takes 7.7 s warm (4.7 s integrating, 40 elements
  1.6 s), its first run at a new mesh size about 2 minutes more (the kernels compile for
  it). 200 elements are 5 times the 40 at which Model R's tip is converged to 1e-3 m
  (README); at 2000 a run held 3.7 GB after 90 s and the modes gave nothing in 300 s.
* ``aero.strips <= MAX_STRIPS``: each strip is evaluated at every force evaluation (about
  0.2 us each: an acceleration of Model 1 costs 4.8 us with 14 strips on the outer wing,
  2.1 us without air, README) and stored at every sample (``normal_load``); 1000 strips are 50 times the
  default 20, at which Model 1's mean thrust is within 0.3 % of 40 strips.
* a sweep's points (the product of its ``--vary`` counts) ``<= MAX_POINTS``: each is
  validated and kept as a configuration before the first runs (about 1 ms and 8 kB each:
  100 s and 0.8 GB at the bound) and each runs for 0.2 s to minutes (100 000 points of
  Model 1 at 0.2 s are 3 hours on 2 cores).
* the samples ``t_end / output_interval + 1`` times the memory of one sample
  (:func:`sample_bytes`: the nodal coordinates and velocities, held about three times over
  between the integrator's buffers, the trajectory and the result, the points' and the
  scalar series, and with air the strips' loads) at most ``MEMORY_BUDGET`` (4 GiB, a quarter
  of a 16 GiB machine), and never more than ``MAX_SAMPLES``.
"""

from __future__ import annotations

import math

from .ancf.family import ANCF_CABLE_2D

MAX_ELEMENTS = 200
MAX_STRIPS = 1000
MEMORY_BUDGET = 4 * 2**30
#: Most output samples of any run, whatever its size (a cap of its own: the budget binds first
#: at every mesh, 3.6 million samples at 1 element).
MAX_SAMPLES = 10_000_000
MAX_POINTS = 100_000

_WHY_ELEMENTS = ("the dense modal analysis of every run takes 15 s at 200 elements on 2 cores "
                 "and grows faster than n_e^1.5; Model R's tip converges by 40")
_WHY_STRIPS = ("each strip is evaluated at every force evaluation and stored at every sample; "
               "Model 1's mean thrust converges by 40")


def coordinates(elements: int) -> int:
    """The nodal coordinates of a wing of ``elements`` elements of today's one element family
    (:data:`flexwing.ancf.family.ANCF_CABLE_2D`)."""
    return ANCF_CABLE_2D.node_size * (int(elements) + 1)


def sample_bytes(elements: int, strips: int = 0) -> int:
    """Estimated bytes of one output sample of a run (see the module docstring)."""
    n = coordinates(elements)
    air = n + 4 * int(strips) if strips else 0  # accelerations and the strips' loads
    return 8 * (6 * n + 100 + air)


def max_samples(elements: int, strips: int = 0) -> int:
    """The most output samples a run of this size may ask for."""
    return int(min(MAX_SAMPLES, MEMORY_BUDGET // sample_bytes(elements, strips)))


def samples_problem(samples: float, elements: int, strips: int = 0) -> str | None:
    """Why ``samples`` output samples are too many for this size (None: they fit)."""
    most = max_samples(elements, strips)
    if not samples > most:
        return None
    need = samples * sample_bytes(elements, strips)
    size = f"mesh.elements = {elements}" + (f", aero.strips = {strips}" if strips else "")
    return (f"simulation.t_end / simulation.output_interval = {samples:.4g} samples: with "
            f"{size} the result would take about {need / 2**30:.3g} GiB, more than the "
            f"{MEMORY_BUDGET / 2**30:g} GiB allowed; allowed: at most {most:,} samples "
            "(choose a larger simulation.output_interval or a shorter simulation.t_end)")


def points_problem(counts) -> str | None:
    """Why a sweep of ``counts`` values per varied key has too many points (None: it fits)."""
    counts = [int(c) for c in counts]
    total = math.prod(counts)
    if total <= MAX_POINTS:
        return None
    grid = " x ".join(map(str, counts))
    return (f"--vary: {total:,} points ({grid}), more than the {MAX_POINTS:,} allowed (each is "
            "validated before the first runs, about 1 ms and 8 kB, and runs for 0.2 s to "
            "minutes); vary fewer values, or split the sweep")


def _size_problem(value, least: int, most: int, why: str) -> str | None:
    """Why a number ``value`` is above ``most`` (None: it is not, or is no number: the schema
    says so)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value > most:
        return f"must be an integer from {least} to {most} ({why})"
    return None


def elements_problem(elements) -> str | None:
    """Why ``mesh.elements`` is too large (None: it is not)."""
    return _size_problem(elements, 1, MAX_ELEMENTS, _WHY_ELEMENTS)


def strips_problem(strips) -> str | None:
    """Why ``aero.strips`` is too large (None: it is not)."""
    return _size_problem(strips, 2, MAX_STRIPS, _WHY_STRIPS)


#: Where an allocation fails -> the size that most likely asked for it (innermost module first).
_SIZE_OF_MODULE = (
    ("flexwing.forces.aero", "aero.strips"),
    ("flexwing.aero", "aero.strips"),
    ("flexwing.integrators", "simulation.t_end / simulation.output_interval (the samples)"),
    ("flexwing.results", "simulation.t_end / simulation.output_interval (the samples)"),
    ("flexwing.io", "simulation.t_end / simulation.output_interval (the samples)"),
    ("flexwing.sweep", "the number of --vary points"),
    ("flexwing", "mesh.elements"),
)


def out_of_memory(exc: MemoryError) -> str:
    """The message of a :class:`MemoryError`: the size that most likely caused it (from the
    module of the innermost flexwing frame of its traceback) and the limits."""
    key = None
    tb = exc.__traceback__
    while tb is not None:
        module = str(tb.tb_frame.f_globals.get("__name__", ""))
        found = next((k for m, k in _SIZE_OF_MODULE if module == m or module.startswith(m + ".")),
                     None)
        key = found or key
        tb = tb.tb_next
    likely = (f"the likely key is {key}" if key else "the likely keys are mesh.elements, "
              "aero.strips and simulation.t_end / simulation.output_interval (the samples)")
    detail = str(exc).strip()
    return (f"out of memory{f' ({detail})' if detail else ''}: the run is too large for this "
            f"machine; {likely}: make it smaller (the sizes allowed: mesh.elements <= "
            f"{MAX_ELEMENTS}, aero.strips <= {MAX_STRIPS}, results of at most "
            f"{MEMORY_BUDGET / 2**30:g} GiB)")
