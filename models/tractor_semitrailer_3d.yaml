# The paper's 9-DOF tractor semi-trailer made three-dimensional: roll of the tractor and the
# semi-trailer, both wheel tracks, and every axle a solid beam axle (bounce and roll).
#
# P. Velmurugan, K. Sankaranarayanasamy, L.A. Kumaraswamidhas, K. Pazhanivel, "Ride Comfort
# Analysis of Unsuspended Cabin Tractor Semi-Trailer", Int. J. Vehicle Structures & Systems
# 6(4), 104-109, 2014, doi:10.4273/ijvss.6.4.04. Everything the paper gives is as in
# models/tractor_semitrailer.yaml; each axle's spring, damper and tire are split equally between
# its two sides (a spring and damper at each frame rail, a tire at each wheel), so that the
# model is laterally symmetric and its bounce and pitch are exactly the 9-DOF model's
# (tests/full_vehicle.rs). Track widths, spring spacings and roll inertias are not in the paper:
# they are `assumed`, each with its note, and they change only the roll modes.
#
# Vehicle frame (docs/model-format.md): x forward, y left, z up, origin at the tractor CG in the
# static position; pitch positive nose-up, roll positive left side up.
model: tractor_semitrailer_3d
description: >-
  Velmurugan et al. (2014) tractor semi-trailer in three dimensions: tractor bounce, pitch and
  roll, trailer pitch (its roll coupled to the tractor's at the fifth wheel), six beam axles'
  bounce and roll, one tire per wheel on two road tracks; fore-aft motion eliminated by
  conservation of momentum (paper Eq. 6).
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
  seat_y: {value: 0.55, unit: m, assumed: true, description: "Driver's seat left of the centre line",
           note: "Not in the paper (a pitch-plane model has no lateral dimension); a left-hand-drive cab-over seat about 0.55 m left of the centre line of a 2.3-2.5 m wide cab."}

  # Lateral dimensions and roll inertias: not in the paper (a pitch-plane model has none). They
  # change only the roll modes: the bounce and pitch of this model are the 9-DOF model's exactly.
  B_1: {value: 2.04, unit: m, assumed: true, description: "Steer axle track (tire contact centres)",
        note: "Not in the paper; 2.04 m, a typical European heavy-truck steer axle track (2.55 m maximum vehicle width, Directive 96/53/EC, less the tire width)."}
  B_2: {value: 1.83, unit: m, assumed: true, description: "Drive axle #1 track (centres of the dual-tire pairs)",
        note: "Not in the paper; 1.83 m, typical for a dual-tired drive axle (the centre of each dual pair)."}
  B_3: {value: 1.83, unit: m, assumed: true, description: "Drive axle #2 track (centres of the dual-tire pairs)",
        note: "Not in the paper; as B_2."}
  B_4: {value: 2.04, unit: m, assumed: true, description: "Trailer axle #1 track",
        note: "Not in the paper; 2.04 m, a typical semi-trailer axle track with single wide-base tires."}
  B_5: {value: 2.04, unit: m, assumed: true, description: "Trailer axle #2 track", note: "Not in the paper; as B_4."}
  B_6: {value: 2.04, unit: m, assumed: true, description: "Trailer axle #3 track", note: "Not in the paper; as B_4."}
  s_f: {value: 0.85, unit: m, assumed: true, description: "Lateral spacing of the tractor's suspension springs",
        note: "Not in the paper; the springs are taken under the frame rails, 0.85 m apart (a common European truck frame width)."}
  s_r: {value: 1.0, unit: m, assumed: true, description: "Lateral spacing of the semi-trailer's suspension springs",
        note: "Not in the paper; 1.0 m, springs (or air bellows) a little outside a trailer's frame rails."}
  Ix_t: {value: 2784, unit: kg*m^2, assumed: true, description: "Roll moment of inertia of the tractor about its CG",
         note: "Not in the paper; a uniform box of the tractor's mass 3259 kg, 2.5 m wide and 2.0 m high: m (w^2 + h^2)/12 = 2784 kg m^2."}
  Ix_s: {value: 36211, unit: kg*m^2, assumed: true, description: "Roll moment of inertia of the loaded semi-trailer about its CG",
         note: "Not in the paper; a uniform box of the trailer's mass 33 400 kg, 2.5 m wide and 2.6 m high (the load): m (w^2 + h^2)/12 = 36 211 kg m^2."}
  J_1: {value: 310, unit: kg*m^2, assumed: true, description: "Roll moment of inertia of the steer axle",
        note: "Not in the paper; 0.7 m_1 (B_1/2)^2, most of the axle's mass (wheels, hubs, brakes) being near its ends."}
  J_2: {value: 448, unit: kg*m^2, assumed: true, description: "Roll moment of inertia of drive axle #1",
        note: "Not in the paper; 0.7 m_2 (B_2/2)^2, as J_1."}
  J_3: {value: 404, unit: kg*m^2, assumed: true, description: "Roll moment of inertia of drive axle #2",
        note: "Not in the paper; 0.7 m_3 (B_3/2)^2, as J_1."}
  J_4: {value: 503, unit: kg*m^2, assumed: true, description: "Roll moment of inertia of trailer axle #1",
        note: "Not in the paper; 0.7 m_4 (B_4/2)^2, as J_1."}
  J_5: {value: 503, unit: kg*m^2, assumed: true, description: "Roll moment of inertia of trailer axle #2", note: "Not in the paper; as J_4."}
  J_6: {value: 503, unit: kg*m^2, assumed: true, description: "Roll moment of inertia of trailer axle #3", note: "Not in the paper; as J_4."}


bodies:
  tractor:
    mass: m_t
    pitch_inertia: I_t
    roll_inertia: Ix_t
    cg: {x: 0, z: 0}
    motions: [bounce, pitch, roll, fore_aft]
  trailer:
    mass: m_s
    pitch_inertia: I_s
    roll_inertia: Ix_s
    cg: {x: -(b_6 + b_5), z: a_1 + a_2}
    motions: [bounce, pitch, roll, fore_aft]

joints:
  # A fifth wheel's plate carries roll moment: the trailer rolls with the tractor.
  fifth_wheel:
    type: pin
    bodies: [tractor, trailer]
    at: {x: -b_6, z: a_1}
    roll: coupled

axles:
  axle_1:
    body: tractor
    x: b_1
    mass: m_1
    track: B_1
    roll_inertia: J_1
    suspension: {stiffness: k_1/2, damping: c_1/2, track: s_f}
    tire: {stiffness: kt_1/2, damping: ct_1/2}
    contact: {left: q_1l, right: q_1r}
  axle_2:
    body: tractor
    x: -b_2
    mass: m_2
    track: B_2
    roll_inertia: J_2
    suspension: {stiffness: k_2/2, damping: c_2/2, track: s_f}
    tire: {stiffness: kt_2/2, damping: ct_2/2}
    contact: {left: q_2l, right: q_2r}
  axle_3:
    body: tractor
    x: -b_3
    mass: m_3
    track: B_3
    roll_inertia: J_3
    suspension: {stiffness: k_3/2, damping: c_3/2, track: s_f}
    tire: {stiffness: kt_3/2, damping: ct_3/2}
    contact: {left: q_3l, right: q_3r}
  axle_4:
    body: trailer
    x: -(b_6 + b_5 + b_8)
    mass: m_4
    track: B_4
    roll_inertia: J_4
    suspension: {stiffness: k_4/2, damping: c_4/2, track: s_r}
    tire: {stiffness: kt_4/2, damping: ct_4/2}
    contact: {left: q_4l, right: q_4r}
  axle_5:
    body: trailer
    x: -(b_6 + b_5 + b_4)
    mass: m_5
    track: B_5
    roll_inertia: J_5
    suspension: {stiffness: k_5/2, damping: c_5/2, track: s_r}
    tire: {stiffness: kt_5/2, damping: ct_5/2}
    contact: {left: q_5l, right: q_5r}
  axle_6:
    body: trailer
    x: -(b_6 + b_5 + b_7)
    mass: m_6
    track: B_6
    roll_inertia: J_6
    suspension: {stiffness: k_6/2, damping: c_6/2, track: s_r}
    tire: {stiffness: kt_6/2, damping: ct_6/2}
    contact: {left: q_6l, right: q_6r}

points:
  driver_seat: {body: tractor, x: seat_x, y: seat_y, z: seat_z}

# The 9-DOF model's coordinates in its order (paper Eq. 2), then the roll coordinates.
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
  - tractor.roll
  - axle_1.roll
  - axle_2.roll
  - axle_3.roll
  - axle_4.roll
  - axle_5.roll
  - axle_6.roll

outputs:
  driver_seat_vertical: {kind: vertical_acceleration, point: driver_seat}
  driver_seat_fore_aft: {kind: fore_aft_acceleration, point: driver_seat}
  tractor_roll: {kind: roll_acceleration, body: tractor}
  tractor_cg_vertical: {kind: vertical_acceleration, point: tractor}
  trailer_cg_vertical: {kind: vertical_acceleration, point: trailer}
  suspension_deflection_1l: {kind: suspension_deflection, spring: axle_1_left}
  suspension_deflection_2l: {kind: suspension_deflection, spring: axle_2_left}
  suspension_deflection_3l: {kind: suspension_deflection, spring: axle_3_left}
  suspension_deflection_4l: {kind: suspension_deflection, spring: axle_4_left}
  suspension_deflection_5l: {kind: suspension_deflection, spring: axle_5_left}
  suspension_deflection_6l: {kind: suspension_deflection, spring: axle_6_left}
  tire_force_1l: {kind: dynamic_tire_force, contact: q_1l}
  tire_force_2l: {kind: dynamic_tire_force, contact: q_2l}
  tire_force_3l: {kind: dynamic_tire_force, contact: q_3l}
  tire_force_4l: {kind: dynamic_tire_force, contact: q_4l}
  tire_force_5l: {kind: dynamic_tire_force, contact: q_5l}
  tire_force_6l: {kind: dynamic_tire_force, contact: q_6l}

# ISO 2631-1:1997 6.5: the seat's overall vibration total value over fore-aft, vertical and roll
# (comfort factors: k = 1 for x and z, 0.63 m/rad for rx, 8.2.3; the seat rolls with the cab,
# which is rigid on the tractor).
vibration_totals:
  driver_seat: {factors: comfort, axes: {x: driver_seat_fore_aft, z: driver_seat_vertical, rx: tractor_roll}}
