"""Mapped hex mesh: conformity, named sets, morphing, positive Jacobians on the thin wall."""

import numpy as np
import pytest

from flutter_mdao.case import load_case
from flutter_mdao.errors import NotAvailableError
from flutter_mdao.geometry.sections import section_properties, section_shape
from flutter_mdao.structure.mesh import GEOMETRY, _reference_gradients, blade_mesh, wing_mesh
from flutter_mdao.structure.solid import _quadrature, assemble


def _volume(mesh):
    return _quadrature(mesh.geometry).wdet.sum()


def test_straight_strip_volume_and_sets():
    case = load_case("uniform_beam", overrides={"mesh.n_span": 6, "mesh.n_chord": 2})
    m = blade_mesh(case)
    assert _volume(m) == pytest.approx(1.0 * 0.01 * 0.01, rel=1e-12)
    assert np.allclose(m.nodes[m.sets["root"], 0], 0.0)
    assert np.allclose(m.nodes[m.sets["tip"], 0], 1.0)
    assert np.allclose(m.nodes[m.sets["upper"], 2], 0.005)
    # 20-node serendipity nodes: lattice points (13 x 5 x 3) with at most one odd index
    assert len(m.nodes) == 7 * 3 * 2 + (6 * 3 * 2 + 7 * 2 * 2 + 7 * 3 * 1)
    assert m.elements.shape == (6 * 2 * 1, 20)
    assert set(m.sets["interface"]) <= set(m.sets["upper"])


def test_thin_wall_conformal_and_positive_jacobians():
    """NACA 8-H-12, 3.14 mm wall: no duplicate nodes, det J > 0 at every Gauss point (LE fold, TE)."""
    case = load_case("wang2020_ar18", overrides={"mesh.n_span": 4, "mesh.n_tip": 2, "mesh.n_chord": 12})
    m = blade_mesh(case)
    key = np.rint(m.nodes / 1e-9).astype(np.int64)
    assert len(np.unique(key, axis=0)) == len(m.nodes)
    q = _quadrature(m.geometry)
    assert q.wdet.min() > 0
    # section area from the mesh: root-station slab of the inboard segment vs the section integral
    shape = section_shape(case.section, case.blade.chord)
    area = section_properties(shape, case.blade.chord, n=2000)["area"]
    g = case.blade
    vol_inner = (g.radius - g.tip.length - g.hub_length) * area
    vol_tip = g.tip.length * np.cos(np.radians(g.tip.sweep_deg)) * area   # sheared tip
    assert _volume(m) == pytest.approx(vol_inner + vol_tip, rel=3e-3)


@pytest.mark.parametrize("n_chord", [4, 6, 8])
def test_thin_wall_elements_are_not_folded_inside(n_chord):
    """det J > 0 on an 11³ grid inside every element, not only at its Gauss points: the inner edge
    of the lower leading-edge element had its parameter midpoint at 14–19 % of its arc (the wall is
    thicker than the LE radius) and was inverted inside for n_chord = 4–9 (at a Gauss point for 5)."""
    case = load_case("wang2020_ar18", overrides={"mesh.n_span": 1, "mesh.n_tip": 1,
                                                 "mesh.n_chord": n_chord})
    m = blade_mesh(case)
    X = np.stack(np.meshgrid(*[np.linspace(0.05, 0.95, 11)] * 3, indexing="ij")).reshape(3, -1)
    _, dG = _reference_gradients(GEOMETRY, X)
    det = np.linalg.det(np.einsum("eka,krq->eqar", m.geometry, dG))
    assert det.min() > 0


def test_thin_wall_mesh_carries_rigid_motions_exactly():
    """K_e u = 0 for rigid rotations: the element geometry stays in the 20-node field's space (a
    midpoint moved on the inner surface alone gave |K u| = 6e-3 ‖K‖ ‖u‖ and a lag mode 7× too high)."""
    case = load_case("wang2020_ar18", overrides={"mesh.n_span": 2, "mesh.n_tip": 1, "mesh.n_chord": 6})
    m = blade_mesh(case)
    K = assemble(m, case.material).K_e
    for w in np.eye(3):
        u = np.cross(w, m.nodes).ravel()
        assert np.abs(K @ u).max() < 1e-12 * abs(K).max() * np.abs(u).max()


def test_mesh_morphs_smoothly_with_sweep():
    base = {"mesh.n_span": 4, "mesh.n_tip": 2, "mesh.n_chord": 2}
    m0 = blade_mesh(load_case("epps_chandra", overrides={**base, "blade.tip.sweep_deg": 30.0}))
    m1 = blade_mesh(load_case("epps_chandra", overrides={**base, "blade.tip.sweep_deg": 30.01}))
    m2 = blade_mesh(load_case("epps_chandra", overrides={**base, "blade.tip.sweep_deg": 30.02}))
    assert np.array_equal(m0.elements, m1.elements)
    d1, d2 = m1.nodes - m0.nodes, m2.nodes - m1.nodes
    assert np.abs(d2 - d1).max() < 1e-3 * np.abs(d1).max()        # smooth (second difference tiny)
    inner = m0.nodes[:, 0] < 1.016 - 0.1524 - 1e-9
    assert np.abs(d1[inner]).max() == 0.0                         # only the tip moves


def test_wing_mesh_volume():
    case = load_case("agard445", overrides={"mesh.n_span": 4, "mesh.n_chord": 6})
    m = wing_mesh(case)
    w = case.wing
    shape = section_shape(case.section, 1.0)
    a = section_properties(shape, 1.0, n=2000)["area"]
    # area ∝ c²: ∫ a c(η)² b dη over a linear taper
    cr, ct = w.root_chord, w.tip_chord
    expect = a * w.semispan * (cr**2 + cr * ct + ct**2) / 3
    assert _volume(m) == pytest.approx(expect, rel=5e-3)


def test_dspar_not_meshed_says_so():
    case = load_case("wang2020_ar18", overrides={"section.dspar_web_xc": 0.3})
    with pytest.raises(NotAvailableError, match="D-spar"):
        blade_mesh(case)
