"""The Table 5 study from Python: `ridegen.study` against a straightforward NumPy
implementation on the same matrices, in one run on one machine.

    python3 benches/peer/compare_study.py [--repeat 5] [--study studies/table5.yaml]

Needs the Python package (docs/python.md; build it with `maturin develop --release` for a
timing) and numpy. What each side computes, per load (3), speed (3), road (3) and output (3):

- ridegen.study: everything `ridegen study` computes without writing files — parse and derive
  the model, per load its modes and, on the model's run-time plan, one factorisation of
  K − ω²M + iωC per frequency and one solve per speed (and one for the front contact alone),
  the ISO 8608 road PSDs, the ISO 2631-1 weighted and unweighted r.m.s. of each case, and the
  calibrated mode (one Gd(n0) fitted per road).
- NumPy: per load, the matrices and output maps from `ridegen.load(..).matrices()` /
  `.output_maps()` (not timed: they are the input), then batched `numpy.linalg.solve` of
  (K − ω²M + iωC) X = Kq + iωCq on the study's 2000-point grid (all contacts at once),
  the output rows, the wheelbase delays e^{−iω d_j/V} per speed, the ISO 8608 temporal PSD
  Gd(f/V)/V, the analog ISO 2631-1 weighting |W(f)|² (Wk, Wd; ISO 2631-1 Annex A formulas)
  and the same trapezoidal rule in ln f — the ISO mode only.

Prints both medians, their ratio, and the largest relative difference of the 81 unweighted
and 81 weighted r.m.s. values (the two must agree, or the timing compares different work).
"""

import argparse
import os
import statistics
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# ISO 2631-1:1997 Annex A: f1, f2, f3, f4, Q4, f5, Q5, f6, Q6 (None: the factor is absent).
WEIGHTINGS = {
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None),
}


def weighting_squared(name, f):
    """|W(j2πf)|² of the analog weighting (1 for "none")."""
    if name == "none":
        return np.ones_like(f)
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = WEIGHTINGS[name]
    s = 2j * np.pi * f
    w1, w2, w3, w4 = (2 * np.pi * x for x in (f1, f2, f3, f4))
    q = 1 / np.sqrt(2)
    h = s**2 / (s**2 + w1 * s / q + w1**2)
    h *= w2**2 / (s**2 + w2 * s / q + w2**2)
    h *= (1 + s / w3) / (1 + s / (q4 * w4) + (s / w4) ** 2)
    if f5 is not None:
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        h *= (w5 / w6) ** 2 * (1 + s / (q5 * w5) + (s / w5) ** 2) / (1 + s / (q6 * w6) + (s / w6) ** 2)
    return np.abs(h) ** 2


def road_psd(profile, f, v):
    """ISO 8608 temporal displacement PSD Gd(f/V)/V, zero outside [n_min, n_max]."""
    n = f / v
    gd = profile["gd_n0_m3"] * (n / profile["n0_cycle_per_m"]) ** (-profile["waviness"])
    inside = (n >= profile["n_min_cycle_per_m"]) & (n <= profile["n_max_cycle_per_m"])
    return np.where(inside, gd, 0.0) / v


def log_trapezoid_weights(f):
    h = np.log(f[-1] / f[0]) / (len(f) - 1)
    w = h * f
    w[0] *= 0.5
    w[-1] *= 0.5
    return w


def numpy_study(inputs):
    """The ISO mode's (rms, weighted_rms), shape (roads, loads, speeds, outputs)."""
    f, speeds, profiles, weightings, per_load = inputs
    w = 2 * np.pi * f
    wq = log_trapezoid_weights(f)
    w2 = np.array([weighting_squared(name, f) for name in weightings])  # (O, F)
    shape = (len(profiles), len(per_load), len(speeds), len(weightings))
    rms, wrms = np.empty(shape), np.empty(shape)
    for li, (mats, maps, rows, offsets) in enumerate(per_load):
        ww = w[:, None, None]
        a = mats["K"] - ww**2 * mats["M"] + 1j * ww * mats["C"]
        b = mats["Kq"] + 1j * ww * mats["Cq"]
        x = np.linalg.solve(a, b)  # (F, N, R)
        orow = maps["displacement"][rows] - ww**2 * maps["acceleration"][rows] + 1j * ww * maps["velocity"][rows]
        h = orow @ x + (maps["road"][rows] + 1j * ww * maps["road_rate"][rows])  # (F, O, R)
        for si, kmh in enumerate(speeds):
            v = kmh / 3.6
            delay = np.exp(-1j * w[:, None] * offsets[None, :] / v)  # (F, R)
            h2 = np.abs(np.einsum("for,fr->of", h, delay)) ** 2  # (O, F)
            for ri, profile in enumerate(profiles):
                g = road_psd(profile, f, v) * wq
                rms[ri, li, si] = np.sqrt(h2 @ g)
                wrms[ri, li, si] = np.sqrt((h2 * w2) @ g)
    return rms, wrms


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--study", default=os.path.join(ROOT, "studies", "table5.yaml"))
    a = ap.parse_args()
    try:
        import ridegen
    except ImportError:
        sys.exit("build the Python package first: see docs/python.md (maturin develop --release)")
    os.chdir(ROOT)
    ours = []
    for _ in range(a.repeat):
        t = time.perf_counter()
        result = ridegen.study(a.study)
        ours.append(time.perf_counter() - t)
    f = result["frequencies_hz"]
    per_load = []
    for overrides in result["load_set"]:
        m = ridegen.load(result["model"], set=overrides)
        rows = [m.outputs.index(name) for name in result["outputs"]]
        per_load.append((m.matrices(), m.output_maps(), rows, m.input_offsets_m))
    inputs = (f, result["speeds_kmh"], result["road_profiles"], result["weightings"], per_load)
    peer = []
    for _ in range(a.repeat):
        t = time.perf_counter()
        rms, wrms = numpy_study(inputs)
        peer.append(time.perf_counter() - t)
    iso = result["modes"]["iso8608"]
    diff = max(
        float(np.max(np.abs(rms / iso["rms"] - 1))),
        float(np.max(np.abs(wrms / iso["weighted_rms"] - 1))),
    )
    o, p = statistics.median(ours), statistics.median(peer)
    cases = rms.size
    print(f"study {result['study']}: {rms.shape[0]} roads x {rms.shape[1]} loads x {rms.shape[2]} speeds, "
          f"{rms.shape[3]} outputs ({cases} values), {len(f)} frequencies, median of {a.repeat}")
    print(f"ridegen.study (parse, derive, modes, both modes, all cases): {o * 1e3:8.1f} ms")
    print(f"NumPy batched solve on the same matrices (ISO mode only):    {p * 1e3:8.1f} ms")
    print(f"ratio NumPy / ridegen: {p / o:.1f}x")
    print(f"largest relative difference of the r.m.s. values: {diff:.2e}")
    if not diff < 1e-6:
        sys.exit("the two computations disagree: the timing would compare different work")


if __name__ == "__main__":
    main()
