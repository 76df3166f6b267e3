"""modes, static, response, simulate and study: against the command line and against
independent computations on the matrices."""

import numpy as np
import pytest

import ridegen
from conftest import MODELS, ROOT

TRACTOR = "models/tractor_semitrailer.yaml"


def close(a, b, rtol):
    """Elementwise |a − b| ≤ rtol·|b| (and finite: NaN fails)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= rtol * np.abs(b)))


def log_trapezoid_weights(f):
    """Quadrature weights of the trapezoidal rule in ln f on a log-spaced grid."""
    w = np.log(f[-1] / f[0]) / (len(f) - 1) * f
    w[[0, -1]] *= 0.5
    return w


@pytest.mark.parametrize("path", MODELS)
def test_modes_equal_the_command_line_and_the_eigenvalues_of_the_matrices(cli, path):
    m = ridegen.load(path)
    got = m.modes()
    want = cli.json("modes", path)
    assert got == want
    assert got["coordinates"] == m.coordinates
    assert len(got["modes"]) == len(m.coordinates)
    assert all(list(x["shape"]) == m.coordinates for x in got["modes"])
    # Independently: the undamped frequencies are the eigenvalues of M⁻¹K.
    mats = m.matrices()
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(mats["M"], mats["K"])).real)
    f = np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)
    assert close([x["undamped_hz"] for x in got["modes"]], f, 1e-8)


@pytest.mark.parametrize("path", MODELS)
def test_static_loads_sum_to_the_weight_and_equal_the_command_line(cli, path):
    m = ridegen.load(path)
    got = m.static()
    want = cli.json("static", path)
    assert got == want
    total = sum(c["load_n"] for c in got["contacts"])
    assert abs(total - got["total_weight_n"]) <= 1e-9 * got["total_weight_n"]
    assert got["total_weight_n"] > 0
    assert list(got["deflections"]) == m.coordinates


def test_static_weight_follows_a_set_mass():
    a = ridegen.load(TRACTOR).static()["total_weight_n"]
    b = ridegen.load(TRACTOR, set={"m_s": 17790}).static()["total_weight_n"]
    assert close(a - b, 9.80665 * (33400 - 17790), 1e-9)


def test_response_equals_the_command_line_and_the_frequency_response(cli):
    m = ridegen.load(TRACTOR, set={"m_s": 17790})
    got = m.response(road="iso8608:B", speed_kmh=50)
    want = cli.json("response", TRACTOR, "--set", "m_s=17790", "--road", "iso8608:B", "--speed", "50")
    assert got["speed_kmh"] == want["speed_kmh"]
    assert got["road"] == want["road"]
    assert list(got["outputs"]) == list(want["outputs"]) == m.outputs
    for name, w in want["outputs"].items():
        g = got["outputs"][name]
        assert (g["rms"], g["weighted_rms"], g["weighting"]) == (w["rms"], w["weighted_rms"], w["weighting"])
    # Independently: each output's PSD is |Σ_j H_j e^{−iω d_j/V}|² G_r on the grid.
    f = got["frequencies_hz"]
    h = m.frequency_response(f)
    delay = np.exp(-2j * np.pi * f[:, None] * m.input_offsets_m[None, :] / (50 / 3.6))
    filtered = np.einsum("koj,kj->ko", h, delay)
    for o, name in enumerate(m.outputs):
        psd = np.abs(filtered[:, o]) ** 2 * got["road_psd"]
        assert close(got["outputs"][name]["psd"], psd, 1e-9), name
        # and its integral is the r.m.s.: the trapezoidal rule in ln f on the grid
        assert close(np.sqrt(np.sum(log_trapezoid_weights(f) * psd)), got["outputs"][name]["rms"], 1e-9)
        # against the plain trapezoidal rule in f, as a user would integrate it (to 1e-3)
        assert close(np.sqrt(np.sum(np.diff(f) * (psd[1:] + psd[:-1]) / 2)), got["outputs"][name]["rms"], 1e-3)


def test_simulate_on_a_zero_road_is_at_rest():
    m = ridegen.load(TRACTOR)
    sim = m.simulate(np.zeros((2000, len(m.inputs))), 1000.0)
    assert sim["time"][0] == 0.0 and close(sim["time"][1:], np.arange(1, 2000) / 1000.0, 1e-14)
    assert list(sim["outputs"]) == m.outputs
    for name, o in sim["outputs"].items():
        assert o["history"].shape == (2000,)
        assert np.array_equal(o["history"], np.zeros(2000)), name
        assert o["rms"] == 0.0 and o["a_w"] == 0.0 and o["vdv"] == 0.0
        assert (o["weighted"] is None) == (o["weighting"] == "none")


def test_simulate_of_a_sinusoid_settles_to_the_frequency_response():
    m = ridegen.load(TRACTOR)
    rate, f0, seconds, amp = 2000.0, 2.0, 40.0, 0.01
    t = np.arange(int(seconds * rate)) / rate
    contact = 2
    r = np.zeros((t.size, len(m.inputs)))
    rd = np.zeros_like(r)
    w = 2 * np.pi * f0
    r[:, contact] = amp * np.sin(w * t)
    rd[:, contact] = amp * w * np.cos(w * t)
    sim = m.simulate(r, rate, elevation_rate=rd)
    h = m.frequency_response(np.array([f0]))[0, :, contact]
    last = t >= seconds - 5.0  # ten periods, after the transient has died out
    basis = np.column_stack([np.sin(w * t[last]), np.cos(w * t[last])])
    for o, name in enumerate(m.outputs):
        y = sim["outputs"][name]["history"][last]
        (s, c), *_ = np.linalg.lstsq(basis, y, rcond=None)
        # y = Im(amp H e^{iωt}) = amp (Re H sin + Im H cos)
        got = complex(s, c) / amp
        assert abs(got - h[o]) <= 2e-3 * abs(h[o]), (name, got, h[o])


def test_simulate_computes_the_rate_by_numpy_gradient():
    m = ridegen.load("models/quarter_car.yaml")
    rng = np.random.default_rng(3)
    r = np.cumsum(rng.normal(scale=1e-4, size=(3000, 1)), axis=0)
    a = m.simulate(r, 1000.0)
    b = m.simulate(r, 1000.0, elevation_rate=np.gradient(r, 1 / 1000.0, axis=0))
    for name in m.outputs:
        assert np.array_equal(a["outputs"][name]["history"], b["outputs"][name]["history"])
    c = m.simulate(r, 1000.0, elevation_rate=np.zeros_like(r))
    assert not np.array_equal(a["outputs"]["body_vertical"]["history"], c["outputs"]["body_vertical"]["history"])
    only = m.simulate(r, 1000.0, outputs=["tire_force"])
    assert list(only["outputs"]) == ["tire_force"]
    assert np.array_equal(only["outputs"]["tire_force"]["history"], a["outputs"]["tire_force"]["history"])


def test_study_has_every_case_of_the_study_file():
    # Equality with the command line's document: test_documents.py.
    got = ridegen.study("studies/table5.yaml")
    assert got["study"] == "table5" and got["files"] == []
    assert list(got["modes"]) == ["iso8608", "calibrated"]
    for mode in got["modes"].values():
        assert len(mode["roads"]) == 3 and len(mode["cases"]) == 27
        cases = {(c["road"], c["load"], c["speed_kmh"]) for c in mode["cases"]}
        assert len(cases) == 27
        assert all(c["outputs"] and all(o["weighted_rms"] > 0 for o in c["outputs"].values()) for c in mode["cases"])
    assert len(got["time_domain"]["cases"]) == 27


def test_the_gil_is_released_while_a_study_runs(tmp_path):
    import threading
    import time

    # Table 5 on a 20 times finer grid: long enough to see the GIL held or not.
    text = (ROOT / "studies" / "table5.yaml").read_text()
    assert "grid: {points: 2000}" in text
    text = text.replace("grid: {points: 2000}", "grid: {points: 40000}")
    text = text.replace("../models/tractor_semitrailer.yaml", str(ROOT / "models" / "tractor_semitrailer.yaml"))
    study = tmp_path / "fine.yaml"
    study.write_text(text)
    done = threading.Event()
    spans = {}

    def work():
        t = time.perf_counter()
        ridegen.study(study)
        spans["study"] = time.perf_counter() - t
        done.set()

    worker = threading.Thread(target=work)
    last, gap = None, 0.0
    worker.start()
    while not done.is_set():
        now = time.perf_counter()
        if last is not None:
            gap = max(gap, now - last)
        last = now
    worker.join()
    # Held, the GIL would stop this loop for the whole study; released, the loop runs on
    # (the longest pause is a scheduling quantum, far below the study's duration).
    assert spans["study"] > 0.1
    assert gap < 0.5 * spans["study"], (gap, spans["study"])


def test_simulate_on_the_command_lines_road_matches_ridegen_simulate(cli, tmp_path):
    # `ridegen simulate` without a lead-in writes the elevations it fed the model; fed back
    # with rates by numpy.gradient (the command line uses the exact V·slope), the histories
    # agree to the finite difference's error, (ω/rate)²/6 ≤ 3e-3 at the road band's top and
    # far less where the response is (measured: 2e-4 of the peak, a_w to 1e-6).
    csv = tmp_path / "sim.csv"
    want = cli.json("simulate", TRACTOR, "--road", "iso8608:B", "--speed", "50", "--duration", "5",
                    "--rate", "2000", "--lead-in", "0", "--out", csv)
    header = csv.read_text().split("\n", 1)[0].split(",")
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    m = ridegen.load(TRACTOR)
    road = data[:, [header.index(f"r_{name}_m") for name in m.inputs]]
    got = m.simulate(road, 2000.0)
    assert close(got["time"], data[:, 0], 1e-12)
    units = {"m/s^2": "m_s2", "m": "m", "N": "N"}
    checked = 0
    for name, w in want["outputs"].items():
        column = next(c for c in header if c.startswith(name + "_") and c[len(name) + 1:] in units.values())
        y_cli = data[:, header.index(column)]
        y = got["outputs"][name]["history"]
        assert np.max(np.abs(y - y_cli)) <= 2e-3 * np.max(np.abs(y_cli)), name
        assert close(got["outputs"][name]["a_w"], w["a_w"], 1e-5), name
        checked += 1
    assert checked == len(m.outputs)


THREE_D = ["models/tractor_semitrailer_3d.yaml", "models/rigid_truck_cab_3d.yaml"]


@pytest.mark.parametrize("path", THREE_D)
@pytest.mark.parametrize("options", [{}, {"coherence": "identical"}, {"coherence": "uncorrelated"}, {"track_width": 2.2}])
def test_two_track_response_equals_the_command_line(cli, path, options):
    """A model with wheels at both sides runs on two tracks from Python as from the command
    line: the default (isotropic, each axle's own width) and every option."""
    m = ridegen.load(path)
    got = m.response(road="iso8608:C", speed_kmh=60, points=400, **options)
    flags = []
    if "coherence" in options:
        flags += ["--coherence", options["coherence"]]
    if "track_width" in options:
        flags += ["--track-width", options["track_width"]]
    want = cli.json("response", path, "--road", "iso8608:C", "--speed", "60", "--points", "400", *flags)
    assert got["tracks"] == want["tracks"]
    for name, w in want["outputs"].items():
        g = got["outputs"][name]
        assert (g["rms"], g["weighted_rms"]) == (w["rms"], w["weighted_rms"]), name


@pytest.mark.parametrize("path", THREE_D)
def test_uncorrelated_tracks_are_the_sum_of_the_sides_spectra(path):
    """Independently, in NumPy: on independent left and right tracks an output's PSD is the sum
    over the sides of |Σ_{j on the side} H_j e^{−iω d_j/V}|² G_r, from the per-contact transfer
    functions; identical tracks are |Σ_j H_j e^{−iω d_j/V}|² G_r."""
    m = ridegen.load(path)
    v = 60 / 3.6
    side = m.input_lateral_m > 0
    assert side.any() and (~side).any()
    for coherence, groups in [("uncorrelated", [side, ~side]), ("identical", [side | ~side])]:
        got = m.response(road="iso8608:C", speed_kmh=60, points=300, coherence=coherence)
        f = got["frequencies_hz"]
        h = m.frequency_response(f)
        delay = np.exp(-2j * np.pi * f[:, None] * m.input_offsets_m[None, :] / v)
        for o, name in enumerate(m.outputs):
            psd = sum(
                np.abs(np.einsum("kj,kj->k", h[:, o, :][:, g], delay[:, g])) ** 2 for g in groups
            ) * got["road_psd"]
            assert np.allclose(got["outputs"][name]["psd"], psd, rtol=1e-9, atol=1e-300), (coherence, name)


def test_a_pitch_plane_model_refuses_track_options():
    m = ridegen.load(TRACTOR)
    with pytest.raises(ValueError, match="coherence=.*one track"):
        m.response(coherence="isotropic")
    assert "tracks" not in m.response()


def test_road_input_has_the_iso_8608_variance_and_the_chosen_track_coherence():
    """ISO 8608 class C, Gd(n) = Gd(n0) (n/n0)^-2 on 0.011–2.83 cycle/m: each contact's elevation
    variance is ∫ Gd dn = Gd(n0) n0² (1/n_min − 1/n_max) (closed form here, not from ridegen) to
    the sampling error of one 2 km record; identical tracks put the same profile under both
    wheels of an axle, uncorrelated tracks two profiles whose correlation is near 0; the rear
    axle sees the front one's profile delayed by the wheelbase."""
    m = ridegen.load("models/rigid_truck_cab_3d.yaml")
    gd, n0, lo, hi = 256e-6, 0.1, 0.011, 2.83
    variance = gd * n0**2 * (1 / lo - 1 / hi)
    contacts = m.inputs
    for coherence in ["identical", "uncorrelated", "isotropic"]:
        r = m.road_input(road="iso8608:C", speed_kmh=72, duration_s=100, rate_hz=200, seed=4, coherence=coherence)
        z = r["elevation"]
        assert z.shape == (20000, len(contacts)) and r["contacts"] == contacts
        assert r["elevation_rate"].shape == z.shape
        for j in range(len(contacts)):
            assert abs(np.var(z[:, j]) / variance - 1) < 0.25, (coherence, contacts[j], np.var(z[:, j]) / variance)
        left, right = z[:, 0], z[:, 1]
        corr = np.corrcoef(left, right)[0, 1]
        if coherence == "identical":
            assert np.array_equal(left, right)
        elif coherence == "uncorrelated":
            assert abs(corr) < 0.2, corr
        else:
            assert 0.2 < corr < 0.999, corr
    # The elevation rate is the time derivative of the elevation (central differences at
    # 2 kHz, far above the road's 57 Hz at this speed).
    fine = m.road_input(road="iso8608:C", speed_kmh=72, duration_s=5, rate_hz=2000, seed=4)
    rd = np.gradient(fine["elevation"][:, 0], 1 / 2000)
    assert np.corrcoef(rd[1:-1], fine["elevation_rate"][1:-1, 0])[0, 1] > 0.999
    # Wheelbase delay: on one track width the rear left contact reads the front left's
    # profile 4.5 m (45 samples at 20 m/s and 200 Hz) later.
    r = m.road_input(road="iso8608:C", speed_kmh=72, duration_s=20, rate_hz=200, seed=4, track_width=1.93)
    z = r["elevation"]
    assert np.allclose(z[45:, 2], z[:-45, 0], rtol=0, atol=1e-9 * np.std(z[:, 0]))
    assert not np.allclose(z[45:, 3], z[:-45, 0], rtol=0, atol=1e-3 * np.std(z[:, 0]))
