"""The explorer's two charts over the whole lever range, for the browser to switch between as the
lever slider moves (:func:`.live_chart.figure_frames`): the envelopes of every lever length in one
batched :func:`~designspace.design.evaluate.envelope` call (the lever length is the only
parameter the lever changes: :func:`~designspace.design.evaluate.resolve` passes it through), each
drawn by the same record builders as the page's own charts."""

from __future__ import annotations

import numpy as np

from ..design.evaluate import envelope, resolve
from .figures import envelopes_spec
from .side_view import side_view_spec


def lever_envelopes(design, requirements, catalogs, levers_m) -> list[dict]:
    """The envelope of ``design`` at each lever length in ``levers_m`` [m], as
    :func:`~designspace.design.evaluate.evaluate` computes it for one design."""
    p = resolve(design, catalogs).as_dict()
    levers = np.asarray(levers_m, dtype=float)
    p["lever_length_m"] = levers[:, None]
    env = envelope(p, requirements)
    n = len(levers)
    return [
        {
            k: (v[i] if isinstance(v, np.ndarray) and v.ndim == 2 and v.shape[0] == n else v)
            for k, v in env.items()
        }
        for i in range(n)
    ]


def lever_sweep(design, requirements, catalogs, levers_m, names, others=None):
    """The envelopes chart's and the side view's records at each lever length in ``levers_m`` [m]
    (``names[k]``: the design's name at ``levers_m[k]``; ``others``: the compared designs'
    envelopes by label, as :func:`.figures.envelopes_spec` takes them)."""
    envs, sides = [], []
    for lever, name, env in zip(
        levers_m, names, lever_envelopes(design, requirements, catalogs, levers_m)
    ):
        envs.append(
            envelopes_spec(env, requirements, name=None if not others else name, others=others)
        )
        geometry = design.geometry.model_copy(update={"lever_length_m": float(lever)})
        at = design.model_copy(update={"geometry": geometry, "name": name})
        sides.append(side_view_spec(at, requirements))
    return envs, sides
