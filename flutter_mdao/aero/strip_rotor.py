"""Rotor strip loads in hover (the usual method): steady lift and drag at U = Ωr + inflow.

Each strip is a beam Gauss point: its aerodynamic-centre position x (rotor frame), its deformed
section axes e₂ (chord, towards the LE) and e₃ (normal), and its width. The air is at rest apart from
the induced inflow v_i = λ Ω R (down, −z), so the wind relative to the section is

    w = −Ω ẑ × x − λ Ω R ẑ,      w₂ = w·e₂,  w₃ = w·e₃,   U² = w₂² + w₃²,   α = arctan(w₃ / −w₂),

(the radial component along e₁ is dropped: strip theory). Lift L' = ½ ρ U² c a α /√(1 − M²)
(Prandtl–Glauert, M = U/a∞) acts perpendicular to the in-section wind, profile drag
D' = ½ ρ U² c C_D0 along it; the in-plane part of the tilted lift is the induced drag, so the lag
direction gets both drag terms (and, linearised, its aerodynamic damping):

    f = L' (ŵ × e₁) + D' ŵ,     ŵ = (w₂ e₂ + w₃ e₃)/U.

Local pitch for the inflow: θ = arctan(e₂·ẑ / e₂·t̂), t̂ = ẑ × r̂ the direction of motion.
All functions are vectorised over the strips and complex-step safe.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flutter_mdao.aero.inflow import inflow_ratio

__all__ = ["RotorAero", "rotor_aero_from_case", "steady_strip_loads", "strip_operator", "tip_mach"]


@dataclass(frozen=True)
class RotorAero:
    """Constants of the rotor strip theory (SI).

    Density, speed of sound (inf = incompressible), lift slope, C_D0, radius R, N_b, inflow model
    ("bem" | "momentum" | "none"), tip-Mach cap.
    """

    air_density: float
    speed_of_sound: float
    lift_slope: float
    cd0: float
    radius: float
    n_blades: int
    inflow: str
    tip_mach_limit: float = 1.0


def rotor_aero_from_case(case) -> RotorAero:
    """The strip-theory constants of a rotor case."""
    op, ae = case.operating, case.aero
    return RotorAero(op.air_density, op.speed_of_sound, ae.lift_slope, ae.cd0, case.blade.radius,
                     case.blade.n_blades, op.inflow, op.tip_mach_limit)


def tip_mach(aero: RotorAero, omega: float) -> float:
    """Ω R / a∞ (0 when incompressible)."""
    return float(omega * aero.radius / aero.speed_of_sound)


def steady_strip_loads(aero: RotorAero, x, e_chord, e_normal, width, chord, omega):
    """Steady strip loads per unit span (N/m) at the strips, and the strip state.

    Parameters
    ----------
    aero : RotorAero
    x, e_chord, e_normal : ndarray (n, 3)
        Aerodynamic-centre points (m) and deformed section axes e₂, e₃.
    width, chord : ndarray (n,)
        Strip widths along the beam and chords (m).
    omega : float
        Ω (rad/s).

    Returns
    -------
    f : ndarray (n, 3)
        Force per unit span in the rotor frame (N/m).
    state : dict
        ``alpha`` (rad), ``speed`` U (m/s), ``inflow`` λ, ``theta`` local pitch (rad), ``mach``.
    """
    zhat = np.array([0.0, 0.0, 1.0])
    rad = np.sqrt(x[:, 0] ** 2 + x[:, 1] ** 2)
    t_hat = np.stack([-x[:, 1], x[:, 0], 0 * x[:, 0]], -1) / rad[:, None]
    theta = np.arctan(e_chord[:, 2] / np.sum(e_chord * t_hat, -1))
    r = rad / aero.radius
    sigma = aero.n_blades * chord / (np.pi * aero.radius)
    lam = inflow_ratio(aero.inflow, r, theta, width / aero.radius, sigma, aero.lift_slope,
                       aero.n_blades)
    w = -omega * np.cross(zhat, x) - (lam * omega * aero.radius)[:, None] * zhat
    w2, w3 = np.sum(w * e_chord, -1), np.sum(w * e_normal, -1)
    u2 = w2**2 + w3**2
    speed = np.sqrt(u2)
    alpha = np.arctan(w3 / -w2)
    mach = speed / aero.speed_of_sound
    q_c = 0.5 * aero.air_density * u2 * chord
    lift = q_c * aero.lift_slope * alpha / np.sqrt(1 - mach**2)
    drag = q_c * aero.cd0
    w_hat = (w2[:, None] * e_chord + w3[:, None] * e_normal) / speed[:, None]
    e_span = np.cross(e_chord, e_normal)
    f = lift[:, None] * np.cross(w_hat, e_span) + drag[:, None] * w_hat
    return f, {"alpha": alpha, "speed": speed, "inflow": lam, "theta": theta, "mach": mach,
               "w2": w2, "w3": w3}


# --------------------------------------------------------------------------------------------------
# unsteady strip theory: the per-strip aerodynamic operator about the trim
# --------------------------------------------------------------------------------------------------
def _section_force(aero: RotorAero, w2, w3, alpha, chord, beta):
    """(F₂, F₃) per span of a strip in its trim frame for wind (w₂, w₃) at effective angle α."""
    u2 = w2**2 + w3**2
    u = np.sqrt(u2)
    q_c = 0.5 * aero.air_density * u2 * chord
    lift, drag = q_c * aero.lift_slope / beta * alpha, q_c * aero.cd0
    return (lift * w3 + drag * w2) / u, (-lift * w2 + drag * w3) / u


def strip_operator(aero: RotorAero, state: dict, chord, xa, omega_motion, omega_rotor: float,
                   loewy: bool = True, quasi_steady: bool = False) -> np.ndarray:
    """Linearised unsteady strip forces A (n, 3, 3): (F₃, M, F₂) per span from (h, α, v) amplitudes.

    Section DOFs of the elastic axis in the trim section frame: h along e₃ (up), α nose-up about e₁,
    v along e₂ (towards the LE). With the wind perturbations δw₂ = −iω v, δw₃ = −iω h + iω b(½ − a) α
    (¾-chord pitch rate), the circulatory effective angle δα_c = α + α_w₂ δw₂ + α_w₃ δw₃ carries the
    lift deficiency (Theodorsen C(k), or Loewy C'(k) with the N_b-blade returning wake, k = ωb/U at
    the strip), the dynamic-pressure and lift-direction terms are quasi-steady, and the
    noncirculatory terms are Theodorsen's (NACA Report 496):

        L_nc = πρb² (−ḧ + U α̇ − b a α̈),   M_nc = πρb² (−b a ḧ − U b (½ − a) α̇ − b² (⅛ + a²) α̈),

    with a = x_a/b − ½ the elastic axis aft of mid-chord; the circulatory moment is x_a F₃.

    Parameters
    ----------
    aero : RotorAero
    state : dict
        The trim strip state from :func:`steady_strip_loads` plus ``w2``, ``w3`` (m/s).
    chord, xa : ndarray (n,)
        Chords and a.c. offsets ahead of the elastic axis (m).
    omega_motion : float
        ω (rad/s), ≥ 0.
    omega_rotor : float
        Ω (rad/s), for Loewy's ω/Ω.
    loewy : bool
        Returning wake (needs inflow λ > 0 at the strip; Theodorsen's C(k) where λ ≤ 0).
    quasi_steady : bool
        C(k) = 1 (no lift deficiency; the noncirculatory terms stay).
    """
    from flutter_mdao.aero.strip import loewy as loewy_c
    from flutter_mdao.aero.strip import theodorsen, wake_spacing

    w2, w3, speed, lam = state["w2"], state["w3"], state["speed"], state["inflow"]
    beta = np.sqrt(1 - state["mach"] ** 2)
    b = 0.5 * chord
    a = xa / b - 0.5
    h = 1e-30
    alpha0 = np.arctan(w3 / -w2)
    base = lambda d2=0.0, d3=0.0, da=0.0: _section_force(aero, w2 + d2, w3 + d3, alpha0 + da,  # noqa: E731
                                                         chord, beta)
    f_a = [np.imag(x) / h for x in base(da=1j * h)]
    f_w2 = [np.imag(x) / h for x in base(d2=1j * h)]
    f_w3 = [np.imag(x) / h for x in base(d3=1j * h)]
    al = lambda d2=0.0, d3=0.0: np.arctan((w3 + d3) / -(w2 + d2))  # noqa: E731
    a_w2, a_w3 = np.imag(al(d2=1j * h)) / h, np.imag(al(d3=1j * h)) / h
    k = omega_motion * b / speed
    if quasi_steady:
        c_k = np.ones_like(k, dtype=complex)
    elif loewy and aero.inflow != "none" and omega_rotor > 0 and np.all(lam > 0):
        c_k = loewy_c(k, wake_spacing(lam, aero.radius, b, aero.n_blades), omega_motion / omega_rotor,
                      aero.n_blades)
    else:
        c_k = theodorsen(k)
    iw = 1j * omega_motion
    d34 = b * (0.5 - a)
    # wind perturbations per unit (h, α, v)
    dw2 = np.stack([0 * b, 0 * b, -iw + 0 * b], -1)
    dw3 = np.stack([-iw + 0 * b, iw * d34, 0 * b], -1)
    dac = np.stack([0 * b, 1 + 0 * b, 0 * b], -1) + a_w2[:, None] * dw2 + a_w3[:, None] * dw3
    F2 = c_k[:, None] * f_a[0][:, None] * dac + f_w2[0][:, None] * dw2 + f_w3[0][:, None] * dw3
    F3 = c_k[:, None] * f_a[1][:, None] * dac + f_w2[1][:, None] * dw2 + f_w3[1][:, None] * dw3
    rho, w2sq = aero.air_density, omega_motion**2
    pb2 = np.pi * rho * b**2
    l_nc = pb2[:, None] * np.stack([w2sq + 0 * b, iw * speed + w2sq * b * a, 0 * b], -1)
    m_nc = pb2[:, None] * np.stack([w2sq * b * a, -iw * speed * b * (0.5 - a)
                                    + w2sq * b**2 * (0.125 + a**2), 0 * b], -1)
    F3 = F3 + l_nc
    M = xa[:, None] * F3 - xa[:, None] * l_nc + m_nc
    return np.stack([F3, M, F2], 1)
