# The reference paper's Table 5: cabin vertical acceleration of the unsuspended-cabin tractor
# semi-trailer on three roads, at three loads and three speeds (27 cases).
#
# P. Velmurugan, K. Sankaranarayanasamy, L.A. Kumaraswamidhas, K. Pazhanivel, "Ride Comfort
# Analysis of Unsuspended Cabin Tractor Semi-Trailer", Int. J. Vehicle Structures & Systems
# 6(4), 104-109, 2014, doi:10.4273/ijvss.6.4.04.
#
# Run: `ridegen study studies/table5.yaml --out results` (or `cargo run --release`).
study: table5
title: "Velmurugan et al. (2014), Table 5: cabin vertical acceleration, paper against ridegen"
description: >-
  The 9-DOF model of the paper (models/tractor_semitrailer.yaml) on three roads, at three
  gross vehicle weights and three speeds. The paper does not define its roads, so ridegen
  reports two modes: stated ISO 8608 classes, and a calibrated mode with one Gd(n0) per road
  type fitted to that road's nine published values.
model: ../models/tractor_semitrailer.yaml

# The paper reports "RMS vertical weighted acceleration at the driver's seat" (abstract) and
# Table 5 "cabin vertical acceleration"; the cab is rigid on the tractor, so the cabin's
# vertical acceleration is taken at the driver's seat point, weighted with Wk (ISO 2631-1
# seated, vertical). The seat's fore-aft (Wd) and the tractor CG vertical (Wk) are reported too.
outputs:
  driver_seat_vertical: {weighting: Wk}
  driver_seat_fore_aft: {weighting: Wd}
  tractor_cg_vertical: {weighting: Wk}

# ISO 2631-1's band for health, comfort and perception.
band: {lo_hz: 0.5, hi_hz: 80}
grid: {points: 2000}

speeds_kmh: [40, 50, 60]

# Stated classes (assumed; the paper names the roads only). The paper ranks them paved >
# herringbone > smooth in every case (Table 5, and "paved road surface deteriorates the ride
# quality"), so the stated classes keep that order, one ISO 8608 class apart; the calibrated
# mode then shows where each road's published values actually put it.
roads:
  paved:
    label: "Paved road"
    road: "iso8608:C"
    note: "Assumed: the roughest of the three in the paper's Table 5 and text; class C (average), one class above the herringbone road."
  herringbone:
    label: "Herringbone road"
    road: "iso8608:B"
    note: "Assumed: a herringbone-bond brick road, ranked between the paved and the smooth road in Table 5; class B (good)."
  smooth:
    label: "Smooth road"
    road: "iso8608:A"
    note: "Assumed: the smoothest road of Table 5; class A (very good)."

# Gross vehicle weights of 15, 25 and 49 t (the paper's Figs. 2-4), set through the trailer:
# the model's other masses total 7210 kg (m_t 3259 + axles 426 + 765 + 690 + 4 x 690), so
# m_s = GVW - 7210 kg = 7790, 17790, 41790 kg. The trailer's pitch inertia is scaled at the
# constant radius of gyration of Table 3 (I_s/m_s = 434000/33400 m^2):
# I_s = 434000 * m_s / 33400 = 101224, 231163, 543021 kg*m^2. The CG position is kept.
loads:
  low:
    label: "Low load (GVW 15 t)"
    set: {m_s: 7790 kg, I_s: 101224 kg*m^2}
    note: "m_s = 15 000 - 7210 kg; I_s at the Table 3 radius of gyration (sqrt(434000/33400) = 3.60 m)."
  medium:
    label: "Medium load (GVW 25 t)"
    set: {m_s: 17790 kg, I_s: 231163 kg*m^2}
    note: "m_s = 25 000 - 7210 kg; I_s at the Table 3 radius of gyration."
  high:
    label: "High load (GVW 49 t)"
    set: {m_s: 41790 kg, I_s: 543021 kg*m^2}
    note: "m_s = 49 000 - 7210 kg; I_s at the Table 3 radius of gyration. (Table 3's 33 400 kg gives a GVW of 40.6 t.)"

# Table 5, "simulated acceleration (m/s^2)", one value per speed (40, 50, 60 km/h).
reference:
  source: "Table 5"
  output: driver_seat_vertical
  quantity: weighted_rms
  values:
    paved:
      low: [1.269, 1.346, 1.518]
      medium: [1.260, 1.332, 1.421]
      high: [1.250, 1.313, 1.407]
    herringbone:
      low: [1.110, 1.259, 1.342]
      medium: [1.078, 1.179, 1.305]
      high: [1.081, 1.184, 1.269]
    smooth:
      low: [0.860, 1.040, 1.203]
      medium: [0.875, 0.964, 0.986]
      high: [1.022, 1.058, 1.081]

assumptions:
  - "Roads: the paper names its roads (paved, herringbone, smooth) without a profile or spectrum; the ISO 8608 classes above are ridegen's assumption (w = 2, n = 0.011-2.83 cycle/m), and the calibrated mode replaces each by the one Gd(n0) that best fits that road's nine published values."
  - "Both wheel tracks carry the same profile (pitch-plane model): no roll input."
  - "Table 5's 'cabin vertical acceleration' is read as the Wk-weighted r.m.s. vertical acceleration at the driver's seat point (the cab is rigid on the tractor), over 0.5-80 Hz."
  - "Loads: gross vehicle weights 15, 25, 49 t set through the trailer mass only, its pitch inertia at constant radius of gyration, its CG position unchanged."

# Time domain, linear against nonlinear: every case simulated on the calibrated roads (the
# levels the published a_w imply) with the linear tires and with every tire allowed to leave
# the road (`lift_off: all`), on one shared seeded realisation per road and speed; the report's
# "Time domain" section gives both a_w and each axle's airborne fraction.
time_domain: {duration_s: 60, rate_hz: 1000, seed: 1, lift_off: all}
