# A two-axle rigid truck with a suspended cab, in three dimensions: chassis and cab bounce,
# pitch and roll, two solid beam axles (bounce and roll) with an anti-roll bar each, a tire at
# every wheel on two road tracks, and the driver's seat left of the centre line.
#
# Not from a paper: a generic 18 t 4x2 rigid truck written to exercise the three-dimensional
# format. Every value is `assumed`, with its note; inertias are uniform-box estimates
# m (a^2 + b^2)/12 from the stated dimensions.
#
# Vehicle frame (docs/model-format.md): x forward, y left, z up, origin at the chassis CG in the
# static position; pitch positive nose-up, roll positive left side up.
model: rigid_truck_cab_3d
description: >-
  Generic 18 t two-axle rigid truck: chassis (with payload) and cab bounce, pitch and roll; the
  cab on four mounts; front and rear beam axles' bounce and roll with anti-roll bars; four
  road contacts on two tracks. 10 degrees of freedom.

parameters:
  m_c: {value: 14000, unit: kg, assumed: true, description: "Sprung mass of the chassis with its payload",
        note: "An 18 t GVW 4x2 rigid truck: 18 t less the cab (1.2 t) and the axles (1.6 t), rounded to 14 t."}
  Iy_c: {value: 77650, unit: kg*m^2, assumed: true, description: "Pitch inertia of the chassis about its CG",
         note: "Uniform box 8 m long, 1.6 m high: 14 000 (8^2 + 1.6^2)/12 = 77 650 kg m^2."}
  Ix_c: {value: 10280, unit: kg*m^2, assumed: true, description: "Roll inertia of the chassis about its CG",
         note: "Uniform box 2.5 m wide, 1.6 m high: 14 000 (2.5^2 + 1.6^2)/12 = 10 280 kg m^2."}
  m_cab: {value: 1200, unit: kg, assumed: true, description: "Mass of the cab",
          note: "A day cab of a medium truck, about 1.2 t."}
  Iy_cab: {value: 724, unit: kg*m^2, assumed: true, description: "Pitch inertia of the cab about its CG",
           note: "Uniform box 1.8 m long, 2.0 m high: 1200 (1.8^2 + 2^2)/12 = 724 kg m^2."}
  Ix_cab: {value: 929, unit: kg*m^2, assumed: true, description: "Roll inertia of the cab about its CG",
           note: "Uniform box 2.3 m wide, 2.0 m high: 1200 (2.3^2 + 2^2)/12 = 929 kg m^2."}
  x_f: {value: 2.7, unit: m, assumed: true, description: "Chassis CG to the front axle (ahead)",
        note: "4.5 m wheelbase with 40 % of the chassis load on the front axle: x_f = 0.6 x 4.5 m."}
  x_r: {value: 1.8, unit: m, assumed: true, description: "Chassis CG to the rear axle (behind)",
        note: "4.5 m wheelbase less x_f."}
  x_cab: {value: 3.5, unit: m, assumed: true, description: "Chassis CG to the cab CG (ahead)",
          note: "A cab-over cab centred 0.8 m ahead of the front axle."}
  z_cab: {value: 1.2, unit: m, assumed: true, description: "Cab CG above the chassis CG",
          note: "Typical cab-over geometry."}
  x_cm: {value: 0.8, unit: m, assumed: true, description: "Cab CG to its front and to its rear mounts (each way)",
         note: "Mounts near the cab's front and rear walls, 1.6 m apart."}
  y_cm: {value: 0.6, unit: m, assumed: true, description: "Cab mounts left and right of the centre line",
        note: "Mounts on the frame-rail brackets, 1.2 m apart."}
  k_cm: {value: 50000, unit: N/m, assumed: true, description: "Stiffness of each cab mount",
         note: "Four mounts of 50 kN/m give the 1.2 t cab a bounce frequency of about 2 Hz on a rigid chassis."}
  c_cm: {value: 3000, unit: N*s/m, assumed: true, description: "Damping of each cab mount",
         note: "About 25 % of critical damping of the cab's bounce on its mounts."}
  m_fa: {value: 600, unit: kg, assumed: true, description: "Mass of the front (steer) axle with its wheels",
         note: "A 7 t steer axle with wheels and brakes."}
  m_ra: {value: 1000, unit: kg, assumed: true, description: "Mass of the rear (drive) axle with its dual wheels",
         note: "An 11.5 t drive axle with dual wheels, differential and brakes."}
  J_fa: {value: 440, unit: kg*m^2, assumed: true, description: "Roll inertia of the front axle",
         note: "0.7 m_fa (B_f/2)^2, most of the mass near the wheels."}
  J_ra: {value: 580, unit: kg*m^2, assumed: true, description: "Roll inertia of the rear axle",
         note: "0.7 m_ra (B_r/2)^2, as J_fa."}
  B_f: {value: 2.04, unit: m, assumed: true, description: "Front track",
        note: "Typical heavy-truck steer axle track."}
  B_r: {value: 1.82, unit: m, assumed: true, description: "Rear track (centres of the dual pairs)",
        note: "Typical dual-tired drive axle."}
  s_s: {value: 0.85, unit: m, assumed: true, description: "Lateral spacing of the leaf springs",
        note: "Springs under the frame rails, 0.85 m apart."}
  k_f: {value: 250000, unit: N/m, assumed: true, description: "Front spring stiffness, each side",
        note: "About 1.5 Hz chassis bounce at the front with the cab's weight."}
  k_r: {value: 400000, unit: N/m, assumed: true, description: "Rear spring stiffness, each side",
        note: "About 1.6 Hz chassis bounce at the rear, loaded."}
  c_f: {value: 10000, unit: N*s/m, assumed: true, description: "Front damper, each side",
        note: "About 20 % of critical damping of the front bounce."}
  c_r: {value: 14000, unit: N*s/m, assumed: true, description: "Rear damper, each side",
        note: "About 20 % of critical damping of the rear bounce."}
  kt_f: {value: 1000000, unit: N/m, assumed: true, description: "Front tire stiffness, each wheel",
         note: "A 315/80 R22.5 truck tire at its rated load, about 1 MN/m."}
  kt_r: {value: 2000000, unit: N/m, assumed: true, description: "Rear tire stiffness, each dual pair",
         note: "Two tires as kt_f, side by side."}
  ct_f: {value: 600, unit: N*s/m, assumed: true, description: "Front tire damping, each wheel",
         note: "Of the order of the paper's (Velmurugan et al. 2014, Table 4) tire damping."}
  ct_r: {value: 1200, unit: N*s/m, assumed: true, description: "Rear tire damping, each dual pair",
         note: "Twice ct_f."}
  k_arb_f: {value: 150000, unit: N*m/rad, assumed: true, description: "Roll stiffness of the front anti-roll bar",
            note: "Of the order of the front springs' own roll stiffness k_f s_s^2/2 = 90 kN m/rad, as on trucks whose bars add most of the axle's roll stiffness."}
  kt_arb_r: {value: 40000, unit: N*m/rad, assumed: true, description: "Torsional stiffness of the rear anti-roll bar",
             note: "A tubular bar; with its arms and links it gives 250 kN m/rad of roll stiffness."}
  l_arb_r: {value: 0.4, unit: m, assumed: true, description: "Arm length of the rear anti-roll bar", note: "Typical."}
  s_arb_r: {value: 1.0, unit: m, assumed: true, description: "Lateral spacing of the rear bar's drop links", note: "Typical."}
  seat_x: {value: 0.3, unit: m, assumed: true, description: "Driver's seat ahead of the cab CG", note: "Typical cab-over seating."}
  seat_y: {value: 0.5, unit: m, assumed: true, description: "Driver's seat left of the centre line", note: "Left-hand drive."}
  seat_z: {value: 0.1, unit: m, assumed: true, description: "Driver's seat above the cab CG", note: "Typical."}

bodies:
  chassis:
    mass: m_c
    pitch_inertia: Iy_c
    roll_inertia: Ix_c
    motions: [bounce, pitch, roll]
  cab:
    mass: m_cab
    pitch_inertia: Iy_cab
    roll_inertia: Ix_cab
    cg: {x: x_cab, z: z_cab}
    motions: [bounce, pitch, roll]

axles:
  front:
    body: chassis
    x: x_f
    mass: m_fa
    track: B_f
    roll_inertia: J_fa
    suspension: {stiffness: k_f, damping: c_f, track: s_s}
    tire: {stiffness: kt_f, damping: ct_f}
  rear:
    body: chassis
    x: -x_r
    mass: m_ra
    track: B_r
    roll_inertia: J_ra
    suspension: {stiffness: k_r, damping: c_r, track: s_s}
    tire: {stiffness: kt_r, damping: ct_r}

anti_roll_bars:
  front_bar: {body: chassis, axle: front, roll_stiffness: k_arb_f}
  rear_bar: {body: chassis, axle: rear, torsional_stiffness: kt_arb_r, arm: l_arb_r, link_spacing: s_arb_r}

springs:
  cab_front_left: {from: {body: cab, x: x_cab + x_cm, y: y_cm}, to: {body: chassis, x: x_cab + x_cm, y: y_cm}, stiffness: k_cm}
  cab_front_right: {from: {body: cab, x: x_cab + x_cm, y: -y_cm}, to: {body: chassis, x: x_cab + x_cm, y: -y_cm}, stiffness: k_cm}
  cab_rear_left: {from: {body: cab, x: x_cab - x_cm, y: y_cm}, to: {body: chassis, x: x_cab - x_cm, y: y_cm}, stiffness: k_cm}
  cab_rear_right: {from: {body: cab, x: x_cab - x_cm, y: -y_cm}, to: {body: chassis, x: x_cab - x_cm, y: -y_cm}, stiffness: k_cm}
dampers:
  cab_front_left: {from: {body: cab, x: x_cab + x_cm, y: y_cm}, to: {body: chassis, x: x_cab + x_cm, y: y_cm}, damping: c_cm}
  cab_front_right: {from: {body: cab, x: x_cab + x_cm, y: -y_cm}, to: {body: chassis, x: x_cab + x_cm, y: -y_cm}, damping: c_cm}
  cab_rear_left: {from: {body: cab, x: x_cab - x_cm, y: y_cm}, to: {body: chassis, x: x_cab - x_cm, y: y_cm}, damping: c_cm}
  cab_rear_right: {from: {body: cab, x: x_cab - x_cm, y: -y_cm}, to: {body: chassis, x: x_cab - x_cm, y: -y_cm}, damping: c_cm}

points:
  driver_seat: {body: cab, x: x_cab + seat_x, y: seat_y, z: z_cab + seat_z}

outputs:
  driver_seat_vertical: {kind: vertical_acceleration, point: driver_seat}
  driver_seat_fore_aft: {kind: fore_aft_acceleration, point: driver_seat}
  cab_roll: {kind: roll_acceleration, body: cab}
  cab_pitch: {kind: pitch_acceleration, body: cab}
  chassis_roll: {kind: roll_acceleration, body: chassis}
  front_left_tire_force: {kind: dynamic_tire_force, contact: front_left}
  rear_left_tire_force: {kind: dynamic_tire_force, contact: rear_left}
  front_left_spring: {kind: suspension_deflection, spring: front_left}

# ISO 2631-1:1997 6.5 and 8.2.3: the seat's total over fore-aft, vertical, roll and pitch
# (comfort factors 1, 1, 0.63 m/rad, 0.4 m/rad).
vibration_totals:
  driver_seat:
    factors: comfort
    axes: {x: driver_seat_fore_aft, z: driver_seat_vertical, rx: cab_roll, ry: cab_pitch}
