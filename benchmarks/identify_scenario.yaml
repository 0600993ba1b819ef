# The 80 000-row identification benchmark (benchmarks/bench_identify.py): Design 1 on the virtual rig,
# 40 s of slow sine at 0.1 Hz sampled at 2 kHz, with Coulomb and viscous friction at the paper's
# sizes (§6: 0.19 N m Coulomb in total, of which 0.075 N m is declared; 0.03 N m per 100 rpm).
experiment: slow_sine
options: {frequency_Hz: 0.1, duration_s: 40.0}
effects:
  coulomb: {coulomb_Nm: 0.115}
  viscous: {viscous_Nm_s_rad: 0.0028647889756541}  # 0.03 N m per 100 rpm, in N m s/rad
