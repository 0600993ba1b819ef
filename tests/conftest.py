import shutil
from pathlib import Path

import pytest

from designspace.catalogs import load_catalogs
from designspace.design.schema import load_design

ROOT = Path(__file__).resolve().parent.parent
DESIGN1 = ROOT / "designs" / "design1_scott_russell.yaml"
DESIGN2 = ROOT / "designs" / "design2_kempe.yaml"


@pytest.fixture(scope="session")
def catalogs():
    return load_catalogs()


@pytest.fixture(scope="session")
def design1():
    return load_design(DESIGN1)


@pytest.fixture(scope="session")
def design2():
    return load_design(DESIGN2)


@pytest.fixture
def catalog_copy(tmp_path):
    dst = tmp_path / "catalogs"
    shutil.copytree(ROOT / "catalogs", dst)
    return dst


def make_study(directory, name: str, trials: int = 40, seed: int = 1) -> str:
    """A small study in a SQLite file under ``directory`` (through the CLI); returns its URL."""
    import subprocess
    import sys

    url = f"sqlite:///{Path(directory) / 'studies.db'}"
    cmd = [
        sys.executable,
        "-m",
        "designspace.cli",
        "optimize",
        "--trials",
        str(trials),
        "--seed",
        str(seed),
        "--storage",
        url,
        "--study",
        name,
    ]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    return url
