"""The standard cases of the virtual rig: each effect's own standard test (``Effect.case``), in the
library's order, at the sizes the paper gives where it gives them (§6: 0.19 N m Coulomb of which
0.075 is the motor's, 0.03 N m per 100 rpm, sigma0 0.5 N m/deg, K_m 1.27, backlash 0.1 mm, 5.6
kN/mm; the rest are sizes of our choosing), with the tolerance each parameter is recovered within.
"""

from __future__ import annotations

from typing import Any

from ..model.effects import EFFECTS


def standard_cases() -> dict[str, tuple[dict, str, dict[str, Any], list[tuple]]]:
    """Every registered effect's standard case, in the library's order.

    An effect registered later, a user's own, is included from then on.

    Returns
    -------
    dict
        Effect name -> ``(effects, experiment, options, [(effect, parameter, value,
        tolerance)])``: the injected parameters (SI, the contract's names), the experiment, its
        options (durations [s], frequencies [Hz], amplitudes [rad]) and each parameter to recover
        with its relative tolerance [1].
    """
    return {
        e.name: (
            {k: dict(v) for k, v in e.case.effects.items()},
            e.case.experiment,
            dict(e.case.options),
            [(e.name, *x) for x in e.case.expect],
        )
        for e in EFFECTS.values()
        if e.case is not None
    }
