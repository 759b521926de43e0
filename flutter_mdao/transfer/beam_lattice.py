"""Beam sections → rotor-lattice points: the displacement transfer of the beam + MDLM chain.

Every lattice point p (a grid corner or a box's load point) is attached, in the reference
configuration, to the beam section at its span station s(p) — element e, local coordinate
ξ ∈ [0, 1] — and moves rigidly with it:

    x(p; q) = c(s; q) + A(s; q) r,        r = A(s; 0)ᵀ (p − c(s; 0)),                        (1)

c the elastic-axis point and A the section triad (columns e₁ span, e₂ chord to the LE, e₃ normal)
of the beam's own kinematics at ξ (the element's cubic Hermite centre line and interpolated
rotations, :func:`flutter_mdao.structure.beam._section_points`), exact in the finite rotations.
The trimmed lattice is x(p; q*) − p; a mode φ about the trim moves p by the directional derivative
δx = δc + δA r = δt + δθ × (x − c), taken by complex step. At q = 0, (1) returns p exactly.

The station's section plane passes through the reference centre point c(s; 0) and is normal to
the reference section's e₁ ("normal": the beam's own sections, normal to its axis) or to the
blade's radial direction before coning and pitch ("streamwise": the sheared tip's planes of
constant radius, as ``blade.tip.beam_sections``); a point outside every element's span range
(beyond the root or tip, or in the gap on the outer side of a kink) takes the nearest end, with
the axial offset kept in r.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flutter_mdao.structure.beam import _CS_H, BeamModel, _section_points

__all__ = ["BeamLatticeMap", "beam_lattice_map"]

#: Section points (e₂, e₃) whose positions give the centre and the triad's e₂, e₃ columns.
_FRAME_POINTS = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])


@dataclass(frozen=True)
class BeamLatticeMap:
    """Lattice points attached to beam sections, eq. (1) of the module docstring.

    Parameters
    ----------
    model : BeamModel
        The beam.
    element : ndarray of int, shape (n_p,)
        Element of each point's station.
    slot : ndarray of int, shape (n_p,)
        The point's column in its element's row of the station table ``xi``.
    xi : ndarray, shape (n_el, k)
        Local coordinates ξ of the stations, element by element (padded with 0).
    offset : ndarray, shape (n_p, 3)
        r: the point relative to its section centre in the reference section triad (m).
    """

    model: BeamModel
    element: np.ndarray
    slot: np.ndarray
    xi: np.ndarray
    offset: np.ndarray

    def frames(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Centres c (..., n_p, 3) and triads A (..., n_p, 3, 3) of the stations at states q (..., n_dof)."""
        m = self.model
        sigma = np.broadcast_to(_FRAME_POINTS, (m.n_el, 3, 2))
        x = _section_points(m, np.asarray(q)[..., m.element_dofs()], sigma, self.xi)
        x = x[..., self.element, self.slot, :, :]                           # (..., n_p, 3, 3)
        e2, e3 = x[..., 1, :] - x[..., 0, :], x[..., 2, :] - x[..., 0, :]
        return x[..., 0, :], np.stack([np.cross(e2, e3), e2, e3], -1)

    def positions(self, q) -> np.ndarray:
        """x(p; q) (..., n_p, 3) of eq. (1), m."""
        c, A = self.frames(q)
        return c + np.einsum("...ij,...j->...i", A, self.offset)

    def displacement(self, q) -> np.ndarray:
        """x(p; q) − p (n_p, 3), m: the points' finite displacement at the state q (n_dof,)."""
        return self.positions(q) - self.positions(np.zeros(self.model.n_dof))

    def modes(self, q, shapes) -> np.ndarray:
        """δx of each mode about the state q: (3 n_p, n_modes), point-major, per unit modal amplitude.

        ``shapes`` (n_dof, n_modes) full-DOF beam shapes; one complex step per mode, all at once.
        """
        shapes = np.asarray(shapes)
        qc = np.asarray(q)[None] + 1j * _CS_H * shapes.T                 # (n_modes, n_dof)
        dx = np.imag(self.positions(qc)) / _CS_H                            # (n_modes, n_p, 3)
        return np.moveaxis(dx, 0, -1).reshape(-1, shapes.shape[1])


def beam_lattice_map(model: BeamModel, points, planes: str = "normal") -> BeamLatticeMap:
    """Attach reference points (n_p, 3), rotor frame (m), to the beam's sections (module docstring).

    ``planes``: "normal" (the reference section planes, normal to the section's e₁) or "streamwise"
    (normal to the blade's radial direction before coning and pitch, the beam's ``root_axis``). The
    element and a first ξ come from the straight element chords; two Newton steps put the station
    on the reference centre line itself (bent slightly where a kink node sits off the feathering
    axis), so a point of a beam section is attached to that very section.
    """
    p = np.asarray(points, float)
    X1, X2 = model.X[model.conn[:, 0]], model.X[model.conn[:, 1]]
    D = X2 - X1
    if planes == "normal":
        n = D / np.linalg.norm(D, axis=1)[:, None]
    elif planes == "streamwise":
        n = np.broadcast_to(model.root_axis, D.shape)
    else:
        raise ValueError(f"planes must be 'normal' or 'streamwise', not {planes!r}")
    xi = np.einsum("pei,ei->pe", p[:, None] - X1[None], n) / np.sum(D * n, 1)   # (n_p, n_el)
    xc = np.clip(xi, 0.0, 1.0)
    excess = np.abs(xi - xc) * model.length
    dist = np.linalg.norm(p[:, None] - X1 - xc[..., None] * D, axis=-1)
    inside = excess == 0.0
    element = np.where(inside.any(1), np.argmin(np.where(inside, dist, np.inf), 1), np.argmin(excess, 1))
    free = inside[np.arange(len(p)), element]                          # not clipped to an end
    order = np.argsort(element, kind="stable")
    first = np.searchsorted(element[order], np.arange(model.n_el))
    slot = np.empty(len(p), int)
    slot[order] = np.arange(len(p)) - first[element[order]]
    table = np.zeros((model.n_el, max(1, int(slot.max()) + 1)))
    table[element, slot] = xc[np.arange(len(p)), element]
    zero = np.zeros(model.n_dof)
    for _ in range(2):                                                 # Newton: (p − c(ξ))·ν = 0
        c, A = BeamLatticeMap(model, element, slot, table, p).frames(zero)
        nu = A[:, :, 0] if planes == "normal" else n[element]
        step = np.sum((p - c) * nu, 1) / (model.length[element] * np.sum(A[:, :, 0] * nu, 1))
        table[element, slot] = np.clip(table[element, slot] + np.where(free, step, 0.0), 0.0, 1.0)
    c, A = BeamLatticeMap(model, element, slot, table, p).frames(zero)
    return BeamLatticeMap(model, element, slot, table, np.einsum("pji,pj->pi", A, p - c))
