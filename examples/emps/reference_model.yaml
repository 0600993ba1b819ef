# The EMPS benchmark's published reference model (IDIM-LS; Janot, Gautier, Brunot 2019, as quoted in
# ../shared/data/emps/README.md): force = M qdd + Fv qd + Fc sign(qd) + offset, with M = 95.1089 kg,
# Fv = 203.5034 N s/m, Fc = 20.3935 N, offset = -3.1648 N. Written in the fitted-model format so that
# `designspace validate` applies it to a log exactly as it applies a model the loop fitted. The
# coefficients are the effects' column weights on the sidecar's declared model (moving mass 90 kg,
# force gain 1): the inertia coefficient is the mass above the declared 90 kg.
schema_version: 1
kind: designspace fitted model
fitted_on: [published IDIM-LS reference model]
mechanism: linear_axis
effects:
- effect: inertia
  params: {inertia_extra_kg: 5.1089, moving_mass_kg: 95.1089}
  nonlinear: null
  coefficients: [5.1089]
- effect: viscous
  params: {viscous_N_s_m: 203.5034}
  nonlinear: null
  coefficients: [203.5034]
- effect: coulomb
  params: {coulomb_N: 20.3935}
  nonlinear: null
  coefficients: [20.3935]
- effect: offset
  params: {offset_N: -3.1648}
  nonlinear: null
  coefficients: [-3.1648]
