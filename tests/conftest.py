"""Fixtures the Python tests share: the FMUs built once per session, the native simulator's
logs, and the repository's paths. The tools under test are the installed `bicopter_tools`
package (scripts/setup.sh installs it editable into .venv)."""
import os
import subprocess

import pytest

from bicopter_tools import ROOT

SIM = os.path.join(ROOT, "target", "release", "bicopter-sim")


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    """Both FMUs, built and packaged (scripts/build_fmus.sh), and bicopter-sim built (the
    campaign engine plans with it): paths by role."""
    dist = tmp_path_factory.mktemp("dist")
    subprocess.run(["nice", "-n", "10", os.path.join(ROOT, "scripts", "build_fmus.sh")], cwd=ROOT, check=True,
                   env={**os.environ, "DIST": str(dist)}, stdout=subprocess.DEVNULL)
    subprocess.run(["nice", "-n", "10", "cargo", "build", "--release", "-q", "-p", "sim"], cwd=ROOT, check=True)
    return {"controller": str(dist / "BicopterController.fmu"), "plant": str(dist / "BicopterPlant.fmu")}


@pytest.fixture(scope="session")
def native(tmp_path_factory):
    """The native simulator's logs of every scenario (`bicopter-sim all`)."""
    out = tmp_path_factory.mktemp("native")
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "sim"], cwd=ROOT, check=True)
    subprocess.run([SIM, "all", "--out-dir", str(out), "--quiet"], cwd=ROOT, check=True, capture_output=True)
    return out
