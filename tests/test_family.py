"""The element family interface (flexwing.family) against the 2D ANCF cable's layout."""

import numpy as np
import pytest

import flexwing as fw
from flexwing.ancf.family import ANCF_CABLE_2D
from flexwing.family import ElementFamily


def test_the_cable_family_describes_the_mesh_layout():
    wing = fw.WingModel(elements=3)
    fam = wing.family
    assert fam is ANCF_CABLE_2D and ElementFamily.get("ancf-cable-2d") == fam
    n = wing.mesh.coordinates
    e = wing.mesh.straight(origin=(0.5, 0.0), angle=0.3)
    # node k's position is at arc length k l along the direction (cos, sin)
    s = np.arange(wing.mesh.nodes) * wing.mesh.element_length
    assert np.allclose(fam.component(e, "x"), 0.5 + s * np.cos(0.3))
    assert np.allclose(fam.component(e, "y"), s * np.sin(0.3))
    assert np.allclose(fam.component(e, "y'"), np.sin(0.3))
    assert e[fam.tip("y", n)] == pytest.approx(wing.outer_length * np.sin(0.3))
    assert e[fam.tip("x", n)] == pytest.approx(0.5 + wing.outer_length * np.cos(0.3))
    assert fam.nodes(n) == wing.mesh.nodes
    assert (fam.root.stop - fam.root.start) + (n - fam.free(n).start) == n
    # element j's coordinates are its two nodes', consecutive
    assert np.array_equal(e[fam.element(1)], np.concatenate([e[4:8], e[8:12]]))
    assert fam.half_bandwidth(wing.mass_band) == 2 * fam.node_size - 1
    assert np.array_equal(fam.retract(e, np.ones(n)), e + 1)


def test_an_unknown_coordinate_or_family_is_refused_by_name():
    with pytest.raises(ValueError, match="no nodal coordinate 'z'.*x, y, x', y'"):
        ANCF_CABLE_2D.index("z")
    with pytest.raises(ValueError, match="element family 'beam-3d' is not known"):
        ElementFamily.get("beam-3d")


def test_the_system_takes_its_integrated_coordinates_from_the_family():
    wing = fw.WingModel(elements=2)
    program = fw.flapping.harmonic_flapping(0.2, 1.0)
    for form, start in (("lagrange", 0), ("eliminated", ANCF_CABLE_2D.node_size)):
        system = fw.System(wing, program, formulation=form)
        assert system.integrated == slice(start, wing.mesh.coordinates)
        q, v = system.initial_state(0.0)
        assert q.size == system.size == wing.mesh.coordinates - start
