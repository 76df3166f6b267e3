"""`ridegen simulate --out FILE.npy`: NumPy reads the file ridegen writes as a structured array
whose fields are the CSV's columns, and every value equals the CSV's bit for bit (the CSV's
shortest digits read back to the same double), on every bundled model — the pitch-plane ones,
the nonlinear one and both 3-D models on two tracks."""

import csv

import numpy as np
import pytest

from conftest import MODELS


@pytest.mark.parametrize("model", MODELS)
def test_numpy_reads_the_npy_file_as_the_csv(cli, model, tmp_path):
    common = ["simulate", model, "--road", "iso8608:C", "--speed", "60", "--duration", "2",
              "--rate", "500", "--seed", "4"]
    c, n = tmp_path / "s.csv", tmp_path / "s.npy"
    summary_csv = cli.json(*common, "--out", c)
    summary_npy = cli.json(*common, "--out", n)
    assert summary_csv["csv"] == str(c) and summary_csv["npy"] is None
    assert summary_npy["npy"] == str(n) and summary_npy["csv"] is None
    assert summary_npy["outputs"] == summary_csv["outputs"], "the format changes no metric"
    with open(c, newline="") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    a = np.load(n)
    assert a.dtype.names == tuple(header)
    assert a.shape == (values.shape[0],)
    for k, name in enumerate(header):
        assert a.dtype.fields[name][0] == np.dtype("<f8")
        np.testing.assert_array_equal(a[name], values[:, k], err_msg=name)
    assert np.all(np.isfinite(a["time_s"]))


def test_pandas_style_table_from_the_npy_file(cli, tmp_path):
    """A structured array is a table: its records convert to a 2-D float array column by
    column, the shape NumPy users (and `pandas.DataFrame(np.load(path))`) take."""
    n = tmp_path / "q.npy"
    cli.json("simulate", "models/quarter_car.yaml", "--road", "iso8608:B", "--speed", "50",
             "--duration", "1", "--rate", "400", "--seed", "1", "--out", n)
    a = np.load(n)
    table = np.column_stack([a[f] for f in a.dtype.names])
    assert table.shape == (400, len(a.dtype.names))
    np.testing.assert_allclose(np.diff(a["time_s"]), 1 / 400, rtol=1e-12)
