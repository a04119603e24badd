"""Element families: what the code outside a family's own package may know of a node layout.

A family declares its dimension and the names of a node's coordinates; the global vector
``e`` holds node 0 (the root A, on the joint) first and the tip's node last, ``node_size``
numbers each. Everything else (forces, modal analysis, statics, results, servo, steady-state
runs, plots) asks the family instead of writing offsets: node A's coordinates (the joint's
constraint rows, :attr:`ElementFamily.root`), a named coordinate at the tip, a component over
all nodes, an element's slice, the half-bandwidth of a banded matrix, and the step update
:meth:`ElementFamily.retract` (plain addition for coordinates in a vector space; a family with
rotations updates them on their manifold).

The 2D ANCF cable (:data:`flexwing.ancf.family.ANCF_CABLE_2D`) is the one family today; its
kernels (element forces, mass, constraint rows) live in :mod:`flexwing.ancf`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np


@dataclass(frozen=True)
class ElementFamily:
    """A layout of nodal coordinates; subclasses register themselves by ``name``."""

    name: ClassVar[str] = ""
    #: space dimension of the points r(s)
    dimension: ClassVar[int] = 0
    #: the names of one node's coordinates, in storage order
    node_names: ClassVar[tuple[str, ...]] = ()
    #: nodes per element (consecutive: element j holds nodes j .. j + nodes_per_element - 1)
    nodes_per_element: ClassVar[int] = 2
    registry: ClassVar[dict[str, type[ElementFamily]]] = {}

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        if cls.name:
            ElementFamily.registry[cls.name] = cls

    @property
    def node_size(self) -> int:
        return len(self.node_names)

    @property
    def root(self) -> slice:
        """Node A's coordinates: the rows that the joint constrains."""
        return slice(0, self.node_size)

    def free(self, coordinates: int) -> slice:
        """The coordinates of every node but A (the eliminated formulation's unknowns)."""
        return slice(self.node_size, coordinates)

    def nodes(self, coordinates: int) -> int:
        return coordinates // self.node_size

    def index(self, name: str) -> int:
        """Position of coordinate ``name`` within a node."""
        try:
            return self.node_names.index(name)
        except ValueError:
            raise ValueError(f"{self.name}: no nodal coordinate {name!r}; it has "
                             f"{', '.join(self.node_names)}") from None

    def tip(self, name: str, coordinates: int) -> int:
        """Index of coordinate ``name`` of the tip's node in a vector of ``coordinates``."""
        return coordinates - self.node_size + self.index(name)

    def component(self, e: np.ndarray, name: str) -> np.ndarray:
        """Coordinate ``name`` at every node (last axis of ``e``)."""
        return e[..., self.index(name)::self.node_size]

    def element(self, j: int) -> slice:
        """Element ``j``'s coordinates in the global vector (its nodes are consecutive)."""
        return slice(self.node_size * j, self.node_size * (j + self.nodes_per_element))

    @staticmethod
    def half_bandwidth(banded: np.ndarray) -> int:
        """The half-bandwidth of a banded matrix stored as ``(n, 2 band + 1)`` rows."""
        return (banded.shape[-1] - 1) // 2

    def retract(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """The configuration ``q`` moved by the increment ``dq``."""
        return q + dq

    @classmethod
    def get(cls, name: str) -> ElementFamily:
        try:
            return cls.registry[name]()
        except KeyError:
            raise ValueError(f"element family {name!r} is not known; allowed: "
                             f"{', '.join(sorted(cls.registry))}") from None
