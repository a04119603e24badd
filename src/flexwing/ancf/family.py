"""The 2D ANCF cable as an element family (:class:`flexwing.family.ElementFamily`).

Node ``k`` holds ``[x, y, dx/ds, dy/ds]`` (:mod:`.mesh`); its element kernels are
:mod:`.element`, its banded storage :mod:`.banded`.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..family import ElementFamily


@dataclass(frozen=True)
class AncfCable2D(ElementFamily):
    """Gerstmayr's planar ANCF cable: positions and slopes, cubic Hermite interpolation."""

    name = "ancf-cable-2d"
    dimension = 2
    node_names = ("x", "y", "x'", "y'")


#: The family of every wing today.
ANCF_CABLE_2D = AncfCable2D()
