# The paper's own question: which suspension stiffness and damping per axle group minimise the
# driver's seat vertical a_w over the Table 5 cases? (Velmurugan et al. 2014, IJVSS 6(4): the
# aim of "parameter variation techniques for calculating the set of vehicle parameters that
# result in the best ride comfort for the driver".)
#
#   ridegen optimize studies/best_comfort.yaml      # best set, improvement, time-domain check
#   ridegen sweep studies/best_comfort.yaml         # the design space, 4096 Halton variants
#   ridegen sensitivity studies/best_comfort.yaml   # d ln a_w / d ln p for every parameter
#
# Results go to results/best_comfort/. docs/variation.md explains the format.
study: best_comfort
title: "Most comfortable suspension per axle group (steer, drive, trailer) over the Table 5 cases"
model: ../models/tractor_semitrailer.yaml

outputs:
  driver_seat_vertical: {weighting: Wk}

# ISO 2631-1's band. 500 points: the baseline objective differs from a 2000-point grid by
# less than 1e-4 relative (tests/variation.rs checks the grid convergence).
band: {lo_hz: 0.5, hi_hz: 80}
grid: {points: 500}

# The Table 5 cases: three roads, three gross weights, three speeds.
speeds_kmh: [40, 50, 60]
# The roads are the ones the Table 5 study calibrates to the paper's published values
# (`ridegen study studies/table5.yaml`, calibrated mode: one Gd(n0) per road type, waviness 2),
# so the objective is on the paper's level of a_w.
roads:
  paved: {road: "gd0=1.61e-4,w=2", label: "Paved road (Gd calibrated to Table 5)"}
  herringbone: {road: "gd0=1.28e-4,w=2", label: "Herringbone road (Gd calibrated to Table 5)"}
  smooth: {road: "gd0=9.0e-5,w=2", label: "Smooth road (Gd calibrated to Table 5)"}
# As in studies/table5.yaml: the trailer mass for GVW 15, 25, 49 t, pitch inertia at the
# Table 3 radius of gyration.
loads:
  low: {label: "GVW 15 t", set: {m_s: 7790 kg, I_s: 101224 kg*m^2}}
  medium: {label: "GVW 25 t", set: {m_s: 17790 kg, I_s: 231163 kg*m^2}}
  high: {label: "GVW 49 t", set: {m_s: 41790 kg, I_s: 543021 kg*m^2}}

# One spring rate and one damping rate per axle group (assumed ranges: about 0.4x to 2x the
# paper's Table 4 values, which spans the air and steel suspensions of heavy vehicles; log
# scale, since a rate's effect is multiplicative). The baseline is the model: k_1 365 kN/m,
# c_1 7.2 kN*s/m, k_2..k_6 1.33 MN/m, c_2..c_6 26 kN*s/m (assumed in the model file).
variables:
  k_steer: {set: [k_1], range: [150 kN/m, 700 kN/m], scale: log, label: "Steer axle spring rate"}
  c_steer: {set: [c_1], range: [2 kN*s/m, 40 kN*s/m], scale: log, label: "Steer axle damping"}
  k_drive: {set: [k_2, k_3], range: [500 kN/m, 2500 kN/m], scale: log, label: "Drive axles spring rate"}
  c_drive: {set: [c_2, c_3], range: [5 kN*s/m, 80 kN*s/m], scale: log, label: "Drive axles damping"}
  k_trailer: {set: [k_4, k_5, k_6], range: [500 kN/m, 2500 kN/m], scale: log, label: "Trailer axles spring rate"}
  c_trailer: {set: [c_4, c_5, c_6], range: [5 kN*s/m, 80 kN*s/m], scale: log, label: "Trailer axles damping"}

sampling: {method: halton, samples: 4096, seed: 1}

objective:
  output: driver_seat_vertical
  quantity: weighted_rms
  aggregate: mean          # every Table 5 case, weight 1

# Each constraint holds in the worst of the 27 cases and the six axles (assumed limits):
constraints:
  # R.m.s. suspension travel 20 mm: a 3-sigma stroke of 60 mm, inside the typical +/-75 mm
  # working space of a heavy-vehicle axle (baseline worst case 11.8 mm).
  suspension_travel: {measure: rms, outputs: "suspension_deflection_*", max: 20 mm}
  # Dynamic load coefficient (r.m.s. dynamic tire force / static wheel load) no worse than the
  # baseline's worst case (0.634, the lightly laden trailer on the paved road), rounded up: the
  # comfort must not be bought with more road damage or less grip.
  tire_load: {measure: dynamic_load_coefficient, outputs: "tire_force_*", max: 0.65}
  # Static suspension deflection under the heaviest load 150 mm (baseline 103 mm): softer
  # springs must still carry 49 t without bottoming.
  static_deflection: {measure: static, outputs: "suspension_deflection_*", max: 150 mm}

# Six starts (the baseline and five Halton points), each to a simplex of 1e-4 of the ranges.
optimizer: {starts: 6, max_evaluations: 3000, tolerance: 1e-4, seed: 1}

# The optimum re-checked in the nonlinear time domain: `ridegen optimize`'s confirmation steps
# the baseline and the best set with every tire allowed to leave the road (the lightly laden
# trailer's dynamic load coefficient of 0.63 on the paved road means its wheels lift for a few
# per cent of the time), and reports the largest airborne fraction of each record.
time_domain: {lift_off: all}
