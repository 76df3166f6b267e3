# A two-axle truck in the pitch plane with every kind of time-domain nonlinear element: tires
# that lift off, a bound/rebound damper at the front, a tabulated (digressive) damper at the
# rear, bump and rebound stops. Values are test values, not a real vehicle's (tests/generated.rs
# steps it generated and interpreted).
model: nonlinear_truck
parameters:
  m_b: {value: 6000, unit: kg, source: test}
  I_b: {value: 20000, unit: kg*m^2, source: test}
  a_f: {value: 1.8, unit: m, source: test}
  a_r: {value: 2.4, unit: m, source: test}
  m_f: {value: 500, unit: kg, source: test}
  m_r: {value: 800, unit: kg, source: test}
  k_f: {value: 300, unit: kN/m, source: test}
  k_r: {value: 500, unit: kN/m, source: test}
  c_fb: {value: 6, unit: kN*s/m, source: test}
  c_fr: {value: 18, unit: kN*s/m, source: test}
  v_1: {value: 0.1, unit: m/s, source: test}
  v_2: {value: 1.0, unit: m/s, source: test}
  f_b1: {value: -1.2, unit: kN, source: test}
  f_b2: {value: -4, unit: kN, source: test}
  f_r1: {value: 2.5, unit: kN, source: test}
  f_r2: {value: 9, unit: kN, source: test}
  gap_b: {value: 40, unit: mm, source: test}
  gap_r: {value: 50, unit: mm, source: test}
  k_stop: {value: 3000, unit: kN/m, source: test}
  kt_f: {value: 1600, unit: kN/m, source: test}
  kt_r: {value: 3200, unit: kN/m, source: test}
  ct_f: {value: 1, unit: kN*s/m, source: test}
bodies:
  body: {mass: m_b, pitch_inertia: I_b, motions: [bounce, pitch]}
axles:
  front:
    body: body
    x: a_f
    mass: m_f
    suspension:
      stiffness: k_f
      damping: {bound: c_fb, rebound: c_fr}
      bump_stop: {gap: gap_b, stiffness: k_stop}
    tire: {stiffness: kt_f, damping: ct_f, lift_off: true}
  rear:
    body: body
    x: -a_r
    mass: m_r
    suspension:
      stiffness: k_r
      damping: {table: [[-v_2, f_b2], [-v_1, f_b1], [0, 0], [v_1, f_r1], [v_2, f_r2]]}
      bump_stop: {gap: gap_b, stiffness: k_stop}
      rebound_stop: {gap: gap_r, stiffness: k_stop}
    tire: {stiffness: kt_r, lift_off: true}
points:
  seat: {body: body, x: a_f}
outputs:
  seat_vertical: {kind: vertical_acceleration, point: seat}
  body_pitch: {kind: pitch_acceleration, body: body}
  front_travel: {kind: suspension_deflection, spring: front}
  rear_travel: {kind: suspension_deflection, spring: rear}
  front_tire: {kind: dynamic_tire_force, axle: front}
  rear_tire: {kind: dynamic_tire_force, axle: rear}
