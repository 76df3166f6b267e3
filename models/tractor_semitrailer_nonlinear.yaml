# The paper's 9-DOF tractor semi-trailer (models/tractor_semitrailer.yaml, every value and
# equation the same) with the time domain's nonlinear elements: every tire may leave the road,
# every axle's damper is asymmetric (rebound stiffer than bound) and every axle's travel ends at
# a bump stop. The dampers' bound and rebound coefficients are a share of the paper's c_i with
# mean c_i, and the stops are open at rest, so the linear model - M, C, K, the modes and every
# frequency-domain result - is exactly the paper model's (tests/nonlinear_elements.rs checks
# it); only `simulate`, the FMU and a study's `time_domain:` see the difference.
#
# P. Velmurugan, K. Sankaranarayanasamy, L.A. Kumaraswamidhas, K. Pazhanivel, "Ride Comfort
# Analysis of Unsuspended Cabin Tractor Semi-Trailer", Int. J. Vehicle Structures & Systems
# 6(4), 104-109, 2014, doi:10.4273/ijvss.6.4.04. Tables 2-4 give the paper's values; the
# nonlinear parameters at the end of `parameters` are assumed (notes say why).
#
# Vehicle frame (docs/model-format.md): x forward, z up, origin at the tractor CG in the static
# position; pitch positive nose-up. The paper measures y downward; ridegen's equations use z up,
# so signs of vertical terms differ from the paper's Eqs. 7-15 (see docs/paper-errata.md).
model: tractor_semitrailer_nonlinear
description: >-
  Velmurugan et al. (2014) tractor semi-trailer: tractor bounce and pitch, trailer pitch, six
  axle bounces; the cab is rigid on the tractor (unsuspended); fifth wheel as a pin joint;
  fore-aft motion eliminated by conservation of momentum (paper Eq. 6).
fore_aft: momentum

parameters:
  # Table 3: inertial properties
  m_t: {value: 3259, unit: kg, source: "Table 3", description: "Mass of the tractor"}
  I_t: {value: 10113, unit: kg*m^2, source: "Table 3", description: "Pitch moment of inertia of the tractor"}
  m_s: {value: 33400, unit: kg, source: "Table 3", description: "Mass of the loaded semi-trailer"}
  I_s: {value: 434000, unit: kg*m^2, source: "Table 3", description: "Pitch moment of inertia of the semi-trailer"}
  m_1: {value: 426, unit: kg, source: "Table 3", description: "Mass of the tractor front (steer) axle"}
  m_2: {value: 765, unit: kg, source: "Table 3", description: "Mass of tractor drive axle #1"}
  m_3: {value: 690, unit: kg, source: "Table 3", description: "Mass of tractor drive axle #2"}
  m_4: {value: 690, unit: kg, source: "Table 3", description: "Mass of semi-trailer axle #1"}
  m_5: {value: 690, unit: kg, source: "Table 3", description: "Mass of semi-trailer axle #2"}
  m_6: {value: 690, unit: kg, source: "Table 3", description: "Mass of semi-trailer axle #3"}

  # Table 4: suspension parameters
  k_1: {value: 365150, unit: N/m, source: "Table 4", description: "Steer axle spring stiffness"}
  k_2: {value: 1327350, unit: N/m, source: "Table 4", description: "Drive axle #1 spring stiffness"}
  k_3: {value: 1327350, unit: N/m, source: "Table 4", description: "Drive axle #2 spring stiffness"}
  k_4: {value: 1327350, unit: N/m, source: "Table 4", description: "Trailer axle #1 spring stiffness"}
  k_5: {value: 1327350, unit: N/m, source: "Table 4", description: "Trailer axle #2 spring stiffness"}
  k_6: {value: 1327350, unit: N/m, source: "Table 4", description: "Trailer axle #3 spring stiffness"}
  c_1: {value: 7168, unit: N*s/m, source: "Table 4", description: "Steer axle suspension damping"}
  c_2: {value: 26000, unit: N*s/m, assumed: true, description: "Drive axle #1 suspension damping",
        note: "The paper omits the damping of axles 2-6; 26 000 N*s/m is the steer axle's c/k ratio (7168/365150 s) times k_2 = 1 327 350 N/m, rounded."}
  c_3: {value: 26000, unit: N*s/m, assumed: true, description: "Drive axle #2 suspension damping",
        note: "Not in the paper; as c_2 (steer axle c/k ratio times k_3, rounded)."}
  c_4: {value: 26000, unit: N*s/m, assumed: true, description: "Trailer axle #1 suspension damping",
        note: "Not in the paper; as c_2 (steer axle c/k ratio times k_4, rounded)."}
  c_5: {value: 26000, unit: N*s/m, assumed: true, description: "Trailer axle #2 suspension damping",
        note: "Not in the paper; as c_2 (steer axle c/k ratio times k_5, rounded)."}
  c_6: {value: 26000, unit: N*s/m, assumed: true, description: "Trailer axle #3 suspension damping",
        note: "Not in the paper; as c_2 (steer axle c/k ratio times k_6, rounded)."}
  kt_1: {value: 1660000, unit: N/m, source: "Table 4", description: "Steer axle tire stiffness"}
  kt_2: {value: 4000000, unit: N/m, source: "Table 4", description: "Drive axle #1 tire stiffness"}
  kt_3: {value: 4000000, unit: N/m, source: "Table 4", description: "Drive axle #2 tire stiffness"}
  kt_4: {value: 4000000, unit: N/m, source: "Table 4", description: "Trailer axle #1 tire stiffness"}
  kt_5: {value: 4000000, unit: N/m, source: "Table 4", description: "Trailer axle #2 tire stiffness"}
  kt_6: {value: 4000000, unit: N/m, source: "Table 4", description: "Trailer axle #3 tire stiffness"}
  # Table 4 labels C_t1 "#1 drive axle" and C_t6 "#1 drive axle" again; read in order as axles 1-6.
  ct_1: {value: 700, unit: N*s/m, source: "Table 4", description: "Steer axle tire damping (Table 4 row C_t1; its label says '#1 drive axle')"}
  ct_2: {value: 1200, unit: N*s/m, source: "Table 4", description: "Drive axle #1 tire damping"}
  ct_3: {value: 1200, unit: N*s/m, source: "Table 4", description: "Drive axle #2 tire damping"}
  ct_4: {value: 1200, unit: N*s/m, source: "Table 4", description: "Trailer axle #1 tire damping"}
  ct_5: {value: 1200, unit: N*s/m, source: "Table 4", description: "Trailer axle #2 tire damping"}
  ct_6: {value: 1200, unit: N*s/m, source: "Table 4", description: "Trailer axle #3 tire damping"}

  # Table 2: geometry (all distances positive; directions are set where they are used)
  a_1: {value: 0.446, unit: m, source: "Table 2", description: "Tractor CG to fifth wheel, vertical (fifth wheel above the tractor CG); the paper's h_1 in Eqs. 5-6"}
  a_2: {value: 1.029, unit: m, assumed: true, description: "Fifth wheel to trailer CG, vertical (trailer CG above the fifth wheel); the paper's h_2 in Eqs. 5-6",
        note: "Table 2 repeats a_1's description ('tractor CG to 5th wheel, vertical') for a_2 = 1.029 m; it is read here as the height of the trailer CG above the fifth wheel."}
  a_3: {value: 0.538, unit: m, source: "Table 2", description: "Table 2: 'from the trailer CG to the cab CG (vertical)'; not used by the 9-DOF equations"}
  b_1: {value: 1.511, unit: m, source: "Table 2", description: "Tractor CG to axle 1 (ahead)"}
  b_2: {value: 1.642, unit: m, source: "Table 2", description: "Tractor CG to axle 2 (behind)"}
  b_3: {value: 3.042, unit: m, source: "Table 2", description: "Tractor CG to axle 3 (behind)"}
  b_4: {value: 3.91, unit: m, source: "Table 2", description: "Trailer CG to axle 5 (behind)"}
  b_5: {value: 3.5, unit: m, source: "Table 2", description: "Trailer CG to fifth wheel, horizontal (fifth wheel ahead of the trailer CG)"}
  b_6: {value: 1.991, unit: m, source: "Table 2", description: "Tractor CG to fifth wheel, horizontal (behind)"}
  b_7: {value: 5.31, unit: m, source: "Table 2", description: "Trailer CG to axle 6 (behind)"}
  b_8: {value: 2.51, unit: m, source: "Table 2", description: "Trailer CG to axle 4 (behind)"}

  # Driver's seat: not given by the paper.
  seat_x: {value: 1.011, unit: m, assumed: true, description: "Driver's seat ahead of the tractor CG",
           note: "The paper does not locate the seat; placed 1.011 m ahead of the tractor CG (0.5 m behind the steer axle), a typical cab-over driver position."}
  seat_z: {value: 0.538, unit: m, assumed: true, description: "Driver's seat above the tractor CG",
           note: "The paper does not locate the seat; 0.538 m above the tractor CG (the magnitude of Table 2's a_3)."}
  bound_share: {value: 0.6, unit: "1", assumed: true, description: "Bound (compression) damping as a share of the axle's c_i; rebound is (2 - share) c_i, so the mean is c_i",
                note: "Rebound:bound 2.33:1. Truck shock absorbers are commonly built 2:1 to 3:1 so that the body's return is controlled while the wheel follows a bump freely (assumed; the paper gives one linear c_i per axle)."}
  bump_gap: {value: 75, unit: mm, assumed: true, description: "Suspension travel in compression from the static position to the bump stop",
             note: "A heavy-vehicle axle's usual working space is about +/-75 mm (as studies/best_comfort.yaml's travel constraint assumes)."}
  bump_ratio: {value: 10, unit: "1", assumed: true, description: "Bump-stop stiffness as a multiple of the axle's spring rate",
               note: "Assumed: an elastomer bump stop an order of magnitude stiffer than the suspension spring in its first centimetres."}

bodies:
  tractor:
    mass: m_t
    pitch_inertia: I_t
    cg: {x: 0, z: 0}
    motions: [bounce, pitch, fore_aft]
  trailer:
    mass: m_s
    pitch_inertia: I_s
    cg: {x: -(b_6 + b_5), z: a_1 + a_2}
    motions: [bounce, pitch, fore_aft]

joints:
  fifth_wheel:
    type: pin
    bodies: [tractor, trailer]
    at: {x: -b_6, z: a_1}

axles:
  axle_1:
    body: tractor
    x: b_1
    mass: m_1
    suspension:
      stiffness: k_1
      damping: {bound: bound_share*c_1, rebound: (2 - bound_share)*c_1}
      bump_stop: {gap: bump_gap, stiffness: bump_ratio*k_1}
    tire: {stiffness: kt_1, damping: ct_1, lift_off: true}
    contact: q_1
  axle_2:
    body: tractor
    x: -b_2
    mass: m_2
    suspension:
      stiffness: k_2
      damping: {bound: bound_share*c_2, rebound: (2 - bound_share)*c_2}
      bump_stop: {gap: bump_gap, stiffness: bump_ratio*k_2}
    tire: {stiffness: kt_2, damping: ct_2, lift_off: true}
    contact: q_2
  axle_3:
    body: tractor
    x: -b_3
    mass: m_3
    suspension:
      stiffness: k_3
      damping: {bound: bound_share*c_3, rebound: (2 - bound_share)*c_3}
      bump_stop: {gap: bump_gap, stiffness: bump_ratio*k_3}
    tire: {stiffness: kt_3, damping: ct_3, lift_off: true}
    contact: q_3
  axle_4:
    body: trailer
    x: -(b_6 + b_5 + b_8)
    mass: m_4
    suspension:
      stiffness: k_4
      damping: {bound: bound_share*c_4, rebound: (2 - bound_share)*c_4}
      bump_stop: {gap: bump_gap, stiffness: bump_ratio*k_4}
    tire: {stiffness: kt_4, damping: ct_4, lift_off: true}
    contact: q_4
  axle_5:
    body: trailer
    x: -(b_6 + b_5 + b_4)
    mass: m_5
    suspension:
      stiffness: k_5
      damping: {bound: bound_share*c_5, rebound: (2 - bound_share)*c_5}
      bump_stop: {gap: bump_gap, stiffness: bump_ratio*k_5}
    tire: {stiffness: kt_5, damping: ct_5, lift_off: true}
    contact: q_5
  axle_6:
    body: trailer
    x: -(b_6 + b_5 + b_7)
    mass: m_6
    suspension:
      stiffness: k_6
      damping: {bound: bound_share*c_6, rebound: (2 - bound_share)*c_6}
      bump_stop: {gap: bump_gap, stiffness: bump_ratio*k_6}
    tire: {stiffness: kt_6, damping: ct_6, lift_off: true}
    contact: q_6

points:
  driver_seat: {body: tractor, x: seat_x, z: seat_z}

# The paper's order (Eq. 2): y_t, theta_t, theta_s, y_1 ... y_6.
coordinates:
  - tractor.bounce
  - tractor.pitch
  - trailer.pitch
  - axle_1.bounce
  - axle_2.bounce
  - axle_3.bounce
  - axle_4.bounce
  - axle_5.bounce
  - axle_6.bounce

outputs:
  driver_seat_vertical: {kind: vertical_acceleration, point: driver_seat}
  driver_seat_fore_aft: {kind: fore_aft_acceleration, point: driver_seat}
  tractor_cg_vertical: {kind: vertical_acceleration, point: tractor}
  trailer_cg_vertical: {kind: vertical_acceleration, point: trailer}
  suspension_deflection_1: {kind: suspension_deflection, spring: axle_1}
  suspension_deflection_2: {kind: suspension_deflection, spring: axle_2}
  suspension_deflection_3: {kind: suspension_deflection, spring: axle_3}
  suspension_deflection_4: {kind: suspension_deflection, spring: axle_4}
  suspension_deflection_5: {kind: suspension_deflection, spring: axle_5}
  suspension_deflection_6: {kind: suspension_deflection, spring: axle_6}
  tire_force_1: {kind: dynamic_tire_force, axle: axle_1}
  tire_force_2: {kind: dynamic_tire_force, axle: axle_2}
  tire_force_3: {kind: dynamic_tire_force, axle: axle_3}
  tire_force_4: {kind: dynamic_tire_force, axle: axle_4}
  tire_force_5: {kind: dynamic_tire_force, axle: axle_5}
  tire_force_6: {kind: dynamic_tire_force, axle: axle_6}

# ISO 2631-1:1997 6.5: the seat's overall vibration total value over the axes the pitch-plane
# model has (comfort factors: k = 1 for x and z).
vibration_totals:
  driver_seat: {factors: comfort, axes: {x: driver_seat_fore_aft, z: driver_seat_vertical}}
