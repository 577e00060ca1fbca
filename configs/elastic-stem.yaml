# The prototype with its stem as an elastic rod (docs/model.md 5.7.3-5.7.4): the free mass on
# a 1-D steel rod carrying stress waves, on the characteristic lattice in `udrill drill`.
# The drill's constants (calibration:) are those of `udrill drill configs/elastic-stem.yaml
# --rock all --calibrate`, fitted on this chain with the frozen rock data, 2 constants
# (docs/calibration.md, "The elastic stem"), with the rigid chain's protocol: 16 s counted
# after 2 s, the threshold factor scanned in steps of 0.5.
extends: prototype
name: elastic-stem
description: the prototype, its stem an elastic rod (the lattice), constants fitted on it
stem:
  model: elastic
  damping: material   # the steel's q_m = 2000 (materials.yaml, its source there): docs/model.md 5.7.5
simulation:
  impact:
    stem_solver: lattice   # udrill impact on this config too (the exact solver: tens of ms)
# written by: udrill drill configs/elastic-stem.yaml --rock all --calibrate --save-calibration
# (2026-12-17, session 13: the lattice at its default resolution (8 cells on this stem), the
# events' instants by safeguarded regula falsi, free ends' steps in one piece where bounds
# clear them; 3 min on 2 cores)
calibration:
  threshold_factor: 1.0
  crushing_factor: 108311.46086549059
  leave_one_out:
    red brick:
      threshold_factor: 1.0
      crushing_factor: 130160.79172490863
    sandstone:
      threshold_factor: 1.0
      crushing_factor: 122067.51651657932
    melaleuca stone:
      threshold_factor: 2.0
      crushing_factor: 47891.31192366859
    marble:
      threshold_factor: 1.0
      crushing_factor: 83319.80375757061
    green rock:
      threshold_factor: 1.5
      crushing_factor: 65884.93698564927
    granite:
      threshold_factor: 1.0
      crushing_factor: 88521.57262458342
  data_key: a045fd9de9bd40d8
