"""Every document Python returns that mirrors a `--format json` document of the command line is
that document: built by the same `ridegen_report` function and serialised by the same code, so
the keys and the values (floats exactly) are equal. On every bundled model (pitch-plane, 3-D,
nonlinear) and study."""

import shutil
from pathlib import Path

import pytest

import ridegen
from conftest import MODELS, ROOT

STUDIES = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "studies").glob("*.yaml"))

# The NumPy arrays `Model.response` adds to the command line's document.
RESPONSE_ARRAYS = ("frequencies_hz", "road_psd")


def response_document(got):
    """`Model.response`'s dict without the arrays it adds (the spectra)."""
    doc = {k: v for k, v in got.items() if k not in RESPONSE_ARRAYS}
    doc["outputs"] = {name: {k: v for k, v in o.items() if k != "psd"} for name, o in got["outputs"].items()}
    return doc


def test_the_bundled_models_include_a_3d_and_a_nonlinear_one():
    assert "models/rigid_truck_cab_3d.yaml" in MODELS
    assert "models/tractor_semitrailer_nonlinear.yaml" in MODELS


@pytest.mark.parametrize("path", MODELS)
def test_modes_is_the_command_lines_document(cli, path):
    assert ridegen.load(path).modes() == cli.json("modes", path)


@pytest.mark.parametrize("path", MODELS)
def test_static_is_the_command_lines_document(cli, path):
    assert ridegen.load(path).static() == cli.json("static", path)


@pytest.mark.parametrize("path", MODELS)
def test_response_is_the_command_lines_document_plus_its_spectra(cli, path):
    got = ridegen.load(path).response(road="iso8608:C", speed_kmh=70, points=300)
    want = cli.json("response", path, "--road", "iso8608:C", "--speed", "70", "--points", "300")
    assert response_document(got) == want
    assert list(got["outputs"]) == list(want["outputs"])
    assert all(len(o["psd"]) == len(got["frequencies_hz"]) == 300 for o in got["outputs"].values())


def test_response_with_options_is_the_command_lines_document(cli):
    path = "models/rigid_truck_cab_3d.yaml"
    m = ridegen.load(path, set={"m_c": 12000})
    got = m.response(road="gd0=3e-5,w=2.5", speed_kmh=45, points=200, coherence="uncorrelated", track_width=1.9)
    want = cli.json(
        "response", path, "--set", "m_c=12000", "--road", "gd0=3e-5,w=2.5", "--speed", "45", "--points", "200",
        "--coherence", "uncorrelated", "--track-width", "1.9",
    )
    assert response_document(got) == want
    assert want["tracks"]["coherence"] == "uncorrelated"


@pytest.mark.parametrize("path", MODELS)
def test_card_is_the_command_lines_card(cli, path):
    assert ridegen.load(path).card() == cli.run("card", path).stdout


@pytest.mark.parametrize("path", STUDIES)
def test_study_is_the_command_lines_document(cli, path, tmp_path):
    got = ridegen.study(path)
    want = cli.json("study", path, "--out", tmp_path / "results")
    # Python writes nothing: the one difference is the list of files written.
    assert got["files"] == [] and want["files"]
    want["files"] = []
    assert got == want


def edited_copy(tmp_path, source, old, new):
    text = (ROOT / source).read_text()
    assert old in text, old
    path = tmp_path / Path(source).name
    path.write_text(text.replace(old, new, 1))
    return path


def test_diff_is_the_command_lines_document(cli, tmp_path):
    old = "models/quarter_car.yaml"
    new = edited_copy(tmp_path, old, "k_s: {value: 16,", "k_s: {value: 18,")
    got = ridegen.diff(old, str(new))
    want = cli.json("diff", old, new)
    assert got == want
    assert got["changed"]


def test_diff_with_rules_and_a_study_is_the_command_lines_document(cli, tmp_path):
    old = "models/tractor_semitrailer.yaml"
    new = tmp_path / "same.yaml"
    shutil.copy(ROOT / old, new)
    got = ridegen.diff(old, str(new), study="studies/table5.yaml", fail_on="modes>2%,aw>5%")
    want = cli.json("diff", old, new, "--study", "studies/table5.yaml", "--fail-on", "modes>2%,aw>5%")
    assert got == want
    assert not got["changed"] and got["failed_rules"] == []
