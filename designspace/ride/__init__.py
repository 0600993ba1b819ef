"""Ride model: half-car + seat, LQR control, covariance analysis, scenarios and the comfort
trade-off.

Owns: the state-space model (:mod:`.model`), the controllers FAS and FASr (:mod:`.control`), the
stationary RMS responses to ISO 8608 roads (:mod:`.covariance`), bump and stochastic time
simulations and the requirements they give (:mod:`.scenarios`), and the comfort-stroke sweep with
its summary of the paper's claims (:mod:`.tradeoff`). No figures and no markdown: those live in
:mod:`designspace.reporting`. May import: :mod:`designspace.models`, :mod:`designspace.design`
(requirements), the base modules.
"""
