"""StripLoads: steady rotor strip loads (lift, profile and induced drag) with hover inflow.

Wraps :func:`flutter_mdao.aero.strip_rotor.steady_strip_loads`; partials by complex step. A rotor
speed whose tip Mach number exceeds ``operating.tip_mach_limit`` raises ``om.AnalysisError`` from a
:class:`~flutter_mdao.errors.MachLimitError`.
"""

from __future__ import annotations

import numpy as np
import openmdao.api as om

from flutter_mdao.aero.strip_rotor import steady_strip_loads, tip_mach
from flutter_mdao.components.analysis_errors import mach_limit_as_analysis_error
from flutter_mdao.errors import MachLimitError

__all__ = ["StripLoads"]


class StripLoads(om.ExplicitComponent):
    """Inputs strip kinematics and ``omega``; outputs ``f_aero`` (n, 3) N/m and ``thrust`` (N, rotor)."""

    def initialize(self):
        """Options: ``aero`` (RotorAero), ``width`` and ``chord`` per strip (m)."""
        self.options.declare("aero", recordable=False)
        self.options.declare("width", recordable=False)
        self.options.declare("chord", recordable=False)

    def setup(self):
        """Declare variables; complex-step partials."""
        ns = len(self.options["width"])
        for name in ("x_aero", "e_chord", "e_normal"):
            self.add_input(name, np.zeros((ns, 3)))
        self.add_input("omega", 0.0, units="rad/s")
        self.add_output("f_aero", np.zeros((ns, 3)), units="N/m")
        self.add_output("thrust", 0.0, units="N")
        self.declare_partials("*", "*", method="cs")

    def compute(self, inputs, outputs):
        """Loads per unit span; thrust = N_b Σ f_z Δs."""
        a = self.options["aero"]
        omega = inputs["omega"][0]
        mach = tip_mach(a, np.real(omega))
        if mach > a.tip_mach_limit:
            with mach_limit_as_analysis_error(f"at Ω = {np.real(omega):.4g} rad/s"):
                raise MachLimitError(mach, a.tip_mach_limit, where="tip")
        x = inputs["x_aero"]
        if np.real(omega) == 0 or not np.all(np.isfinite(np.real(x))):
            outputs["f_aero"], outputs["thrust"] = 0.0 * x, 0.0
            return
        f, _ = steady_strip_loads(a, x, inputs["e_chord"], inputs["e_normal"], self.options["width"],
                                  self.options["chord"], omega)
        outputs["f_aero"] = f
        outputs["thrust"] = a.n_blades * np.sum(f[:, 2] * self.options["width"])
