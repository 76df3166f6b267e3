study: best_comfort
title: "Most comfortable suspension per axle group, over the paper's Table 5 cases"
model: ../models/tractor_semitrailer.yaml
outputs:
  driver_seat_vertical: {weighting: Wk}
band: {lo_hz: 0.5, hi_hz: 80}
grid: {points: 500}
speeds_kmh: [40, 50, 60]
roads:
  paved: {road: "gd0=1.61e-4,w=2", label: "Paved road (calibrated)"}
  herringbone: {road: "gd0=1.28e-4,w=2", label: "Herringbone road (calibrated)"}
  smooth: {road: "gd0=9.0e-5,w=2", label: "Smooth road (calibrated)"}
loads:
  low: {label: "GVW 15 t", set: {m_s: 7790 kg, I_s: 101224 kg*m^2}}
  medium: {label: "GVW 25 t", set: {m_s: 17790 kg, I_s: 231163 kg*m^2}}
  high: {label: "GVW 49 t", set: {m_s: 41790 kg, I_s: 543021 kg*m^2}}
variables:
  k_steer: {set: [k_1], range: [150 kN/m, 700 kN/m], scale: log}
  c_steer: {set: [c_1], range: [2 kN*s/m, 40 kN*s/m], scale: log}
  k_drive: {set: [k_2, k_3], range: [500 kN/m, 2500 kN/m], scale: log}
  c_drive: {set: [c_2, c_3], range: [5 kN*s/m, 80 kN*s/m], scale: log}
  k_trailer: {set: [k_4, k_5, k_6], range: [500 kN/m, 2500 kN/m], scale: log}
  c_trailer: {set: [c_4, c_5, c_6], range: [5 kN*s/m, 80 kN*s/m], scale: log}
sampling: {method: halton, samples: 256, seed: 1}
objective: {output: driver_seat_vertical, quantity: weighted_rms, aggregate: mean}
constraints:
  suspension_travel: {measure: rms, outputs: "suspension_deflection_*", max: 20 mm}
  tire_load: {measure: dynamic_load_coefficient, outputs: "tire_force_*", max: 0.65}
  static_deflection: {measure: static, outputs: "suspension_deflection_*", max: 150 mm}
optimizer: {starts: 4, max_evaluations: 200, tolerance: 1e-3, seed: 1}
