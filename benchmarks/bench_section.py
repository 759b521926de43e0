"""Section properties (structure/section.py) against sectionproperties (Robbie van Leeuwen), same geometry.

Both solve the Saint-Venant warping problem by finite elements: ours on the mapped section lattice
(P2 triangles on the patch map, curved edges), sectionproperties on a `triangle` Delaunay mesh of a
polygon (P2 triangles, straight edges). The geometry handed to sectionproperties is the same patch
sampled finely: the outer contour (t = 0) and, for the thin wall, the hollow cell's boundary (the
inner surface t = 1 between the points where the two skins meet aft).

Rows: the Epps & Chandra strip (J against the exact series as well) and the seed blade's thin-wall
NACA 8-H-12 (J, Trefftz shear centre). For each: ours at the case default (128 × 4) and at 4× the
contour resolution, the peer at two resolutions (the strip: two triangle areas; the thin wall: 1000
and 4000 polygon points per contour, which drive its mesh); wall times include meshing, assembly and
solve (ours: lattice, mesh, solve; the peer: mesh generation, geometric and warping analyses).
Both converge from above (Galerkin); the peer's thin-wall J falls as 1/n with the polygon points
(2.7092, 2.7058, 2.7041, 2.7030, 2.7026 e-7 at 500…8000), ours as h (2.7027, 2.7015, 2.7014 e-7 at
128, 512, 1024 per surface); extrapolated, the two limits agree to about 3e-4.

Last line, machine-readable: ``j_ours=… j_peer=… j_diff=… xs_diff=… ours_s=… peer_s=… ratio=…`` for
the thin wall, ours at the default against the peer at 4000 points (comparable accuracy).
"""

from __future__ import annotations

import time

import numpy as np

from flutter_mdao.case import load_case
from flutter_mdao.geometry.sections import section_shape
from flutter_mdao.structure.beam_props import rectangle_torsion_constant
from flutter_mdao.structure.mesh import _half_cosine_contour, _wall_closure
from flutter_mdao.structure.section import section_fe_properties


def peer(outer: np.ndarray, hole: np.ndarray | None, mesh_size: float):
    """sectionproperties on a polygon (m): (J, Trefftz shear centre (x, z), n_nodes, seconds)."""
    from sectionproperties.analysis.section import Section
    from sectionproperties.pre.geometry import Geometry
    from shapely import Polygon

    t0 = time.perf_counter()
    geom = Geometry(Polygon(outer, holes=None if hole is None else [hole]))
    geom.create_mesh(mesh_sizes=[mesh_size])
    sec = Section(geom)
    sec.calculate_geometric_properties()
    sec.calculate_warping_properties()
    dt = time.perf_counter() - t0
    return sec.get_j(), np.array(sec.get_sc_t()), len(sec.mesh["vertices"]), dt


def ours(case, n_chord: int, n_thickness: int):
    """Our case path: (J, shear centre (x, z) in m, n_nodes, seconds)."""
    c = case.blade.chord
    t0 = time.perf_counter()
    p = section_fe_properties(case.section, case.material, c, n_chord, n_thickness)
    dt = time.perf_counter() - t0
    return p.torsion_constant, np.array([p.shear_centre_xc * c, p.shear_centre_z]), p.n_nodes, dt


def thin_wall_polygon(case, n: int = 4000):
    """Outer contour and hollow-cell boundary of a thin-wall case section, m."""
    c = case.blade.chord
    patch = section_shape(case.section, c).patches[0]
    s = _half_cosine_contour(np.linspace(0.0, 1.0, n + 1))[:-1]
    x, z = patch(s, np.zeros_like(s))
    u = _wall_closure(patch)
    si = np.linspace(u, 1.0 - u, n)[1:-1]
    xi, zi = patch(si, np.ones_like(si))
    return np.c_[x, z] * c, np.c_[xi, zi] * c


def line(name, j, xs, n, dt, ref=None):
    extra = "" if ref is None else f"  J/J_series-1={j / ref - 1:+.2e}"
    print(f"{name:34s} J={j:.6e}  sc=({xs[0]:.6f}, {xs[1]:.6f}) m  nodes={n:6d}  {dt:6.3f} s{extra}",
          flush=True)


def main() -> None:
    strip = load_case("epps_chandra")
    w, t = strip.blade.chord, strip.section.thickness
    ref = rectangle_torsion_constant(w, t)
    print(f"== Epps & Chandra strip {w * 1e3:.1f} x {t * 1e3:.1f} mm, series J = {ref:.6e}")
    box = np.array([[0, -t / 2], [w, -t / 2], [w, t / 2], [0, t / 2]])
    for nc, nt in ((128, 4), (512, 8)):
        line(f"ours {nc} x {nt}", *ours(strip, nc, nt), ref=ref)
    for h in (t**2 / 8, t**2 / 32):
        line(f"sectionproperties h_area={h:.2e}", *peer(box, None, h), ref=ref)

    wang = load_case("wang2020_ar18")
    print("== wang2020 AR 18.07 thin-wall NACA 8-H-12 (uniform 3.1435 mm wall)")
    j0, x0, n0, t0 = ours(wang, 128, 4)
    line("ours 128 x 4 (case default)", j0, x0, n0, t0)
    line("ours 512 x 8", *ours(wang, 512, 8))
    for n in (1000, 4000):   # the polygon's sampling sets the peer's mesh (boundary-driven)
        outer, hole = thin_wall_polygon(wang, n)
        jp, xp, n_p, tp = peer(outer, hole, 1e-6)
        line(f"sectionproperties polygon {n} pts", jp, xp, n_p, tp)
    print(f"j_ours={j0:.6e} j_peer={jp:.6e} j_diff={j0 / jp - 1:+.2e} "
          f"xs_diff={np.max(np.abs(x0 - xp)) / wang.blade.chord:.2e} ours_s={t0:.3f} peer_s={tp:.3f} "
          f"ratio={t0 / tp:.4f}")


if __name__ == "__main__":
    main()
