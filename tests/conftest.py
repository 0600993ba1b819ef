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
