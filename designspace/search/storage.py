"""Where studies live: the storage URL (a local SQLite file by default, a PostgreSQL server when
many workers share one study), opening it without creating what a reader should not, and the
lock that lets two runs create one SQLite database at once."""

from __future__ import annotations

import contextlib
import fcntl
import os
import time
from pathlib import Path
from typing import Any

import optuna

from ..errors import SearchError

HEARTBEAT_S = 2  # seconds between a worker's heartbeats

DEFAULT_STORAGE = "sqlite:///.designspace/studies.db"
HEARTBEAT_S = 2


def quiet_optuna() -> None:
    """Optuna's experimental-feature notices and per-trial log lines are not for our users."""
    import warnings

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    warnings.filterwarnings("ignore", category=FutureWarning, module="optuna")


def storage_url(url: str | None) -> str:
    return url or os.environ.get("DESIGNSPACE_STORAGE") or DEFAULT_STORAGE


def _sqlite_path(url: str) -> Path | None:
    return Path(url.removeprefix("sqlite:///")) if url.startswith("sqlite:///") else None


@contextlib.contextmanager
def _creation_lock(url: str):
    """Serialise creating a storage's tables and a study on one SQLite file: two processes that
    create them at once would both insert the schema version (``UNIQUE constraint failed:
    alembic_version``). A server storage retries instead (:func:`open_storage`)."""
    path = _sqlite_path(url)
    if path is None:
        yield
        return
    with open(path.with_name(path.name + ".lock"), "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def open_storage(
    url: str | None = None, heartbeat_s: int | None = None, create: bool = False
) -> optuna.storages.RDBStorage:
    """The RDB storage at ``url`` (a local SQLite file by default), with heartbeats and retries.

    Parameters
    ----------
    url : str, optional
        ``sqlite:///FILE`` or ``postgresql://...``; None: ``$DESIGNSPACE_STORAGE`` or the default
        local file.
    heartbeat_s : int, optional
        Worker heartbeat interval [s].
    create : bool
        Whether a SQLite file that does not exist yet may be created (``optimize``); reading
        commands (``pareto``, ``export``, the dashboard) refuse a missing file instead of leaving an
        empty database behind. A missing folder is refused either way, except the default store's
        own ``.designspace/``.
    """
    url = storage_url(url)
    default = url == DEFAULT_STORAGE
    hb = heartbeat_s or HEARTBEAT_S
    kwargs: dict[str, Any] = {}
    path = _sqlite_path(url)
    if path is not None:
        if not path.exists() and not create:
            raise SearchError(f"--storage {url}: no such database (run optimize to create it)")
        if not path.parent.is_dir():
            if not default:
                raise SearchError(f"--storage {url}: folder {path.parent} does not exist")
            path.parent.mkdir(parents=True, exist_ok=True)
        kwargs["engine_kwargs"] = {"connect_args": {"timeout": 60}}
    elif not url.startswith(("postgresql://", "postgresql+psycopg2://", "mysql://")):
        raise SearchError(f"--storage {url!r}: not a sqlite:/// or postgresql:// URL")
    quiet_optuna()
    if url.startswith(
        "postgresql://"
    ):  # SQLAlchemy's default driver is psycopg 3; ours is psycopg2
        url = "postgresql+psycopg2://" + url.removeprefix("postgresql://")
    for attempt in range(5):
        try:
            # only a run that may create the tables locks (a reader may lack folder access)
            with _creation_lock(url) if create else contextlib.nullcontext():
                return optuna.storages.RDBStorage(
                    url,
                    heartbeat_interval=hb,
                    grace_period=3 * hb,
                    heartbeat_stale_trial_callback=optuna.storages.RetryHeartbeatStaleTrialCallback(
                        max_retry=3
                    ),
                    **kwargs,
                )
        except Exception as exc:  # sqlalchemy's OperationalError and friends: one line
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            if attempt < 4 and ("UNIQUE" in first or "already exists" in first):
                time.sleep(0.2 * (attempt + 1))  # another process created the tables meanwhile
                continue
            raise SearchError(
                f"--storage {_safe(url)}: cannot open the storage ({first[:200]})"
            ) from None
    raise AssertionError("unreachable")


def _safe(url: str) -> str:
    """The URL without its password."""
    if "@" in url and "://" in url:
        scheme, rest = url.split("://", 1)
        creds, host = rest.rsplit("@", 1)
        if ":" in creds:
            creds = creds.split(":")[0] + ":***"
        return f"{scheme}://{creds}@{host}"
    return url
