# A three-dimensional model with one mistake in each new key (issue 13): every one is reported
# in one run, located, with a hint where one helps. Used by tests/bad_models.rs.
model: bad_3d
parameters:
  m: {value: 3000, unit: kg, source: test}
  I: {value: 9000, unit: kg*m^2, source: test}
  m_a: {value: 500, unit: kg, source: test}
  J: {value: 300, unit: kg*m^2, source: test}
  k: {value: 1000, unit: kN/m, source: test}
  k_t: {value: 4000, unit: kN/m, source: test}
  K: {value: 50, unit: kN*m/rad, source: test}
  B: {value: 2, unit: m, source: test}
  h: {value: 1, unit: m, source: test}
bodies:
  tractor: {mass: m, pitch_inertia: I, motions: [bounce, pitch, roll]}
  trailer: {mass: m, roll_inertia: I, inertia_xy: I, cg: {x: -B}, motions: [bounce, roll]}
  cab: {mass: m_a, cg: {x: h, y: h, z: h}, motions: [bounce]}
joints:
  fifth_wheel: {type: pin, bodies: [tractor, trailer], at: {x: -h, y: 0}}
  hitch: {type: pin, bodies: [tractor, trailer], at: {x: -B}, roll: lock}
axles:
  front: {body: tractor, x: h, mass: m_a, track: B, suspension: {stiffness: k}, tire: {stiffness: k_t}}
  rear: {body: tractor, x: -h, mass: m_a, track: B, roll_inertia: J, suspension: {stiffness: k}, tire: {stiffness: k_t, lift_off: true}}
  middle: {body: tractor, x: 0, mass: m_a, track: B, roll_inertia: J, contact: q_middle, tire: {stiffness: k_t}}
  single: {body: trailer, x: -B, mass: m_a, suspension: {stiffness: k, track: B}, tire: {stiffness: k_t}}
springs:
  extra: {from: {body: trailer, x: -B, y: h}, to: {axle: single, y: h}, stiffness: k}
anti_roll_bars:
  bar: {body: tractor, axle: single, roll_stiffness: K}
  bar2: {body: tractor, axle: rear, torsional_stiffness: K, arm: h}
outputs:
  rear_force: {kind: dynamic_tire_force, axle: rear}
  bad_contact: {kind: dynamic_tire_force, contact: rear_lft}
  no_roll: {kind: roll_acceleration, body: cab}
