"""The matrices equal `ridegen matrices --format json`, and the frequency response equals a
dense NumPy solve on those matrices."""

import numpy as np
import pytest

import ridegen
from conftest import MODELS

KEYS = ["M", "C", "K", "Kq", "Cq"]


def test_every_bundled_model_is_tested():
    assert len(MODELS) >= 3


@pytest.mark.parametrize("path", MODELS)
def test_matrices_equal_the_command_line(cli, path):
    m = ridegen.load(path)
    mats = m.matrices()
    expected = cli.json("matrices", path)
    assert sorted(mats) == sorted(KEYS)
    assert m.coordinates == expected["coordinates"]
    assert m.inputs == expected["inputs"]
    n, r = len(m.coordinates), len(m.inputs)
    for key in KEYS:
        a = mats[key]
        assert a.dtype == np.float64
        assert a.shape == ((n, n) if key in ("M", "C", "K") else (n, r))
        want = np.array(expected[key], dtype=float)
        # The JSON holds the shortest digits that read back as the same double: exact.
        assert np.array_equal(a, want), key
        assert np.all(np.isfinite(a)), key
    assert np.array_equal(m.input_offsets_m, np.array(expected["input_offsets_m"]))
    maps = m.output_maps()
    assert m.outputs == [o["name"] for o in expected["outputs"]]
    for field in ("displacement", "velocity", "acceleration", "road", "road_rate"):
        want = np.array([o[field] for o in expected["outputs"]], dtype=float)
        assert np.array_equal(maps[field], want), field


def test_set_values_reach_the_matrices(cli):
    path = "models/tractor_semitrailer.yaml"
    m = ridegen.load(path, set={"m_s": 17790, "k_1": "400 N/mm"})
    expected = cli.json("matrices", path, "--set", "m_s=17790", "--set", "k_1=400N/mm")
    for key in KEYS:
        assert np.array_equal(m.matrices()[key], np.array(expected[key], dtype=float)), key
    default = ridegen.load(path).matrices()
    assert not np.array_equal(default["M"], m.matrices()["M"]), "m_s must change M"
    assert not np.array_equal(default["K"], m.matrices()["K"]), "k_1 must change K"
    assert dict(m.parameters)["k_1"] == 400e3


def numpy_receptance(m, f_hz):
    """H[k, o, j] by numpy.linalg.solve, batched over the frequencies."""
    mats, maps = m.matrices(), m.output_maps()
    w = 2 * np.pi * np.asarray(f_hz)[:, None, None]
    a = mats["K"] - w**2 * mats["M"] + 1j * w * mats["C"]
    b = mats["Kq"] + 1j * w * mats["Cq"]
    x = np.linalg.solve(a, b)  # (F, N, R)
    rows = maps["displacement"] - w**2 * maps["acceleration"] + 1j * w * maps["velocity"]
    return rows @ x + (maps["road"] + 1j * w * maps["road_rate"])


@pytest.mark.parametrize("path", MODELS)
def test_frequency_response_equals_a_numpy_solve(path):
    m = ridegen.load(path)
    f = np.concatenate([[0.0], np.geomspace(0.1, 100.0, 97)])
    h = m.frequency_response(f)
    assert h.dtype == np.complex128
    assert h.shape == (len(f), len(m.outputs), len(m.inputs))
    want = numpy_receptance(m, f)
    # Relative to each output's largest value at each frequency (entries that cancel to
    # nearly zero carry no relative digits), with a floor at the rounding of that output's
    # peak (1e-14 of it: a value that is exactly zero in one solver and 1e-16 in the other, a
    # relative displacement at 0 Hz). NaN anywhere fails.
    scale = np.max(np.abs(want), axis=2)
    floor = 1e-14 * np.max(scale, axis=0)
    diff = np.max(np.abs(h - want), axis=2)
    assert np.all(floor > 0)
    ok = diff <= 1e-10 * scale + floor
    worst = np.max(diff / (scale + floor))
    assert np.all(ok), f"worst relative error {worst:.3e}"


def test_frequency_response_reads_any_float_array():
    m = ridegen.load("models/quarter_car.yaml")
    f = np.geomspace(0.5, 50.0, 20)
    base = m.frequency_response(f)
    assert np.array_equal(m.frequency_response(list(f)), base)
    strided = np.repeat(f, 2)[::2]
    assert not strided.flags["C_CONTIGUOUS"] or strided.base is not None
    assert np.array_equal(m.frequency_response(strided), base)
    assert m.frequency_response(np.array([], dtype=float)).shape == (0, len(m.outputs), len(m.inputs))


@pytest.mark.parametrize("bad", [[np.nan], [-1.0], [np.inf]])
def test_frequency_response_refuses_bad_frequencies(bad):
    m = ridegen.load("models/quarter_car.yaml")
    with pytest.raises(ValueError, match="f_hz"):
        m.frequency_response(np.array(bad))
