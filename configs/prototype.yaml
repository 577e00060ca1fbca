# The paper's prototype ultrasonic drill (Table 4: 34 mm diameter, 16148 Hz measured,
# 15 W, 4-6 g impact block, 6 mm drill stem; 138 V drive; 6 N drilling pressure).
# This file is also packaged inside ultradrill_cli as the embedded default: every udrill
# command runs on it when no config is given.
#
# The paper gives no dimensions or materials for the transducer. This reference design is a
# CALIBRATION with plausible parts (see docs/calibration.md, "Reference design"):
#   chosen:  steel-45 back mass, 4 PZT-8 rings 34/13 x 5 mm, Ti-6Al-4V stepped horn with a
#            conic transition (34 mm -> 12 mm), M10 steel bolt in parallel;
#   fitted:  transducer.horn[2].length (the thin section) so that resonance_hz = 16140 Hz,
#            transducer.stack.material.q_m (in-stack mechanical Q of the ceramic, 1000 on the
#            datasheet at low field) so that min_impedance_ohm = 23 ohm, the paper's Fig. 4.
#   result:  150 mm long and 0.401 kg, beside the paper's 213 mm and 402 g: the 213 mm of
#            Table 4 is the drill's overall size; a free Langevin transducer 213 mm long in
#            these metals has its half-wave mode near 12 kHz, not 16 kHz.
# Units: SI numbers or strings with units ("22 um", "16.147 kHz", "6 N").
name: prototype
description: Paper prototype (Table 4), calibrated to fr = 16140 Hz and |Z|min = 23 ohm (Fig. 4)

transducer:
  bolt:
    material: steel_45
    diameter: 10 mm            # M10 pretension bolt
    connection: parallel       # as built; "series" reproduces the paper's Fig. 3 network
  back_mass:
    material: steel_45
    length: 15 mm
    diameter: 34 mm            # Table 4 diameter
    inner_diameter: 10.5 mm    # bolt clearance
  stack:
    material:
      base: pzt8
      q_m: 299.09              # FITTED to |Z|min = 23 ohm (datasheet low-field value: 1000)
      sources:
        q_m: "fitted: udrill calibration of the prototype to the paper's Fig. 4 (23 ohm)"
    rings: 4
    thickness: 5 mm
    diameter: 34 mm
    inner_diameter: 13 mm
    electrode_thickness: 0.2 mm  # copper electrodes, neglected in the model (as the paper)
  horn:
    - {shape: uniform, material: ti6al4v, length: 20 mm, diameter: 34 mm}
    - {shape: conical, material: ti6al4v, length: 25 mm, diameter: 34 mm, diameter_end: 12 mm}
    - {shape: uniform, material: ti6al4v, length: 69.9067 mm, diameter: 12 mm}  # FITTED to 16140 Hz
  back_load: {resistance: 0, mass: 0, stiffness: 0}    # no load (paper: Z_back = 0)
  front_load: {resistance: 0, mass: 0, stiffness: 0}   # no load (paper: Z_front = 0)

drive:
  voltage: 138 V               # paper section 6: "the input voltage is about 138 V"
  voltage_kind: peak
  frequency: null              # null: driven at the computed resonance
  frequency_band: [14 kHz, 18.5 kHz]

free_mass:
  mass: 5 g                    # Table 4: 4-6 g impact block
  alpha1: 0.7                  # Table 1: restitution block-horn
  alpha2: 0.9                  # Table 1: restitution block-stem

stem:
  material: steel_45
  diameter: 6 mm               # Table 4
  length: 100 mm
  spring_force: 0 N

rock: granite                  # paper Table 3

environment:
  gravity: earth
  preload: 6 N                 # paper section 6: drilling pressure

# calibration: the rock-law constants default to ultradrill_cli/data/calibration.yaml, written
# by `udrill drill --rock all --calibrate --save-calibration ultradrill_cli/data/calibration.yaml`

simulation:
  impedance: {n_points: 2001, refine_points: 801, mode_points: 40}
  drill:
    horn: config               # the measured 22 um (simulation.impact.u0); coupled: from 138 V
    warmup: 2 s                # not counted: the stem settles into its crushed zone
    duration: 16 s             # blows counted; a rate to about 5 % (rate_stderr_mm_min)
  impact:
    mode: rock                 # the stem resting on the rock (paper mode: configs/paper-impact.yaml)
    u0: 22 um                  # measured tip amplitude (paper section 3); null: from the transducer
    f: null                    # null: the transducer's computed resonance
    body_free: true            # the body is pressed by the 6 N preload and follows the rock
    body_weight_carried: true  # the test bed carries the body's weight: 6 N is the whole push
    duration: 2 s              # long enough for the force balance to close (~1 %)
    sample_window: 50 ms       # trajectories x, y, u sampled over the first 50 ms (Fig. 7)
    max_events: 1000000
    max_wall_s: 60 s
    initial: {x0: -1 mm, xdot0: 0, y0: null, ydot0: 0.5 m/s}   # block launched at 0.5 m/s (section 5)
