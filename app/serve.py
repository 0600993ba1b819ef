"""``make run``'s entry: compute what the pages' first visits need, then serve the dashboard.

The models, plotly and the catalogues are imported and the ride sweep, the bump responses and the
default identification example are computed (:func:`designspace.reporting.precompute.warm`) in
this process before Streamlit starts in it, so that the server answers its health check only once
a first visit no longer waits for them. Arguments are Streamlit's own (``--server.port 8501``).

    python app/serve.py [streamlit options]
"""

from __future__ import annotations

import inspect
import sys
import time
from pathlib import Path

HOME = Path(__file__).resolve().parent / "Home.py"


def main(argv: list[str]) -> None:
    sys.path.insert(0, str(HOME.parent.parent))
    from designspace.reporting.precompute import warm

    t0 = time.perf_counter()
    warm(lambda text: print(f"designspace: {text}", file=sys.stderr, flush=True))
    print(
        f"designspace: ready in {time.perf_counter() - t0:.1f} s; starting the dashboard",
        file=sys.stderr,
        flush=True,
    )
    from streamlit.web import cli

    # Streamlit asks, on the first element a process draws, whether it runs in a REPL, and
    # inspect.stack() then resolves every loaded module's file (0.15-0.3 s with the models
    # loaded, on the first visit): resolved here once, inspect keeps what it found
    inspect.stack()

    # no usage statistics, whatever the folder it is started from (.streamlit/config.toml says
    # the same for `streamlit run` from the repository)
    # static serving: the plotly.js of the charts that update in place (reporting/live_chart.py)
    sys.argv = ["streamlit", "run", str(HOME), "--browser.gatherUsageStats", "false"]
    sys.argv += ["--server.enableStaticServing", "true", *argv]
    cli.main()


if __name__ == "__main__":
    main(sys.argv[1:])
