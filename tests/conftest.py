import shutil
from contextlib import contextmanager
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


@contextmanager
def serve_dashboard(
    env_extra: dict | None = None, timeout_s: float = 90.0, script=None, port: int | None = None
):
    """``make run``'s command on a free local port (or ``port``; or ``streamlit run script``);
    yields the base URL once the server answers its health check, and stops the server
    afterwards (tests and benchmarks/bench_browser.py)."""
    import os
    import socket
    import subprocess
    import sys
    import time
    import urllib.request

    if port is None:
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
    cmd = (
        [sys.executable, str(ROOT / "app" / "serve.py")]
        if script is None
        else [str(Path(sys.executable).parent / "streamlit"), "run", str(script)]
    )
    cmd += ["--server.headless", "true", "--server.port", str(port)]
    cmd += ["--server.address", "127.0.0.1", "--browser.gatherUsageStats", "false"]
    env = {**os.environ, "PYTHONUNBUFFERED": "1", **(env_extra or {})}
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.time() + timeout_s
        while True:
            try:
                with urllib.request.urlopen(f"{base}/_stcore/health", timeout=2):
                    break
            except OSError:
                if time.time() > deadline:
                    raise RuntimeError(f"no dashboard within {timeout_s:g} s") from None
                time.sleep(0.5)
        yield base
    finally:
        proc.terminate()
        proc.wait(timeout=30)
