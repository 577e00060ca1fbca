# The prototype with its stem as an elastic rod (docs/model.md 5.7.3-5.7.4): the free mass on
# a 1-D steel rod carrying stress waves, on the characteristic lattice in `udrill drill`.
# The drill's constants (calibration:) are those of `udrill drill configs/elastic-stem.yaml
# --rock all --calibrate`, fitted on this chain with the frozen rock data, 2 constants
# (docs/calibration.md, "The elastic stem"). The fit runs the chain some thousands of times,
# so its counted window is 8 s (1 s warm-up) and its scan of the threshold factor steps by 1;
# the rigid chain's fit uses 16 s and steps of 0.5.
extends: prototype
name: elastic-stem
description: the prototype, its stem an elastic rod (the lattice), constants fitted on it
stem:
  model: elastic
  damping: material   # the steel's q_m = 2000 (materials.yaml, its source there): docs/model.md 5.7.5
simulation:
  impact:
    stem_solver: lattice   # udrill impact on this config too (the exact solver: tens of ms)
  drill:
    duration: 8 s
    warmup: 1 s
    fit_beta_step: 1.0
# written by: udrill drill configs/elastic-stem.yaml --rock all --calibrate --save-calibration
# (2026-12-16, session 11: the lattice at 32 cells, conservative records, the foot's
# retouch, dips inside a step caught, the jump's exact margins, the stem's material damping;
# about 2.5 min on 2 cores)
calibration:
  threshold_factor: 1.0
  crushing_factor: 107481.71672858957
  leave_one_out:
    red brick:
      threshold_factor: 1.0
      crushing_factor: 132903.59881620508
    sandstone:
      threshold_factor: 1.0
      crushing_factor: 124490.4913238544
    melaleuca stone:
      threshold_factor: 2.0
      crushing_factor: 47277.00879219662
    marble:
      threshold_factor: 1.0
      crushing_factor: 82799.35046441955
    green rock:
      threshold_factor: 1.0
      crushing_factor: 111695.71643059906
    granite:
      threshold_factor: 1.0
      crushing_factor: 87418.34088941438
  data_key: b0f76cbd68c16c81
