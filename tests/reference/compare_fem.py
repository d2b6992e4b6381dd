"""Print the potential-energy tooth against the finite-element references fem_tooth*.json:

    python tests/reference/compare_fem.py [--markdown] [--plot docs/crack_ratio_fem.png]

For each reference (a gear and a crack angle) and its five contact positions: the healthy
tooth compliance, FEM and the default model over it; then for each crack the FEM's cracked over
healthy stiffness and, for both crack models, the model's ratio over FEM's (range over the
contacts, %), and, for the fracture model, the compliance the crack adds over FEM's; last, all
the cracks sorted by where their tip lies, with a count per band.
"""

from __future__ import annotations

import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np

import gearcore
from gearcore.model.tooth_defects import CHECKED_INSIDE_ROOT


def _case(reference: dict) -> tuple[str, float, np.ndarray, str, np.ndarray, dict]:
    """(gear, crack angle, contact positions, finest level, FEM healthy compliance at it, the
    two crack models) of a reference."""
    finest = max(reference["crack"]["compliance"], key=int)
    z1, z2 = reference["pair"]
    pair = gearcore.GearPair(z1=z1, z2=z2)
    models = {
        name: gearcore.PotentialEnergyStiffness(pair, bore_diameter=reference["bore_diameter"], crack_model=name)
        for name in ("fracture", "sections")
    }
    return (
        reference["gear_role"],
        reference["crack"]["angle_deg"],
        np.asarray(reference["positions"]),
        finest,
        np.asarray(reference["compliance"][finest]),
        models,
    )


def _compliance(model, gear: str, s: np.ndarray, angle: float, fraction=None) -> np.ndarray:
    """The model's tooth compliance (m/N) at positions s, healthy or with a crack of ``fraction``."""
    defects = []
    if fraction is not None:
        defects = [gearcore.ToothCrack.of_thickness(fraction, gear, 0, angle, tooth_geometry=model.tooth(gear))]
    return sum(model.components(gear, s, defects).values())


def _cracks(reference: dict) -> tuple[np.ndarray, list[dict]]:
    """The default model's healthy compliance over FEM's at the contacts, and for each crack of a
    reference: its fraction, where its tip lies (modules inside the root circle; negative:
    outside), FEM's cracked/healthy ratio, each model's ratio over it minus one, and the
    compliance the fracture model adds over what FEM's crack adds."""
    gear, angle, s, finest, fem, models = _case(reference)
    tooth = models["fracture"].tooth(gear)
    healthy = _compliance(models["fracture"], gear, s, angle)  # no crack: the same in both models
    cracks = []
    for fraction in reference["crack"]["fractions"]:
        crack = gearcore.ToothCrack.of_thickness(fraction, gear, 0, angle, tooth_geometry=tooth)
        cracked_fem = np.asarray(reference["crack"]["compliance"][finest][str(fraction)])
        fem_ratio = fem / cracked_fem
        cracked = {name: _compliance(model, gear, s, angle, fraction) for name, model in models.items()}
        off = {name: healthy / cracked[name] / fem_ratio - 1.0 for name in models}
        cracks.append(
            dict(
                fraction=fraction,
                inside=(tooth.root_radius - math.hypot(*crack.tip(tooth))) / tooth.module,
                fem_ratio=fem_ratio,
                added=(cracked["fracture"] - healthy) / (cracked_fem - fem),
                **off,
            )
        )
    return healthy / fem, cracks


def rows(reference: dict, markdown: bool = False) -> list[str]:
    gear, angle, s, finest, fem, _ = _case(reference)
    healthy, cracks = _cracks(reference)
    title = f"{reference['gear']['z']}-tooth {gear}, cracks at {angle:g} deg (level {finest})"
    if markdown:
        out = [
            f"{title}; healthy model / FEM " + ", ".join(f"{x:.3f}" for x in healthy) + ":",
            "",
            "| crack | FEM ratio at s = " + ", ".join(f"{x:.2f}" for x in s) + " | fracture / FEM | sections / FEM |",
            "|---|---|---|---|",
        ]
    else:
        out = [
            title,
            "  contact s               " + " ".join(f"{x:6.2f}" for x in s),
            "  healthy FEM, 1e-9 m/N   " + " ".join(f"{x * 1e9:6.3f}" for x in fem),
            "  default model / FEM     " + " ".join(f"{x:6.3f}" for x in healthy),
            "  crack  FEM ratio at the contacts        fracture / FEM   added / FEM    sections / FEM",
        ]
    for c in cracks:
        fracture, sections, added = c["fracture"], c["sections"], c["added"]
        if markdown:
            out.append(
                f"| {c['fraction']:.1f} | "
                + " ".join(f"{x:.3f}" for x in c["fem_ratio"])
                + f" | {100 * fracture.min():+.1f} to {100 * fracture.max():+.1f} %"
                + f" | {100 * sections.min():+.1f} to {100 * sections.max():+.1f} % |"
            )
            continue
        out.append(
            f"  {c['fraction']:4.1f}   "
            + " ".join(f"{x:.3f}" for x in c["fem_ratio"])
            + f"   {100 * fracture.min():+5.1f}..{100 * fracture.max():+5.1f} %"
            + f"   {added.min():.2f}..{added.max():.2f}"
            + f"   {100 * sections.min():+5.1f}..{100 * sections.max():+5.1f} %"
        )
    return out


def by_tip(references: dict) -> list[str]:
    """Every crack sorted by how far its tip lies inside the root circle (modules; negative:
    outside), with the fracture model's ratio over FEM's, and a count per band: outside the root
    circle, up to CHECKED_INSIDE_ROOT inside it (where the model does not warn), deeper."""
    cracks = sorted(
        (c["inside"], name, c["fraction"], c["fracture"].min(), c["fracture"].max())
        for name, reference in references.items()
        for c in _cracks(reference)[1]
    )
    out = ["cracks by where the tip lies (modules inside the root circle), fracture / FEM"]
    out += [f"  {x:+5.2f}  {name:26s} {f:.1f}  {100 * lo:+6.1f}..{100 * hi:+6.1f} %" for x, name, f, lo, hi in cracks]
    for band, low, high in (
        ("outside the root circle", -np.inf, 0.0),
        (f"up to {CHECKED_INSIDE_ROOT} module inside", 0.0, CHECKED_INSIDE_ROOT),
        (f"more than {CHECKED_INSIDE_ROOT} module inside", CHECKED_INSIDE_ROOT, np.inf),
    ):
        worst = [max(-lo, hi) for x, _, _, lo, hi in cracks if low < x <= high]
        within = sum(w <= 0.10 for w in worst)
        out.append(f"  {band}: {len(worst)} cracks, {within} within 10 %, worst {100 * max(worst, default=0.0):.1f} %")
    return out


def plot(references: dict, out: str) -> None:
    """One panel per reference: the cracked/healthy stiffness along the path of contact, FEM
    (markers) against the fracture model (lines) and the sections model (dashed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    columns = -(-len(references) // 2)
    fig, axes = plt.subplots(2, columns, figsize=(4.7 * columns, 7.5), sharey=True, constrained_layout=True)
    for ax, reference in zip(axes.flat, references.values()):
        gear, angle, s, finest, fem, models = _case(reference)
        dense = np.linspace(0.0, s[-1], 60)
        healthy = {name: _compliance(model, gear, dense, angle) for name, model in models.items()}
        for color, fraction in zip(plt.cm.viridis(np.linspace(0.0, 0.85, 5)), reference["crack"]["fractions"]):
            cracked = np.asarray(reference["crack"]["compliance"][finest][str(fraction)])
            ax.plot(s, fem / cracked, "o", color=color, label=f"{fraction:.0%}")
            for name, style in (("fracture", "-"), ("sections", "--")):
                ratio = healthy[name] / _compliance(models[name], gear, dense, angle, fraction)
                ax.plot(dense, ratio, style, color=color, lw=1)
        ax.set_title(f"{reference['gear']['z']}-tooth {gear}, cracks at {angle:g} deg", fontsize="medium")
        ax.set_xlabel("contact position s, mesh periods from the start of contact")
        ax.grid(alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel("cracked / healthy tooth stiffness")
    axes[0, 0].legend(title="crack (of the thickness)", fontsize="small", loc="lower left")
    fig.suptitle("FEM (markers), fracture model (lines, the default), sections model (dashed)")
    fig.savefig(out, dpi=110)


def main(argv: list[str]) -> None:
    # Cracks deeper in the body than the model was checked warn; the tables show how far off they are.
    warnings.simplefilter("ignore", UserWarning)
    paths = sorted(Path(__file__).parent.glob("fem_tooth*.json"))
    references = {path.stem: json.loads(path.read_text()) for path in paths}
    if "--plot" in argv:
        plot(references, argv[argv.index("--plot") + 1])
        return
    for name, reference in references.items():
        print(f"{name}.json: " + "\n".join(rows(reference, "--markdown" in argv)) + "\n")
    print("\n".join(by_tip(references)))


if __name__ == "__main__":
    main(sys.argv[1:])
