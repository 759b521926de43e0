"""Interface quasi-Newton acceleration of a partitioned fixed point x = G(x) (IQN-ILS).

Degroote, Bathe & Vierendeels (2009), "Performance of a new partitioned procedure versus a monolithic
procedure in fluid–structure interaction", Comput. Struct. 87: from the last iterates x_i and their
images x̃_i = G(x_i), residuals r_i = x̃_i − x_i, the differences

    V = [r_k − r_i],   W = [x̃_k − x̃_i]    (i < k, newest first)

secant-approximate the inverse Jacobian of r; the update is

    α = argmin ‖V α + r_k‖,    x_{k+1} = x̃_k + W α.

On a linear map it is GMRES on (I − G′) [Walker & Ni 2011]: it converges where Gauss–Seidel grows
(eigenvalues of G′ outside the unit disc) as long as few of them are, and it needs no derivatives.
Columns that are nearly dependent on newer ones are dropped (QR filter) so that the least-squares
problem stays well posed.
"""

from __future__ import annotations

import numpy as np

__all__ = ["InterfaceQuasiNewton"]


class InterfaceQuasiNewton:
    """IQN-ILS update of a fixed-point iteration; ``max_columns`` secant pairs kept.

    Parameters
    ----------
    max_columns : int
        Most recent (V, W) column pairs kept.
    filter_rtol : float
        A column is dropped when its QR diagonal is below ``filter_rtol`` × the norm of its column.
    first_relaxation : float
        Relaxation ω of the first step, x₁ = x₀ + ω r₀, before any secant information exists.
    """

    def __init__(self, max_columns: int = 12, filter_rtol: float = 1e-6, first_relaxation: float = 1.0):
        if max_columns < 1:
            raise ValueError(f"max_columns = {max_columns}: must be ≥ 1")
        self.max_columns, self.filter_rtol, self.first_relaxation = max_columns, filter_rtol, first_relaxation
        self.reset()

    def reset(self) -> None:
        """Forget the secant history (a new solve)."""
        self._x_tilde: list[np.ndarray] = []
        self._r: list[np.ndarray] = []
        self._x_last: np.ndarray | None = None

    @property
    def last_point(self) -> np.ndarray | None:
        """The newest iterate x whose image G(x) was evaluated (None before the first update)."""
        return self._x_last

    def update(self, x: np.ndarray, x_tilde: np.ndarray) -> np.ndarray:
        """The next iterate from the current one ``x`` and its image ``x_tilde`` = G(x)."""
        r = x_tilde - x
        self._x_last = np.array(x, dtype=float)
        self._x_tilde.append(np.array(x_tilde, dtype=float))
        self._r.append(r)
        del self._x_tilde[:-self.max_columns - 1], self._r[:-self.max_columns - 1]
        if len(self._r) == 1:
            return x + self.first_relaxation * r
        V = np.column_stack([r - ri for ri in self._r[-2::-1]])            # newest first
        W = np.column_stack([x_tilde - xi for xi in self._x_tilde[-2::-1]])
        keep = self._independent(V)
        alpha = np.linalg.lstsq(V[:, keep], -r, rcond=None)[0]
        return x_tilde + W[:, keep] @ alpha

    def _independent(self, V: np.ndarray) -> np.ndarray:
        """Columns of V kept by the QR filter (newest kept first; an older near-copy is dropped)."""
        keep: list[int] = []
        Q = np.zeros((V.shape[0], 0))
        for j in range(V.shape[1]):
            v = V[:, j] - Q @ (Q.T @ V[:, j])
            v -= Q @ (Q.T @ v)  # twice is enough (Giraud et al. 2005)
            norm = np.linalg.norm(v)
            if norm > self.filter_rtol * np.linalg.norm(V[:, j]):
                keep.append(j)
                Q = np.column_stack([Q, v / norm])
        return np.array(keep, dtype=int)
