# Column declarations for every catalogue family: unit (SI), allowed range, required or optional.
# An optional numeric cell may be empty (unknown); a required one may not.
# Every row also carries provenance: source, location, kind (datasheet | paper | measured | estimated | derived),
# estimated_fields (';'-separated column names whose value is an estimate) and note.
schema_version: 1
families:
  servomotors:
    file: servomotors.csv
    columns:
      rated_power_W: {unit: W, min: 10, max: 20000, required: true}
      rated_torque_Nm: {unit: N m, min: 0.01, max: 200, required: true}
      max_torque_Nm: {unit: N m, min: 0.01, max: 600, required: true}
      # speeds in rad/s: the upper ends are what a servomotor reaches (about 10 500 and 12 400 rpm),
      # so that a speed written in rpm (3000 for 314 rad/s) is caught by its range
      rated_speed_rad_s: {unit: rad/s, min: 10, max: 1100, required: true}
      max_speed_rad_s: {unit: rad/s, min: 10, max: 1300, required: true}
      rotor_inertia_kg_m2: {unit: kg m^2, min: 1.0e-7, max: 1.0e-1, required: true}
      rotor_inertia_brake_kg_m2: {unit: kg m^2, min: 1.0e-7, max: 1.0e-1, required: false}
      mass_kg: {unit: kg, min: 0.05, max: 100, required: false}
      mass_brake_kg: {unit: kg, min: 0.05, max: 100, required: false}
      length_m: {unit: m, min: 0.02, max: 1.0, required: false}
      length_brake_m: {unit: m, min: 0.02, max: 1.0, required: false}
      flange_m: {unit: m, min: 0.02, max: 0.5, required: false}
    checks:
      - [max_torque_Nm, ">=", rated_torque_Nm]
      - [max_speed_rad_s, ">=", rated_speed_rad_s]
  ball_screws:
    file: ball_screws.csv
    columns:
      nominal_diameter_m: {unit: m, min: 0.004, max: 0.1, required: true}
      lead_m: {unit: m, min: 0.001, max: 0.1, required: true}
      core_diameter_m: {unit: m, min: 0.003, max: 0.1, required: true}
      ball_diameter_m: {unit: m, min: 0.0005, max: 0.02, required: false}
      dynamic_load_N: {unit: N, min: 100, max: 1.0e6, required: true}
      static_load_N: {unit: N, min: 100, max: 2.0e6, required: true}
      nut_length_m: {unit: m, min: 0.005, max: 0.5, required: true}
      nut_stiffness_N_m: {unit: N/m, min: 1.0e6, max: 1.0e10, required: true}
      bearing_stiffness_N_m: {unit: N/m, min: 1.0e6, max: 1.0e10, required: true}
      max_speed_rad_s: {unit: rad/s, min: 10, max: 1000, required: true}  # ball screws: 9 550 rpm at most
      max_speed_length_m: {unit: m, min: 0.01, max: 10, required: false}
      efficiency: {unit: "1", min: 0.3, max: 1.0, required: true}
      inertia_per_length_kg_m2_per_m: {unit: kg m^2/m, min: 1.0e-8, max: 1.0e-1, required: true}
      nut_mass_kg: {unit: kg, min: 0.001, max: 50, required: false}
      axial_play_m: {unit: m, min: 0, max: 1.0e-3, required: false}
      preload_N: {unit: N, min: 0, max: 1.0e5, required: false}
    checks:
      - [nominal_diameter_m, ">", core_diameter_m]
  couplings:
    file: couplings.csv
    columns:
      rated_torque_Nm: {unit: N m, min: 0.1, max: 10000, required: true}
      max_speed_rad_s: {unit: rad/s, min: 10, max: 3200, required: true}  # couplings: 30 500 rpm at most
      torsional_stiffness_Nm_rad: {unit: N m/rad, min: 1, max: 1.0e8, required: true}
      inertia_kg_m2: {unit: kg m^2, min: 1.0e-9, max: 1.0, required: true}
      mass_kg: {unit: kg, min: 0.001, max: 100, required: false}
  bearings:
    file: bearings.csv
    columns:
      type: {unit: "-", choices: [deep_groove, self_aligning, angular_contact], required: true}
      bore_m: {unit: m, min: 0.001, max: 0.5, required: true}
      outer_diameter_m: {unit: m, min: 0.002, max: 1.0, required: true}
      width_m: {unit: m, min: 0.001, max: 0.5, required: true}
      dynamic_load_N: {unit: N, min: 10, max: 1.0e7, required: true}
      static_load_N: {unit: N, min: 10, max: 1.0e7, required: true}
      clearance_min_m: {unit: m, min: 0, max: 1.0e-3, required: true}
      clearance_max_m: {unit: m, min: 0, max: 1.0e-3, required: true}
      radial_stiffness_N_m: {unit: N/m, min: 1.0e5, max: 1.0e10, required: true}
      limiting_speed_rad_s: {unit: rad/s, min: 10, max: 8000, required: false}  # 76 000 rpm at most
      mass_kg: {unit: kg, min: 0.0001, max: 100, required: false}
    checks:
      - [outer_diameter_m, ">", bore_m]
      - [clearance_max_m, ">=", clearance_min_m]
  spring_wire:
    file: spring_wire.csv
    columns:
      standard: {unit: "-", required: true}
      grade: {unit: "-", required: true}
      diameter_m: {unit: m, min: 0.0001, max: 0.05, required: true}
      tolerance_m: {unit: m, min: 0, max: 0.001, required: true}
      tensile_min_Pa: {unit: Pa, min: 1.0e8, max: 4.0e9, required: true}
      tensile_max_Pa: {unit: Pa, min: 1.0e8, max: 4.0e9, required: true}
    checks:
      - [tensile_max_Pa, ">=", tensile_min_Pa]
  materials:
    file: materials.csv
    columns:
      name: {unit: "-", required: true}
      use: {unit: "-", choices: [spring, structure], required: true}
      youngs_modulus_Pa: {unit: Pa, min: 1.0e9, max: 5.0e11, required: true}
      shear_modulus_Pa: {unit: Pa, min: 1.0e9, max: 2.0e11, required: true}
      yield_strength_Pa: {unit: Pa, min: 1.0e6, max: 5.0e9, required: true}
      tensile_strength_Pa: {unit: Pa, min: 1.0e6, max: 5.0e9, required: true}
      density_kg_m3: {unit: kg/m^3, min: 100, max: 25000, required: true}
  linear_guides:
    file: linear_guides.csv
    columns:
      size: {unit: mm, min: 5, max: 100, required: true}
      dynamic_load_N: {unit: N, min: 100, max: 1.0e6, required: true}
      static_load_N: {unit: N, min: 100, max: 2.0e6, required: true}
      block_mass_kg: {unit: kg, min: 0.001, max: 50, required: false}
      rail_mass_kg_per_m: {unit: kg/m, min: 0.01, max: 100, required: false}
      friction_coefficient: {unit: "1", min: 0, max: 0.1, required: true}
      seal_force_N: {unit: N, min: 0, max: 100, required: false}
