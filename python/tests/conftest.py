"""Fixtures: the CLI beside the module (SYLVA_CLI, default build/sylva), the shared real data
(SYLVA_SHARED_DATA, default ../shared/data beside the repository), and a 40-frame simulated sequence
made once per session. The tests compare each binding with the CLI on the same data."""

import json
import os
import pathlib
import subprocess

import pytest

import sylva

REPO = pathlib.Path(__file__).resolve().parents[2]
FRAMES = 40


def _cli_path():
    p = os.environ.get("SYLVA_CLI") or str(REPO / "build" / "sylva")
    if not os.path.exists(p):
        pytest.skip(f"the sylva CLI is not built ({p})")
    return p


class Cli:
    def __init__(self, path):
        self.path = path

    def __call__(self, *args, check=True):
        r = subprocess.run([self.path, *map(str, args)], capture_output=True, text=True, cwd=REPO)
        if check and r.returncode != 0:
            raise AssertionError(f"sylva {' '.join(map(str, args))} failed ({r.returncode}):\n{r.stderr}")
        return r

    def error(self, *args):
        """The one-line message after 'sylva: error: ' of a command that must fail."""
        r = self(*args, check=False)
        assert r.returncode != 0, f"sylva {args} should fail"
        lines = [l for l in r.stderr.splitlines() if l.startswith("sylva: error: ")]
        assert lines, r.stderr
        return lines[-1][len("sylva: error: "):]

    def report(self, *args):
        self(*args)
        out = pathlib.Path(args[args.index("--out") + 1])
        return json.loads((out / "report.json").read_text())


@pytest.fixture(scope="session")
def cli():
    return Cli(_cli_path())


@pytest.fixture(scope="session")
def shared():
    p = pathlib.Path(os.environ.get("SYLVA_SHARED_DATA") or REPO.parent / "shared" / "data")
    if not p.is_dir():
        pytest.skip(f"no shared data at {p}")
    return p


@pytest.fixture(scope="session")
def sequence(tmp_path_factory):
    """A 40-frame ugv-trail sequence (simulated through the binding)."""
    out = tmp_path_factory.mktemp("sim") / "ugv"
    summary = sylva.simulate(str(out), preset="ugv-trail", frames=FRAMES, seed=3)
    assert summary["frames"] == FRAMES
    return out


@pytest.fixture(scope="session")
def model():
    p = REPO / "models" / "traversability.pt"
    if not p.exists():
        pytest.skip("no shipped model")
    return p
