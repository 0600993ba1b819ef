# The EMPS benchmark's estimation log (../shared/data/emps/, a real ball-screw axis: Maxon DC motor,
# Star positioning unit, horizontal, 1 kHz), brought in through a column map. Declared: only what
# the benchmark's README says: a nominal moving mass of 90 kg, no gravity along the axis, no springs,
# nothing known about friction.
experiment: free
description: EMPS estimation experiment (Janot, Gautier, Brunot 2019), closed-loop position control
excitation: {kind: none}
columns:
  time_s: {from: t}
  axis_position_m: {from: qm}
  force_N: {from: vir, scale: 35.15065188}      # gtau: N per unit of drive input
  axis_position_ref_m: {from: qg}
declared:
  mechanism: linear_axis
  moving_mass_kg: 90.0
  gravity_along_axis_m_s2: 0.0
  coulomb_friction_N: 0.0
  viscous_N_s_m: 0.0
  force_gain: 1.0
# no sensors: block: the loop measures the position quantum (5e-8 m, the smallest step of qm) and
# the force channel's noise from the log itself
