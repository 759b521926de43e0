"""Strip theory on the 3-D solid: section kinematics and strip-load transfer (trim only).

SectionKinematics: solid nodal displacements → the strips' a.c. points and section axes (finite
rigid rotation of the fitted section motion, :class:`~flutter_mdao.transfer.sections.SectionFit`), the
inputs of :class:`~flutter_mdao.components.strip_loads.StripLoads`. SectionLoadTransfer: the strips'
loads per span (N/m) × width, acting at the deformed a.c. points → nodal loads Tᵀ [F; arm × F].
No partials are declared: the NLBGS trim needs none (gradients of the solid chain are not offered).
"""

from __future__ import annotations

import numpy as np
import openmdao.api as om
from scipy.spatial.transform import Rotation

__all__ = ["SectionKinematics", "SectionLoadTransfer"]


class SectionKinematics(om.ExplicitComponent):
    """Input ``u_struct`` (n_nodes, 3) m; outputs ``x_aero``, ``e_chord``, ``e_normal`` (n_st, 3)."""

    def initialize(self):
        """Options: ``strips`` (:class:`~flutter_mdao.components.solid_trim.SolidStrips`)."""
        self.options.declare("strips", recordable=False)

    def setup(self):
        """Variables."""
        s = self.options["strips"]
        n = s.fit.T.shape[1] // 3
        self.add_input("u_struct", np.zeros((n, 3)), units="m")
        for name in ("x_aero", "e_chord", "e_normal"):
            self.add_output(name, np.zeros((len(s.width), 3)))

    def compute(self, inputs, outputs):
        """X = X_a + t + R(θ) d_ac, axes R(θ) E."""
        s = self.options["strips"]
        x, tri = s.fit.deformed(inputs["u_struct"], s.offsets, s.triads)
        outputs["x_aero"], outputs["e_chord"], outputs["e_normal"] = x, tri[:, :, 1], tri[:, :, 2]


class SectionLoadTransfer(om.ExplicitComponent):
    """Inputs ``f_aero`` (n_st, 3) N/m, ``u_struct``; output ``f_struct`` (n_nodes, 3) N."""

    def initialize(self):
        """Options: ``strips``."""
        self.options.declare("strips", recordable=False)

    def setup(self):
        """Variables."""
        s = self.options["strips"]
        n = s.fit.T.shape[1] // 3
        self.add_input("f_aero", np.zeros((len(s.width), 3)), units="N/m")
        self.add_input("u_struct", np.zeros((n, 3)), units="m")
        self.add_output("f_struct", np.zeros((n, 3)), units="N")

    def compute(self, inputs, outputs):
        """Nodal loads of the strip forces F = f Δs at the deformed a.c. points (arm R(θ) d_ac)."""
        s = self.options["strips"]
        _, th = s.fit.motion(np.asarray(inputs["u_struct"]).ravel())
        arms = np.einsum("sij,sj->si", Rotation.from_rotvec(th).as_matrix(), s.offsets)
        outputs["f_struct"] = s.fit.loads(inputs["f_aero"] * s.width[:, None], arms)
