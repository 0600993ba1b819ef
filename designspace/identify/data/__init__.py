"""Data: the rig-log contract (columns, experiments, declared fields, sensors), the seat-log and
linear-axis readers, time windows, and the plausibility checks run before any fit."""
