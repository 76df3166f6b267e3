#!/usr/bin/env python3
"""The FMU check CI runs (docs/fmi.md): ridegen FMUs in fmpy, the reference Python importer.

1. `ridegen fmu` exports the bundled tractor semi-trailer and the quarter car;
   fmpy validates each FMU (`fmpy.validation.validate_fmu`: the XML schema, names, model
   structure, start values, causality/variability, units).
2. fmpy drives each FMU on a given road input (per contact: a sum of sines with seeded phases,
   r and its exact rate), setting the inputs at each communication point and then reading the
   outputs; `ridegen simulate --road-input` runs on the same input file with the same step.
   Every output at every sample agrees to 1e-9 of the output's r.m.s.
   fmpy's own `simulate_fmu` (which reads the outputs before it sets the next inputs, a
   zero-order hold) runs too; its difference is printed, not held to 1e-9.
3. A mass is changed through FMI in step mode (the quarter car's sprung mass doubled); the
   body mode seen in the response to a bump moves down as `ridegen modes --set` predicts.

Usage: check_fmu.py --ridegen target/debug/ridegen --workdir DIR [--root REPO]
Needs numpy and fmpy (`python3 -m pip install fmpy`); the ridegen-fmu library beside the
ridegen binary (or RIDEGEN_FMU_LIBRARY).
"""

import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu
from fmpy import simulate_fmu

RATE = 500.0
SAMPLES = 2000
TOLERANCE = 1e-9

failures = []


def check(ok, message):
    print(("ok   " if ok else "FAIL ") + message)
    if not ok:
        failures.append(message)


def run(cmd):
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"command failed ({result.returncode}): {' '.join(cmd)}\n{result.stderr}")
    return result.stdout


def variables(md):
    """(inputs, outputs, parameters) as lists of model variables."""
    mv = md.modelVariables
    return (
        [v for v in mv if v.causality == "input"],
        [v for v in mv if v.causality == "output"],
        {v.name: v for v in mv if v.causality == "parameter"},
    )


def road_input(contacts, path):
    """Writes the road input CSV; returns {input name: series}."""
    rng = np.random.default_rng(1)
    t = np.arange(SAMPLES) / RATE
    series = {}
    for j, c in enumerate(contacts):
        r = np.zeros_like(t)
        rd = np.zeros_like(t)
        for f in (0.9, 2.3, 5.1, 11.7):
            a = 0.004 / f
            w = 2 * math.pi * f * (1 + 0.05 * j)
            p = rng.uniform(0, 2 * math.pi)
            r += a * np.sin(w * t + p)
            rd += a * w * np.cos(w * t + p)
        series[f"r_{c}"] = r
        series[f"rd_{c}"] = rd
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s"] + [f"r_{c}_m" for c in contacts] + [f"rd_{c}_m_per_s" for c in contacts])
        for i in range(SAMPLES):
            w.writerow([repr(float(t[i]))] + [repr(float(series[f"r_{c}"][i])) for c in contacts]
                       + [repr(float(series[f"rd_{c}"][i])) for c in contacts])
    return t, series


def csv_column(name, unit):
    """The `ridegen simulate` CSV column of an output (simulate::write_csv)."""
    return name + "_" + unit.replace("/s^2", "_s2").replace("/", "_per_").replace("*", "_").replace("^", "")


class Instance:
    """One FMU instance driven through fmpy's low-level FMI 3 API."""

    def __init__(self, fmu_path, unzip, name):
        md = read_model_description(fmu_path)
        self.md = md
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzip,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.time = 0.0

    def run(self, inputs, outputs, u, h, set_at=None):
        """u: {input name: series}; returns an array samples × outputs. set_at: (step index,
        {vr: value}) set in step mode after that doStep, before the inputs."""
        f = self.fmu
        in_vrs = [v.valueReference for v in inputs]
        out_vrs = [v.valueReference for v in outputs]
        n = len(next(iter(u.values())))
        f.enterInitializationMode(startTime=0.0)
        f.setFloat64(in_vrs, [u[v.name][0] for v in inputs])
        f.exitInitializationMode()
        y = [f.getFloat64(out_vrs)]
        for i in range(1, n):
            f.doStep(currentCommunicationPoint=(i - 1) * h, communicationStepSize=h)
            if set_at is not None and set_at[0] == i:
                f.setFloat64(list(set_at[1].keys()), list(set_at[1].values()))
            f.setFloat64(in_vrs, [u[v.name][i] for v in inputs])
            y.append(f.getFloat64(out_vrs))
        f.terminate()
        f.freeInstance()
        return np.array(y)


def compare_with_simulate(ridegen, root, work, model_file):
    model = os.path.join(root, "models", model_file)
    stem = os.path.splitext(model_file)[0]
    fmu_path = os.path.join(work, stem + ".fmu")
    run([ridegen, "fmu", model, "--out", fmu_path, "--step", repr(1 / RATE)])
    problems = validate_fmu(fmu_path)
    check(problems == [], f"{stem}: fmpy.validate_fmu finds no problem {problems if problems else ''}")
    md = read_model_description(fmu_path, validate=True)
    inputs, outputs, params = variables(md)
    contacts = [v.name[2:] for v in inputs if v.name.startswith("r_")]
    input_csv = os.path.join(work, stem + "-road.csv")
    _, u = road_input(contacts, input_csv)
    sim_csv = os.path.join(work, stem + "-simulate.csv")
    run([ridegen, "simulate", model, "--road-input", input_csv, "--rate", repr(RATE), "--out", sim_csv])
    with open(sim_csv) as f:
        rows = list(csv.DictReader(f))
    check(len(rows) == SAMPLES, f"{stem}: ridegen simulate wrote {len(rows)} samples of {SAMPLES}")

    unzip = extract(fmu_path)
    try:
        y = Instance(fmu_path, unzip, "check").run(inputs, outputs, u, 1 / RATE)
        worst = 0.0
        for k, o in enumerate(outputs):
            want = np.array([float(r[csv_column(o.name, o.unit)]) for r in rows])
            rms = math.sqrt(float(np.mean(want ** 2)))
            err = float(np.max(np.abs(y[:, k] - want))) / rms
            if not (rms > 0 and err <= TOLERANCE):  # NaN fails
                check(False, f"{stem}: {o.name}: max |FMU - simulate| / rms = {err:e} (rms {rms:e})")
            worst = max(worst, err) if not math.isnan(err) else float("nan")
        check(worst <= TOLERANCE,
              f"{stem}: fmpy-driven FMU vs ridegen simulate --road-input, {len(outputs)} outputs x "
              f"{SAMPLES} samples at {RATE:g} Hz: max |difference| / rms = {worst:.3e} (<= {TOLERANCE:g})")

        # fmpy's own master: inputs as a table, linear interpolation, outputs read after each
        # doStep before the next inputs are set.
        dtype = [("time", np.float64)] + [(v.name, np.float64) for v in inputs]
        signals = np.zeros(SAMPLES, dtype=dtype)
        signals["time"] = np.arange(SAMPLES) / RATE
        for v in inputs:
            signals[v.name] = u[v.name]
        res = simulate_fmu(unzip, stop_time=(SAMPLES - 1) / RATE,
                           output_interval=1 / RATE, input=signals,
                           output=[o.name for o in outputs], validate=True)
        zoh = 0.0
        for o in outputs:
            want = np.array([float(r[csv_column(o.name, o.unit)]) for r in rows])
            got = res[o.name][: len(want)]
            rms = math.sqrt(float(np.mean(want ** 2)))
            zoh = max(zoh, float(np.max(np.abs(got - want[: len(got)]))) / rms)
        check(math.isfinite(zoh) and len(res) == SAMPLES,
              f"{stem}: fmpy.simulate_fmu ran {len(res)} samples; its zero-order-hold recording "
              f"differs from simulate by max {zoh:.3e} of the r.m.s. (the input lags one step)")
    finally:
        shutil.rmtree(unzip, ignore_errors=True)
    return fmu_path


def mass_changes_the_mode(ridegen, root, work):
    """The quarter car's sprung mass doubled through FMI (in step mode, before a bump)."""
    model = os.path.join(root, "models", "quarter_car.yaml")
    fmu_path = os.path.join(work, "quarter_car.fmu")
    md = read_model_description(fmu_path)
    inputs, outputs, params = variables(md)
    m = params["m_s"]
    heavy = 2 * float(m.start)
    rate, seconds = 1000.0, 20.0
    n = int(rate * seconds)
    t = np.arange(n) / rate
    # A 0.1 s, 10 mm cosine bump at t = 0.1 s.
    a, t0, d = 0.01, 0.1, 0.1
    inside = (t >= t0) & (t <= t0 + d)
    r = np.where(inside, a * (1 - np.cos(2 * np.pi * (t - t0) / d)) / 2, 0.0)
    rd = np.where(inside, a * np.pi / d * np.sin(2 * np.pi * (t - t0) / d), 0.0)
    u = {inputs[0].name: r, inputs[1].name: rd}
    travel = [o for o in outputs if o.unit == "m"]
    unzip = extract(fmu_path)
    try:
        base = Instance(fmu_path, unzip, "base").run(inputs, travel, u, 1 / rate)
        changed = Instance(fmu_path, unzip, "heavy").run(inputs, travel, u, 1 / rate,
                                                          set_at=(50, {m.valueReference: heavy}))
    finally:
        shutil.rmtree(unzip, ignore_errors=True)

    def peak_hz(y):
        spectrum = np.abs(np.fft.rfft(y, 16 * len(y)))
        f = np.fft.rfftfreq(16 * len(y), 1 / rate)
        band = (f > 0.2) & (f < 4.0)
        return float(f[band][np.argmax(spectrum[band])])

    def body_mode(extra):
        modes = json.loads(run([ridegen, "modes", model, "--format", "json"] + extra))["modes"]
        return min(mm["damped_hz"] for mm in modes if not mm["rigid_body"])

    f0, f1 = peak_hz(base[:, 0]), peak_hz(changed[:, 0])
    m0, m1 = body_mode([]), body_mode(["--set", f"m_s={heavy!r}"])
    check(f1 < f0, f"m_s {m.start} -> {heavy} kg through FMI: the response's body-mode peak moves "
                   f"down, {f0:.3f} -> {f1:.3f} Hz")
    ratio, predicted = f1 / f0, m1 / m0
    check(abs(ratio / predicted - 1) < 0.1,
          f"  ratio {ratio:.3f} vs ridegen modes --set: {m0:.3f} -> {m1:.3f} Hz, ratio {predicted:.3f} "
          f"(within 10 %)")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ridegen", required=True, help="the ridegen binary")
    p.add_argument("--workdir", help="folder for the FMUs and CSVs (default: a temporary one)")
    p.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."),
                   help="the repository (models/)")
    args = p.parse_args()
    work = args.workdir or tempfile.mkdtemp(prefix="ridegen-fmu-check-")
    os.makedirs(work, exist_ok=True)
    for model in ("tractor_semitrailer.yaml", "quarter_car.yaml", "tractor_semitrailer_nonlinear.yaml",
                  "tractor_semitrailer_3d.yaml", "rigid_truck_cab_3d.yaml"):
        compare_with_simulate(args.ridegen, args.root, work, model)
    mass_changes_the_mode(args.ridegen, args.root, work)
    if failures:
        sys.exit(f"{len(failures)} FMU check(s) failed")
    print("FMU checks passed")


if __name__ == "__main__":
    main()
