# Cost index: a documented proxy for the bill of materials of one seat suspension.
# No public price lists were found for the catalogue parts (../shared/catalog-facts.md), so every
# coefficient below is ESTIMATED: relative costs in units of the paper's 750 W servomotor.
# The search uses it as its cost objective; it ranks designs, it does not price them.
schema_version: 1
provenance:
  kind: estimated
  source: designspace proxy (no public prices); scaling rules of thumb for industrial parts
  note: servo prices grow roughly with rated power; ball screws with diameter squared and length
unit: "1 = the paper's 750 W servomotor"
motor:
  per_rated_power_W: 0.001333       # 750 W -> 1.0
  brake: 0.15                       # holding brake option
screw:
  base: 0.25                        # nut, end bearings and journals
  per_diameter2_length_m3: 3000.0   # d^2 L: a 16 mm x 200 mm screw adds 0.154
coupling:
  base: 0.03
  per_rated_torque_Nm: 0.004
spring:
  per_spring: 0.02
  per_wire_kg: 0.05
mechanism:
  per_joint_bearing: 0.01
  linear_guide: 0.30                # guides of a Scott-Russell carrier (absent in Kempe)
