"""SolidStatics: the geometrically nonlinear statics of the 3-D blade as an OpenMDAO component.

Interface loads in, interface displacements out; the large displacement state and its factorisation
stay inside.

Compute: total-Lagrangian Newton (:mod:`flutter_mdao.structure.nonlinear`) under the centrifugal
follower load at Ω plus the interface nodal loads, warm-started from the previous state; after the
first solve the converged tangent's factorisation is kept and later solves (trim iterations whose
loads changed a little) run modified Newton on it — a back-substitution and a residual per
iteration. A later solve that does not converge fails at once (``sweep_cuts`` = 0 load
bisections): its load bisection restarts from zero load, not from the last state, and at the
paper's mesh density took 28 factorisations on one IQN step past a fold; the coupled solver's
retreat (:class:`~flutter_mdao.components.trim_group.RecordingBlockGS`) halves the step instead.
Derivatives by the implicit-function theorem with the same factorisation:

    du/df = P K_T⁻¹ Pᵀ,    du/dΩ = P K_T⁻¹ ∂f_c/∂Ω,   ∂f_c/∂Ω = 2Ω (f_X + S u)

(P picks the interface dofs; K_T symmetric, so forward and reverse use one factor).
"""

from __future__ import annotations

import numpy as np
import openmdao.api as om

from flutter_mdao.errors import ConvergenceError

__all__ = ["SolidStatics"]


class SolidStatics(om.ExplicitComponent):
    """Inputs ``f_struct`` (n_i, 3) N, ``omega`` rad/s; output ``u_struct`` (n_i, 3) m."""

    def initialize(self):
        """Options: ``solid`` (TotalLagrangianSolid), ``interface`` (node ids)."""
        self.options.declare("solid", recordable=False)
        self.options.declare("interface", recordable=False)
        self.options.declare("steps", default=2, desc="load steps of the first (cold) solve")
        self.options.declare("sweep_cuts", default=0,
                             desc="load bisections of a later solve at the same Ω (kept tangent)")

    def setup(self):
        """Declare the interface variables; derivatives are matrix-free."""
        n = len(self.options["interface"])
        self.add_input("f_struct", np.zeros((n, 3)), units="N")
        self.add_input("omega", 0.0, units="rad/s")
        self.add_output("u_struct", np.zeros((n, 3)), units="m")
        self._dofs = (3 * np.asarray(self.options["interface"])[:, None] + np.arange(3)).ravel()
        self.state = None
        self._factor = None
        self._omega = None

    def _nodal(self, f_iface) -> np.ndarray:
        s = self.options["solid"]
        f = np.zeros(s.n_dof)
        f[self._dofs] = np.asarray(f_iface).ravel()
        return f

    def compute(self, inputs, outputs):
        """Newton (modified Newton with the kept factor after the first solve at this Ω)."""
        s = self.options["solid"]
        omega = float(inputs["omega"][0])
        if self._omega is None or not np.isclose(omega, self._omega, rtol=1e-12, atol=0.0):
            self._factor = None  # a new speed: the kept tangent no longer applies
        u0 = None if self.state is None else self.state.u
        later = {} if self._factor is None else {"max_cuts": self.options["sweep_cuts"]}
        try:
            st = s.solve(omega, self._nodal(inputs["f_struct"]), u0=u0,
                         steps=1 if u0 is not None else self.options["steps"],
                         modified=self._factor is not None, factor=self._factor, **later)
        except ConvergenceError as exc:
            raise om.AnalysisError(str(exc)) from exc
        self.state, self._omega = st, omega
        if self._factor is None:  # the last Newton factor: K_T a step before convergence, for modified Newton
            self._factor = st.newton_factor if st.newton_factor is not None else st.factor()
        outputs["u_struct"] = st.u[self._dofs].reshape(-1, 3)

    def release_factor(self) -> None:
        """Free the kept factorisations (the state's exact tangent factor is rebuilt if derivatives ask)."""
        self._factor = None
        if self.state is not None:
            self.state.drop_factor()

    def _solve(self, b: np.ndarray) -> np.ndarray:
        s = self.options["solid"]
        x = np.zeros(s.n_dof)
        x[s.free] = self.state.factor()(b[s.free])
        return x

    def compute_jacvec_product(self, inputs, d_inputs, d_outputs, mode):
        """Forward du = P K⁻¹ (Pᵀ df + ∂f_c/∂Ω dΩ); reverse df = P K⁻¹ Pᵀ du, dΩ = ∂f_cᵀ K⁻¹ Pᵀ du."""
        s = self.options["solid"]
        omega = float(inputs["omega"][0])
        dfc = 2.0 * omega * (s.centrifugal_force(self.state.u, 1.0))  # ∂/∂Ω of Ω²(f_X + S u)
        if mode == "fwd":
            b = np.zeros(s.n_dof)
            if "f_struct" in d_inputs:
                b[self._dofs] += d_inputs["f_struct"].ravel()
            if "omega" in d_inputs:
                b += dfc * d_inputs["omega"][0]
            if "u_struct" in d_outputs:
                d_outputs["u_struct"] += self._solve(b)[self._dofs].reshape(-1, 3)
        elif "u_struct" in d_outputs:
            b = np.zeros(s.n_dof)
            b[self._dofs] = d_outputs["u_struct"].ravel()
            x = self._solve(b)
            if "f_struct" in d_inputs:
                d_inputs["f_struct"] += x[self._dofs].reshape(-1, 3)
            if "omega" in d_inputs:
                d_inputs["omega"] += dfc @ x
