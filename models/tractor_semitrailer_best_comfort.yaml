# The paper's 9-DOF unsuspended-cabin tractor semi-trailer with the most comfortable suspension
# that `ridegen optimize studies/best_comfort.yaml` finds (spring and damping rates of the steer,
# drive and trailer axle groups, under the study's travel, tire-load and static-deflection
# constraints: the driver seat's mean a_w over the Table 5 cases 1.189 -> 0.915 m/s^2). Every
# other value is the paper's, as in models/tractor_semitrailer.yaml; `ridegen diff
# models/tractor_semitrailer.yaml models/tractor_semitrailer_best_comfort.yaml` reviews the change.
#
# P. Velmurugan, K. Sankaranarayanasamy, L.A. Kumaraswamidhas, K. Pazhanivel, "Ride Comfort
# Analysis of Unsuspended Cabin Tractor Semi-Trailer", Int. J. Vehicle Structures & Systems
# 6(4), 104-109, 2014, doi:10.4273/ijvss.6.4.04. Tables 2-4 give the values below.
#
# Vehicle frame (docs/model-format.md): x forward, z up, origin at the tractor CG in the static
# position; pitch positive nose-up. The paper measures y downward; ridegen's equations use z up,
# so signs of vertical terms differ from the paper's Eqs. 7-15 (see docs/paper-errata.md).
model: tractor_semitrailer_best_comfort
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
  k_1: {value: 259400, unit: N/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Steer axle spring stiffness"}
  k_2: {value: 688400, unit: N/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Drive axle #1 spring stiffness"}
  k_3: {value: 688400, unit: N/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Drive axle #2 spring stiffness"}
  k_4: {value: 746200, unit: N/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Trailer axle #1 spring stiffness"}
  k_5: {value: 746200, unit: N/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Trailer axle #2 spring stiffness"}
  k_6: {value: 746200, unit: N/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Trailer axle #3 spring stiffness"}
  c_1: {value: 5821, unit: N*s/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Steer axle suspension damping"}
  c_2: {value: 16690, unit: N*s/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Drive axle #1 suspension damping"}
  c_3: {value: 16690, unit: N*s/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Drive axle #2 suspension damping"}
  c_4: {value: 56730, unit: N*s/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Trailer axle #1 suspension damping"}
  c_5: {value: 56730, unit: N*s/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Trailer axle #2 suspension damping"}
  c_6: {value: 56730, unit: N*s/m, source: "ridegen optimize studies/best_comfort.yaml, best set (4 significant digits)", description: "Trailer axle #3 suspension damping"}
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
    suspension: {stiffness: k_1, damping: c_1}
    tire: {stiffness: kt_1, damping: ct_1}
    contact: q_1
  axle_2:
    body: tractor
    x: -b_2
    mass: m_2
    suspension: {stiffness: k_2, damping: c_2}
    tire: {stiffness: kt_2, damping: ct_2}
    contact: q_2
  axle_3:
    body: tractor
    x: -b_3
    mass: m_3
    suspension: {stiffness: k_3, damping: c_3}
    tire: {stiffness: kt_3, damping: ct_3}
    contact: q_3
  axle_4:
    body: trailer
    x: -(b_6 + b_5 + b_8)
    mass: m_4
    suspension: {stiffness: k_4, damping: c_4}
    tire: {stiffness: kt_4, damping: ct_4}
    contact: q_4
  axle_5:
    body: trailer
    x: -(b_6 + b_5 + b_4)
    mass: m_5
    suspension: {stiffness: k_5, damping: c_5}
    tire: {stiffness: kt_5, damping: ct_5}
    contact: q_5
  axle_6:
    body: trailer
    x: -(b_6 + b_5 + b_7)
    mass: m_6
    suspension: {stiffness: k_6, damping: c_6}
    tire: {stiffness: kt_6, damping: ct_6}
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
