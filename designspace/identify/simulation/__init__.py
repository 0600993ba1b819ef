"""Simulation: the virtual rig that writes contract logs with any mix of effects, its standard
cases, the stress generator and scorer, and the design of the next experiment."""
