"""Mohr-Coulomb strength of the sand model from two biaxial tests (thesis 6.4.1, fig 6.11).

    .venv/bin/python benches/biaxial_sand.py out/biaxial_sand out/biaxial_sand_6mpa [--plot FILE.png]
        [--curves FILE.png]

Reads each run's /results (peak axial stress and the confining stress at the peak), fits the
Mohr-Coulomb line tangent to both circles, sigma_1 = N sigma_3 + 2 c sqrt(N) with
N = (1 + sin phi) / (1 - sin phi), and prints the friction angle, the cohesion and the secant
Young's moduli beside table 6.2 (simulation: 108.6 MPa, 28.71 deg, 0.087 MPa). `--plot` draws
the Mohr circles and the envelope (fig 6.11), `--curves` the deviator and the volumetric strain
against the axial strain of both runs from their series.parquet (fig 6.10).
"""

import argparse
import math
import sys

import h5py


def peak(run_dir):
    a = h5py.File(f"{run_dir}/run.h5", "r")["results"].attrs
    return float(a["confining_at_peak_pa"]), float(a["peak_axial_stress_pa"]), float(a.get("young_modulus_pa", float("nan")))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("low")
    ap.add_argument("high")
    ap.add_argument("--plot")
    ap.add_argument("--curves")
    a = ap.parse_args()
    (s3a, s1a, ea), (s3b, s1b, eb) = peak(a.low), peak(a.high)
    n = (s1b - s1a) / (s3b - s3a)
    phi = math.degrees(math.asin((n - 1.0) / (n + 1.0)))
    c = (s1a - n * s3a) / (2.0 * math.sqrt(n))
    print("| quantity | thesis (simulation) | thesis (experiment) | ours |")
    print("|---|---|---|---|")
    print(f"| Young's modulus (MPa) | 108.6 | 100.0 | {ea / 1e6:.1f} (3 MPa), {eb / 1e6:.1f} (6 MPa) |")
    print(f"| friction angle (deg) | 28.71 | 30.0 | {phi:.2f} |")
    print(f"| cohesion (MPa) | 0.087 | 0.30 | {c / 1e6:.3f} |")
    print(f"\npeaks: sigma_3 {s3a / 1e6:.3f} -> sigma_1 {s1a / 1e6:.3f} MPa; sigma_3 {s3b / 1e6:.3f} -> sigma_1 {s1b / 1e6:.3f} MPa")
    if a.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np

        fig, ax = plt.subplots(figsize=(7, 4))
        t = np.linspace(0, math.pi, 200)
        for s3, s1 in ((s3a, s1a), (s3b, s1b)):
            cx, r = 0.5 * (s1 + s3) / 1e6, 0.5 * (s1 - s3) / 1e6
            ax.plot(cx + r * np.cos(t), r * np.sin(t), "b")
        x = np.linspace(0, s1b / 1e6 * 1.05, 10)
        ax.plot(x, c / 1e6 + x * math.tan(math.radians(phi)), "r", label=f"phi {phi:.1f} deg, c {c / 1e6:.3f} MPa")
        ax.set_xlabel("normal stress [MPa]")
        ax.set_ylabel("shear stress [MPa]")
        ax.set_aspect("equal")
        ax.legend()
        fig.tight_layout()
        fig.savefig(a.plot, dpi=120)
    if a.curves:
        curves(a.curves, (a.low, a.high))
    return 0


def curves(path, runs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pyarrow.parquet as pq

    fig, (ax, av) = plt.subplots(1, 2, figsize=(10, 4))
    for run in runs:
        t = pq.read_table(f"{run}/series.parquet").to_pydict()
        rows = [k for k, on in enumerate(t["loading"]) if on]
        e1 = [100.0 * t["axial_strain"][k] for k in rows]
        dev = [(t["axial_stress_pa"][k] - t["confining_pa"][k]) / 1e6 for k in rows]
        ev = [100.0 * t["volumetric_strain"][k] for k in rows]
        s3 = t["confining_pa"][rows[0]] / 1e6 if rows else float("nan")
        ax.plot(e1, dev, label=f"sigma_3 = {s3:.0f} MPa")
        av.plot(e1, ev, label=f"sigma_3 = {s3:.0f} MPa")
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("deviator stress sigma_1 - sigma_3 [MPa]")
    av.set_xlabel("axial strain [%]")
    av.set_ylabel("volumetric strain [%] (compression positive)")
    for a in (ax, av):
        a.grid(alpha=0.3)
        a.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    sys.exit(main())
