"""Shared helpers: the CLI binary (built at the repository root if missing) and its runner."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cli_path():
    """The `gough` CLI: $GOUGH_CLI, or target/release/gough (built with cargo if missing)."""
    env = os.environ.get("GOUGH_CLI")
    if env:
        return Path(env)
    exe = ROOT / "target" / "release" / "gough"
    if not exe.exists():
        if shutil.which("cargo") is None:
            pytest.skip("the gough CLI is not built and cargo is not on PATH")
        subprocess.run(
            ["cargo", "build", "--release", "-p", "gough-cli"], cwd=ROOT, check=True
        )
    return exe


@pytest.fixture
def cli(cli_path, tmp_path):
    """Runs `gough ARGS -o FILE --quiet` and returns (parsed JSON, file text)."""

    def run(*args):
        out = tmp_path / "cli.json"
        subprocess.run(
            [str(cli_path), *args, "--quiet", "-o", str(out)],
            check=True,
            capture_output=True,
            text=True,
        )
        text = out.read_text()
        return json.loads(text), text

    return run


@pytest.fixture
def cli_error(cli_path):
    """Runs the CLI expecting a bad-input failure (exit code 2); returns its stderr."""

    def run(*args):
        p = subprocess.run(
            [str(cli_path), *args, "--quiet"], capture_output=True, text=True
        )
        assert p.returncode == 2, (p.returncode, p.stderr)
        return p.stderr

    return run
