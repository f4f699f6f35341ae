# SemanticKITTI class ids (low 16 bits of .label) -> sylva class ids (ARCHITECTURE.md).
name: semantickitti
to_sylva:
  0: 0      # unlabeled
  1: 0      # outlier
  10: 0     # car
  11: 0     # bicycle
  13: 0     # bus
  15: 0     # motorcycle
  16: 0     # on-rails
  18: 0     # truck
  20: 0     # other-vehicle
  30: 8     # person -> dynamic
  31: 8     # bicyclist -> dynamic
  32: 8     # motorcyclist -> dynamic
  40: 1     # road -> ground
  44: 1     # parking -> ground
  48: 1     # sidewalk -> ground
  49: 1     # other-ground -> ground
  50: 0     # building
  51: 0     # fence
  52: 0     # other-structure
  60: 1     # lane-marking -> ground
  70: 5     # vegetation -> canopy
  71: 4     # trunk -> stem
  72: 2     # terrain -> grass
  80: 0     # pole
  81: 0     # traffic-sign
  99: 0     # other-object
  252: 0    # moving-car
  253: 8    # moving-bicyclist
  254: 8    # moving-person
  255: 8    # moving-motorcyclist
  256: 0    # moving-on-rails
  257: 0    # moving-bus
  258: 0    # moving-truck
  259: 0    # moving-other-vehicle
