"""Pure physics models, one module per topic: no I/O, no catalogues, no designs.

Owns: carrier mechanisms (the one extension point for a new mechanism: kinematics, geometric
validity and the lever margin, the search's lever bounds and template, the label), the ball-screw
drive, the
torsion-spring set, drivetrain stiffness and the two-mass frequencies, lever loads, spindle checks,
ISO 8608 roads and ISO 2631 comfort weightings. Every function broadcasts over numpy arrays and,
where the optimiser needs it, accepts CasADi symbols (through :mod:`designspace.models._math`).

May import: :mod:`designspace.errors`, :mod:`designspace.constants`, numpy, scipy, casadi.
"""
