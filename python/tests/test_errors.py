"""A bad model raises ridegen.ModelError with the location the command line reports."""

import re

import numpy as np
import pytest

import ridegen
from conftest import ROOT


def bad_quarter_car(tmp_path):
    """The quarter car with its axle on an unknown body; returns the file and that line."""
    lines = (ROOT / "models" / "quarter_car.yaml").read_text().splitlines()
    at = next(i for i, line in enumerate(lines) if line.strip() == "body: body" and lines[i - 1].strip() == "wheel:")
    lines[at] = lines[at].replace("body: body", "body: bodyy")
    path = tmp_path / "bad.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path, at + 1, lines[at].index("bodyy") + 1


def test_a_bad_model_raises_with_file_line_column_path_and_hint(tmp_path, cli):
    path, line, column = bad_quarter_car(tmp_path)
    with pytest.raises(ridegen.ModelError) as caught:
        ridegen.load(str(path))
    e = caught.value
    assert isinstance(e, ValueError)
    errors = [d for d in e.diagnostics if d.severity == "error"]
    assert len(errors) == 1
    d = errors[0]
    assert isinstance(d, ridegen.Diagnostic)
    assert d.file == str(path)
    assert d.line == line
    assert d.column == column
    assert d.path == "axles.wheel.body"
    assert "bodyy" in d.message
    assert d.hint is not None and "'body'" in d.hint
    assert f"{path}:{line}:{column}" in str(e)
    assert "axles.wheel.body" in str(e) and d.hint in str(e)
    # The same diagnostics, field for field, as the command line's JSON error object.
    done = cli.run("check", path, "--format", "json", check=False)
    assert done.returncode == 1
    import json

    expected = json.loads(done.stdout)
    assert expected["ok"] is False
    got = [
        {k: getattr(x, k) for k in ("severity", "file", "line", "column", "path", "message", "hint")}
        | {"notes": [{"line": l, "column": c, "message": m} for (l, c, m) in x.notes]}
        for x in e.diagnostics
    ]
    assert got == expected["diagnostics"]


def test_a_unit_mistake_notes_the_parameters_declaration(tmp_path, cli):
    """The second place a unit mistake involves, as the command line's JSON `notes`."""
    text = (ROOT / "models" / "quarter_car.yaml").read_text()
    assert "k_s: {value: 16, unit: N/mm" in text
    path = tmp_path / "ks.yaml"
    path.write_text(text.replace("k_s: {value: 16, unit: N/mm", "k_s: {value: 16, unit: N*s/mm"))
    declared = next(i for i, l in enumerate(path.read_text().splitlines(), 1) if "k_s: {value: 16" in l)
    with pytest.raises(ridegen.ModelError) as e:
        ridegen.load(str(path))
    (d,) = e.value.diagnostics
    assert d.notes == [(declared, 3, "'k_s' is declared here in N*s/mm: a damping coefficient (kg*s^-1)")]
    assert f"ks.yaml:{declared}:3" in str(e.value)
    import json

    done = cli.run("check", str(path), "--format", "json", check=False)
    assert json.loads(done.stdout)["diagnostics"][0]["notes"] == [
        {"line": declared, "column": 3, "message": d.notes[0][2]}
    ]


def test_a_bad_study_raises_located(tmp_path):
    text = (ROOT / "studies" / "table5.yaml").read_text()
    text = text.replace("../models/tractor_semitrailer.yaml", str(ROOT / "models" / "tractor_semitrailer.yaml"))
    assert "speeds_kmh: [40, 50, 60]" in text
    text = text.replace("speeds_kmh: [40, 50, 60]", "speeds_kmh: [40, fast, 60]")
    path = tmp_path / "study.yaml"
    path.write_text(text)
    line = text.splitlines().index("speeds_kmh: [40, fast, 60]") + 1
    with pytest.raises(ridegen.ModelError) as caught:
        ridegen.study(path)
    located = [d for d in caught.value.diagnostics if d.line == line]
    assert located, caught.value.diagnostics
    assert located[0].file == str(path) and located[0].path.startswith("speeds_kmh")


def test_a_missing_file_and_a_bad_set_value_are_model_errors_without_a_line(tmp_path):
    missing = tmp_path / "none.yaml"
    with pytest.raises(ridegen.ModelError) as caught:
        ridegen.load(missing)
    (d,) = caught.value.diagnostics
    assert d.file == str(missing) and d.line is None and d.column is None and d.path is None
    with pytest.raises(ridegen.ModelError, match=re.escape("m_ss")) as caught:
        ridegen.load("models/tractor_semitrailer.yaml", set={"m_ss": 1.0})
    assert "m_s" in str(caught.value), "the suggestion"
    with pytest.raises(ridegen.ModelError, match="must be positive"):
        ridegen.load("models/tractor_semitrailer.yaml", set={"m_s": -1.0})
    with pytest.raises(ValueError, match="set="):
        ridegen.load("models/tractor_semitrailer.yaml", set={"m_s": [1]})


def test_bad_arguments_raise_value_errors_not_panics():
    m = ridegen.load("models/quarter_car.yaml")
    with pytest.raises(ValueError, match="road"):
        m.response(road="iso8608:Z", speed_kmh=50)
    with pytest.raises(ValueError, match="speed"):
        m.response(road="iso8608:B", speed_kmh=-5)
    with pytest.raises(ValueError, match="unknown output"):
        m.response(weighting={"body_vertcal": "Wk"})
    with pytest.raises(ValueError, match="points"):
        m.response(points=1)
    with pytest.raises(ValueError, match="band"):
        m.response(band=(80.0, 0.5))
    with pytest.raises(ValueError, match="weighting"):
        m.response(weighting={"body_vertical": "Wz"})
    with pytest.raises(ValueError, match="f_hz"):
        m.frequency_response(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="f_hz"):
        m.frequency_response(["a"])
    with pytest.raises(ValueError, match="shape"):
        m.simulate(np.zeros((100, 3)), 1000.0)
    with pytest.raises(ValueError, match="elevation_rate"):
        m.simulate(np.zeros((100, 1)), 1000.0, elevation_rate=np.zeros((99, 1)))
    with pytest.raises(ValueError, match="elevation"):
        m.simulate(np.zeros(100), 1000.0)
    with pytest.raises(ValueError, match="unknown output"):
        m.simulate(np.zeros((100, 1)), 1000.0, outputs=["tyre_force"])
    with pytest.raises(ValueError, match="rate_hz"):
        m.simulate(np.zeros((100, 1)), -1.0)
    with pytest.raises(ValueError, match="rate_hz"):
        m.simulate(np.zeros((100, 1)), 50.0)  # too low for the Wk filter
    with pytest.raises(ValueError):
        m.simulate(np.full((100, 1), np.nan), 1000.0)
    with pytest.raises(ValueError):
        m.simulate(np.zeros((0, 1)), 1000.0)


def test_a_value_set_refuses_is_refused_by_load_with_the_same_body(cli):
    """`set={'k_1': 1e200}` is refused as `--set k_1=1e200` is: the one validation's body,
    located at the parameter's declaration, after the origin as Python wrote it."""
    doc = cli.json("check", "models/tractor_semitrailer.yaml", "--set", "k_1=1e200", check=False)
    assert doc["ok"] is False
    (expected,) = doc["diagnostics"]
    prefix = "with --set k_1=1e200: "
    assert expected["message"].startswith(prefix)
    body = expected["message"][len(prefix):]
    assert "K[1, 1]" in body and "k_1 = 1e200 N/m" in body
    with pytest.raises(ridegen.ModelError) as caught:
        ridegen.load("models/tractor_semitrailer.yaml", set={"k_1": 1e200})
    assert body in str(caught.value)
    (d,) = caught.value.diagnostics
    assert d.message == "with set={'k_1': 1e200}: " + body
    assert (d.file, d.line, d.column, d.path, d.hint) == (
        expected["file"],
        expected["line"],
        expected["column"],
        expected["path"],
        expected["hint"],
    )
