"""Backlash estimate (paper §3.3.2). Lever loads are mechanism-specific: see
:meth:`designspace.models.mechanisms.Mechanism.lever_loads_N`."""

from __future__ import annotations


def backlash_m(clearances_m):
    """Worst-case lost motion: radial clearances of the joints in the power path, added [m]."""
    return sum(clearances_m)
