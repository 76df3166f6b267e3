"""Shared fixtures: the repository root, and the `ridegen` command line to compare with.

The command line is found through RIDEGEN_BIN (CI sets it to the binary its build made);
without it, `target/debug/ridegen` (or under CARGO_TARGET_DIR) is used if it exists, else
`cargo run --bin ridegen` builds it. Nothing is downloaded.
"""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _cli_command():
    explicit = os.environ.get("RIDEGEN_BIN")
    if explicit:
        return [explicit]
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for profile in ("debug", "release"):
        binary = target / profile / "ridegen"
        if binary.is_file():
            return [str(binary)]
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.fail("no ridegen binary: set RIDEGEN_BIN or build it with `cargo build --bin ridegen`")
    return [cargo, "run", "--quiet", "--bin", "ridegen", "--"]


class Cli:
    """Runs the `ridegen` command line from the repository root."""

    def __init__(self):
        self.command = _cli_command()

    def run(self, *args, check=True):
        done = subprocess.run(
            self.command + [str(a) for a in args],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=600,
        )
        if check and done.returncode != 0:
            raise AssertionError(f"ridegen {' '.join(map(str, args))} failed ({done.returncode}):\n{done.stderr}")
        return done

    def json(self, *args, check=True):
        done = self.run(*args, "--format", "json", check=check)
        return json.loads(done.stdout)


@pytest.fixture(scope="session")
def cli():
    return Cli()


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    """Relative paths are the repository's, as for the command line."""
    monkeypatch.chdir(ROOT)


MODELS = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "models").glob("*.yaml"))
