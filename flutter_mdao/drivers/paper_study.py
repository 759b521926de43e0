"""The seed paper's §3.3 study by both methods, the attribution of the gap, compressible vs not.

Wang et al. 2020 compare the 3-D method (solid + MDLM) with the usual one (beam + strip theory) on
two swept-tip blades (AR 18.07, 12.5): Ω_F vs θ0 (Figs. 8–9), V-g at 500 rpm (Figs. 10–11), modes
2–3 vs Ω (Figs. 12–13). Here every Ω_F is the V-g Ω_F = Ω fixed point on the structure frozen at its
trim (the paper's procedure, :func:`~flutter_mdao.drivers.omega_closure.omega_closure`), for three
chains — beam + strip, solid + strip (the same strips on the solid: the structural share of the gap)
and solid + MDLM (the aerodynamic share on top) — with Loewy's returning wake on and off for the
strips, compressible (tip-Mach cap) and incompressible (``operating.speed_of_sound = inf``).

Run ``flutter-mdao compare [--quick] [--out DIR]``: results.json is written after every point (a
rerun skips the points already there, so an interrupted study resumes; failed points are retried),
then the PNGs and a Markdown table (README.md) with every number.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np

from flutter_mdao.case import load_case, with_overrides

__all__ = ["CHAINS", "QUICK_MESH", "study_case", "closure_row", "modes_vs_rpm", "run_study"]

log = logging.getLogger("flutter_mdao.paper_study")
RPM = 30 / np.pi
BLADES = ("wang2020_ar18", "wang2020_ar12")
CHAINS = (("beam", "strip"), ("solid", "strip"), ("solid", "mdlm"))
#: coarse structural and aerodynamic meshes for ``--quick`` (the convergence table of the 3-D chain
#: issue says how far from converged they are)
QUICK_MESH = {"mesh.n_span": 12, "mesh.n_tip": 3, "mesh.n_chord": 3, "aero.n_span": 8, "aero.n_tip": 3,
              "aero.n_chord": 3, "analysis.n_modes": 6}


def study_case(blade: str, model: str, aero: str, theta0: float, *, quick: bool,
               incompressible: bool = False, loewy: bool = True):
    """The case of one study point; the beam takes the section's own properties (not Table 2)."""
    over = {"analysis.model": model, "analysis.aero": aero, "operating.collective_deg": float(theta0),
            "aero.loewy": bool(loewy), "section.beam": None, "analysis.method": "vg",
            **(QUICK_MESH if quick else {})}
    if incompressible:
        over["operating.speed_of_sound"] = float("inf")
    return load_case(blade, overrides=over)


def closure_row(case) -> dict:
    """Ω_F = Ω fixed point (V-g, frozen structure) of one case → a JSON-ready row (failures kept)."""
    from flutter_mdao.drivers.omega_closure import omega_closure

    t0 = time.perf_counter()
    try:
        r = omega_closure(case, "vg")
        row = {"status": r.status, "omega_f_rpm": r.omega * RPM,
               "frequency_hz": r.point.frequency_hz if r.point else float("nan"),
               "modes": list(r.point.solution.critical_labels()) if r.point else [],
               "outer_iterations": r.iterations}
    except Exception as exc:  # noqa: BLE001 - a failed point is recorded with its reason, not hidden
        row = {"status": "failed", "omega_f_rpm": float("nan"), "error": f"{type(exc).__name__}: {exc}"[:400]}
    row["seconds"] = time.perf_counter() - t0
    return row


def modes_vs_rpm(blade: str, model: str, rpm=(400.0, 450.0, 500.0), *, quick: bool) -> dict:
    """Natural frequencies (Hz) about the centrifugal equilibrium vs rpm at θ0 = 6° (Figs. 12–13)."""
    import flutter_mdao as fm

    base = study_case(blade, model, "strip", 6.0, quick=quick)
    f = [fm.modal(with_overrides(base, {"operating.rpm": float(r)})) for r in rpm]
    return {"rpm": list(rpm), "frequencies_hz": [list(map(float, x.frequencies_hz)) for x in f],
            "labels": [list(x.labels) for x in f]}


def _points(thetas, quick: bool, blades, chains):
    """(key, case) of every Ω_F point of the study, the θ0 sweeps first."""
    for blade in blades:
        for model, aero in chains:
            for th in thetas:
                yield f"{blade}|{model}+{aero}|theta{th:g}", study_case(blade, model, aero, th, quick=quick)
        for model, aero in chains:                                        # θ0 = 6°: the variants
            yield (f"{blade}|{model}+{aero}|theta6|incompressible",
                   study_case(blade, model, aero, 6.0, quick=quick, incompressible=True))
            if aero == "strip":
                yield (f"{blade}|{model}+{aero}|theta6|no_loewy",
                       study_case(blade, model, aero, 6.0, quick=quick, loewy=False))


def run_study(out: Path, thetas=(2.0, 6.0, 10.0), quick: bool = True, blades=BLADES, chains=CHAINS) -> dict:
    """Every point into ``out``/results.json (resumable), then the figures and README.md."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "results.json"
    res = json.loads(path.read_text()) if path.exists() else {}
    res.setdefault("points", {})
    mesh = "quick (QUICK_MESH)" if quick else "case defaults"
    if res.setdefault("mesh", mesh) != mesh:
        raise ValueError(f"{path} holds a study on {res['mesh']!r} meshes, not {mesh!r}: use another --out")
    done = {k for k, row in res["points"].items() if row["status"] != "failed"}    # failed: retried
    todo = [(k, c) for k, c in _points(thetas, quick, blades, chains) if k not in done]
    for i, (key, case) in enumerate(todo, 1):
        res["points"][key] = closure_row(case)
        log.info("[%d/%d] %s: %s", i, len(todo), key, res["points"][key])
        path.write_text(json.dumps(res, indent=1, default=float))
    modes = res.setdefault("modes", {})
    for key in (f"{b}|{m}" for b in blades for m in dict.fromkeys(m for m, _ in chains)):
        if key not in modes:
            modes[key] = modes_vs_rpm(*key.split("|"), quick=quick)
            path.write_text(json.dumps(res, indent=1, default=float))
    _figures(res, out, thetas, blades, chains)
    (out / "README.md").write_text(markdown(res, thetas, blades, chains))
    return res


def _figures(res: dict, out: Path, thetas, blades, chains) -> None:
    from flutter_mdao.plots import plot_omega_flutter, plt

    for blade in blades:
        pts = res["points"]
        series = {f"{m} + {a}": [pts.get(f"{blade}|{m}+{a}|theta{t:g}", {}).get("omega_f_rpm", np.nan)
                                 for t in thetas] for m, a in chains}
        plot_omega_flutter(list(thetas), series, out / f"{blade}_omega_flutter.png",
                           f"{blade}: Ω_F = Ω fixed point (V-g), three chains")
    fig, axes = plt.subplots(1, len(blades), figsize=(5.5 * len(blades), 4.2), squeeze=False)
    for ax, blade in zip(axes[0], blades, strict=True):
        for m in dict.fromkeys(m for m, _ in chains):
            style = {"beam": "o--", "solid": "s-"}[m]
            d = res["modes"][f"{blade}|{m}"]
            F = np.array(d["frequencies_hz"])
            for j in (1, 2):                                              # modes 2 and 3
                ax.plot(d["rpm"], F[:, j], style, label=f"{m}: mode {j + 1} ({d['labels'][0][j]})")
        ax.set_xlabel("Ω [rpm]")
        ax.set_ylabel("f [Hz]")
        ax.set_title(f"{blade}, θ0 = 6°")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "modes_2_3_vs_rpm.png", dpi=120)
    plt.close(fig)


def markdown(res: dict, thetas, blades=BLADES, chains=CHAINS) -> str:
    """The study's tables: Ω_F per blade, chain and θ0; the attribution at 6°; the variants."""
    P = res["points"]

    def cell(key):
        p = P.get(key)
        if p is None:
            return "—"
        if not np.isfinite(p["omega_f_rpm"]):
            return p["status"]
        return f"{p['omega_f_rpm']:.1f} ({p['frequency_hz']:.1f} Hz)"

    lines = ["# Seed paper §3.3 reproduced: Ω_F (rpm, flutter frequency) by chain", "",
             f"Meshes: {res['mesh']}. V-g Ω_F = Ω fixed point on the structure frozen at its trim; "
             "beam properties from the section (not Table 2).", ""]
    for blade in blades:
        lines += [f"## {blade}", "", "| chain | " + " | ".join(f"θ0 = {t:g}°" for t in thetas)
                  + " | θ0 = 6°, incompressible | θ0 = 6°, no Loewy |", "|---" * (len(thetas) + 3) + "|"]
        for m, a in chains:
            base = f"{blade}|{m}+{a}|theta"
            lines.append(f"| {m} + {a} | " + " | ".join(cell(f"{base}{t:g}") for t in thetas)
                         + f" | {cell(base + '6|incompressible')} | {cell(base + '6|no_loewy')} |")
        if len(chains) < 3:
            continue
        w = [P.get(f"{blade}|{m}+{a}|theta6", {}).get("omega_f_rpm", np.nan) for m, a in CHAINS]
        lines += ["", f"Attribution at θ0 = 6° (compressible): structure (solid vs beam, strips) "
                  f"{100 * (w[1] / w[0] - 1):+.1f} %, aerodynamics (MDLM vs strips, solid) "
                  f"{100 * (w[2] / w[1] - 1):+.1f} %, total (3-D vs usual) {100 * (w[2] / w[0] - 1):+.1f} %.",
                  ""]
    return "\n".join(lines) + "\n"
