"""Shared paths: the repository's fixtures (always there), the data sets (tests marked
``data`` are skipped without them, as the Rust suite ignores its data-set tests), and the
``pdr`` command line the tests compare against."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "fixtures"
DATA = Path(os.environ.get("PDR_DATA", ROOT.parent / "shared" / "data"))
ILC_B1 = FIXTURES / "ilc" / "site1" / "B1"
ILC_TRACE = ILC_B1 / "path_data_files" / "5dda14b6c5b77e0006b1753d.txt.gz"
NEXUS5 = FIXTURES / "attitude" / "Thibaud_Nexus5_NoDist_Texting"


@pytest.fixture(scope="session")
def cli():
    """The `pdr` binary: $PDR_BIN, else built with cargo (release, as the wheel is)."""
    exe = os.environ.get("PDR_BIN")
    if not exe:
        if shutil.which("cargo") is None:
            pytest.skip("no PDR_BIN and no cargo to build the pdr command line")
        subprocess.run(["cargo", "build", "-q", "--release", "--bin", "pdr"], cwd=ROOT, check=True)
        exe = str(ROOT / "target" / "release" / "pdr")

    def run(*args, **kw):
        return subprocess.run([exe, *map(str, args)], cwd=ROOT, capture_output=True, text=True, check=True, **kw).stdout

    return run


def needs_data(*parts):
    path = DATA.joinpath(*parts)
    return pytest.mark.skipif(not path.exists(), reason=f"needs the data sets: {path}")
