"""Results: the diagnosis, the contract JSON, fitted models and their validation on other logs, and
the calibration written into a design."""
