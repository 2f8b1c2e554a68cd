# A run config (climbtime run --config RUN.yaml). Sections are stage names; any key left out keeps
# its default. Unknown keys are errors.
video:
  apply_rotation: true
climber:
  mass_kg: 65.0
  height_m: 1.75
