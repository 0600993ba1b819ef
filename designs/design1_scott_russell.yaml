# Design 1 of the reference paper: dual Scott-Russell carrier (the benchmark).
# Every value is the paper's unless its comment says "estimated".
schema_version: 1
name: design1_scott_russell
description: Dual Scott-Russell carrier, 1FT2104 servomotor, Rexroth 16x10 ball screw (paper §3)
mechanism: scott_russell
parts:
  motor: siemens_1ft2104_5af10          # §3.1.4
  motor_brake: true                      # §5.1: motor with holding brake
  ball_screw: rexroth_basa_16x10         # §3.1.3
  coupling: rw_bkl10                     # §3.3.2
  spring_material: 51crv4                # §3.2
  lever_material: en_aw_5083_o           # §3.4.2
  linear_guide: rexroth_kwe015_sls       # §3.3.2
geometry:
  lever_length_m: 0.260                  # §3.1.2
  seat_height_low_m: 0.080               # §3.1.2: y_low = y_high - 80 mm
  seat_height_high_m: 0.160              # §3.1.2: 180 mm less 20 mm joint width
  screw_threaded_length_m: 0.130         # §3.1.3
  screw_length_m: 0.200                  # estimated: threaded length plus journals
spring:
  wire_diameter_m: 0.010                 # §3.2
  coil_diameter_m: 0.060
  active_coils: 18
  arm_length_m: 0.112
  count: 4
  coil_gap_m: 0.002
masses:
  seat_mass_kg: 150.0                    # §3.1.4 (Eq. 9): seat, passenger, seat-frame parts
  carrier_mass_kg: 10.0                  # §3.1.4: H-frame, guides, runners
efficiency:
  overall: 0.80                          # §3.1.3: conservative overall value
  guide: 0.94                            # §3.3.2: mid value
  bearing: 0.94
  bearings_in_path: 3                    # Eq. 13 as printed
stiffness:
  # §3.3.1: joint bearings 30 kN/mm; the paper's 5 kN/mm main-lever estimate is not declared here:
  # the levers' stiffness comes from their sections (design.levers.lever_compliance_m_N)
  extra_series_N_m: [30.0e+6]
  parallel_paths: 2                      # two Scott-Russell sets (front and back) share the load
  support_bearing_width_m: 0.012         # estimated
  bearing_to_thread_m: 0.010             # estimated journal length
  thread_runout_m: 0.0025                # §3.1.3: 5 mm of taper over both ends
  nut_near_bearing_at: low
joints:                                  # §3.3.2: four mechanism joints and two actuator joints
  - {bearing: schaeffler_2200_2rs_tvh, count: 4}
  - {bearing: fag_6201_c_2z, count: 2}
levers:                                  # estimated sections: the paper gives none (§3.4.2, Fig. 9b)
  # the long lever is a plate spanning the space between the springs: 12 mm deep in the
  # mechanism plane, 200 mm wide across it
  - {name: long, material: en_aw_5083_o, width_m: 0.012, thickness_m: 0.200}
  # the short lever is a beam with a broad cross-section against buckling
  - {name: short, material: en_aw_5083_o, width_m: 0.030, thickness_m: 0.020}
