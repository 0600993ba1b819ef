"""Physical constants and unit factors used across the package (one place each)."""

from __future__ import annotations

import math

GRAVITY_M_S2 = 9.81
"""Standard gravity as the paper uses it [m/s^2] (1 g in Table 1 and every g-based figure)."""

RAD_S_PER_RPM = 2 * math.pi / 60
"""One revolution per minute in rad/s [rad/s]."""

RPM_PER_RAD_S = 60 / (2 * math.pi)
"""One rad/s in revolutions per minute [rpm]."""
