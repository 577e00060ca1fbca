# The paper's literal free-mass model (section 4): Table 1 parameters, Table 2 initial state.
# Horn unaffected by impacts, stem under the constant net acceleration -g + F/M, no rock.
# Taken literally, the first event is a stem impact at t = 0.06 s and the stem is driven away
# (docs/commands/impact.md, "The paper's impact model taken literally"): run it to see.
extends: prototype
name: paper-impact
description: Paper Tables 1 and 2, literal model (no rock)
free_mass:
  mass: 5 g          # Table 4: 4-6 g; Table 1 gives only the ratio mu = 5
  alpha1: 0.7        # Table 1
  alpha2: 0.9        # Table 1
environment:
  gravity: 9.8       # Table 1 (printed with the unit kg/m^3)
  preload: 0 N
simulation:
  impact:
    mode: paper
    u0: 22 um        # Table 1
    f: 16147 Hz      # Table 1
    mass_ratio: 5    # Table 1: mu = M/m
    spring_accel: 10 # Table 1: F/M, m/s^2
    duration: 0.2 s
    sample_window: 0.2 s   # trajectories over the whole run (Fig. 7)
    initial: {t0: 0, x0: -0.01 m, xdot0: 0.1 m/s, y0: null, ydot0: 0.4 m/s}   # Table 2
