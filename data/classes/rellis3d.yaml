# RELLIS-3D class ids (rellis_classes.yaml of the dataset) -> sylva class ids (ARCHITECTURE.md).
# tree covers trunks and crowns; sylva splits it into stem (4) and canopy (5): mapped to canopy here
# because most tree points in RELLIS scans are foliage; consumers that need the split use geometry.
name: rellis3d
to_sylva:
  0: 0    # void -> unknown
  1: 1    # dirt -> ground
  3: 2    # grass -> grass
  4: 5    # tree -> canopy
  5: 0    # pole -> unknown
  6: 1    # water -> ground
  7: 9    # sky -> sky
  8: 0    # vehicle -> unknown
  9: 0    # object -> unknown
  10: 1   # asphalt -> ground
  12: 0   # building -> unknown
  15: 7   # log -> deadwood
  17: 8   # person -> dynamic
  18: 0   # fence -> unknown
  19: 3   # bush -> shrub
  23: 1   # concrete -> ground
  27: 0   # barrier -> unknown
  31: 1   # puddle -> ground
  33: 1   # mud -> ground
  34: 6   # rubble -> rock
