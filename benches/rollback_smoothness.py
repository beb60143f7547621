"""How smoothly a radial-strain-controlled run follows its curve: per run, how often the platen's
speed changes (a roll-back changes it only when it repeats an interval), how often it reverses
(changes sign from one change to the next) before and after the peak, the axial stress's swing about its trend (rms of the stress less its running
mean over five intervals), the radial strain's miss of its ideal line, repeats, UCS and class.

    .venv/bin/python benches/rollback_smoothness.py [LABEL=]RUN_DIR [...] [--figure OUT.png]

RUN_DIR holds series.parquet and run.h5 of a `ucs_radial_control` run. Prints a Markdown table.
"""
import pathlib
import sys

import h5py
import numpy as np
import polars as pl

args = sys.argv[1:]
figure = None
if "--figure" in args:
    k = args.index("--figure")
    figure = args[k + 1]
    del args[k : k + 2]
runs = [a.split("=", 1) if "=" in a else [pathlib.Path(a).name, a] for a in args]

print("| run | speed changes | reversals before / after the peak | platen speed before the peak, min / max (m/s) "
      "| stress swing about its trend before the peak, rms (MPa) | largest radial miss at interval ends before the peak "
      "| repeats (misses) | UCS (MPa) | class | steps |")
print("|---|---|---|---|---|---|---|---|---|---|")
curves = []
for label, d in runs:
    d = pathlib.Path(d)
    s = pl.read_parquet(d / "series.parquet")
    with h5py.File(d / "run.h5", "r") as f:
        res = dict(f["results"].attrs)
        texts = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in res.items()}
    step = s["step"].to_numpy()
    v = s["platen_velocity_m_per_s"].to_numpy()
    sig = s["axial_stress_pa"].to_numpy() / 1e6
    e2 = s["radial_strain"].to_numpy()
    ideal = s["ideal_radial_strain"].to_numpy()
    # One row per accepted interval: where the speed changes (the speed holds within one).
    change = np.r_[True, np.diff(v) != 0]
    iv, isig, istep = v[change], sig[change], step[change]
    peak = int(np.argmax(sig))
    pre = istep <= step[peak]
    sign = np.sign(iv)
    flips = np.r_[False, (sign[1:] * sign[:-1]) < 0]
    trend = np.convolve(isig, np.ones(5) / 5, mode="same")
    swing = np.sqrt(np.mean((isig[pre][2:-2] - trend[pre][2:-2]) ** 2)) if pre.sum() > 5 else float("nan")
    big = np.abs(ideal) > 0.2 * np.abs(ideal).max()
    at = big & (step <= step[peak]) & change
    miss = np.abs((e2[at] - ideal[at]) / ideal[at])
    print(f"| {label} | {len(iv)} | {flips[pre].sum()} / {flips[~pre].sum()} | {iv[pre].min():.2f} / {iv[pre].max():.2f} "
          f"| {swing:.2f} | {miss.max() if len(miss) else float('nan'):.1%} "
          f"| {int(res.get('control_rollbacks', 0))} ({int(res.get('control_misses', 0))}) "
          f"| {res['ucs_pa'] / 1e6:.1f} | {texts.get('post_peak_class', '?')} | {step[-1]:,} |")
    curves.append((label, s))

if figure:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    for label, s in curves:
        a1.plot(-s["radial_strain"].to_numpy() * 100, s["axial_stress_pa"].to_numpy() / 1e6, lw=0.7, label=f"{label}: radial")
        a1.plot(s["axial_strain"].to_numpy() * 100, s["axial_stress_pa"].to_numpy() / 1e6, lw=0.7, label=f"{label}: axial")
        a2.plot(s["step"].to_numpy() / 1e6, s["platen_velocity_m_per_s"].to_numpy(), lw=0.7, label=label)
    a1.set_xlabel("strain (%), radial expansion and axial shortening")
    a1.set_ylabel("axial stress (MPa)")
    a1.legend(fontsize=7)
    a2.set_xlabel("step (millions)")
    a2.set_ylabel("platen speed, down positive (m/s)")
    a2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(figure, dpi=110)
