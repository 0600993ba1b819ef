"""Model: the nominal prediction from the measured motion, the effect library (each effect a
complete plug-in: its columns, parameters, units and bounds, its rig term, its standard case and
its calibration) and the regression problem of one channel over all logs."""

# the library's effects register themselves on import, in this order (the loop tries candidates
# in registration order): every user of the registry sees them all
# isort: off
from . import friction, drivetrain, friction_shape, nuisance, position  # noqa: F401, E402
# isort: on
