# A small tractor and semi-trailer pinned at a fifth wheel, with every output kind of the
# rotational, relative and joint-force family: the generated solver against the interpreted
# one (tests/generated.rs). Round test values, not a real vehicle.
model: articulated_outputs
parameters:
  m_t: {value: 3000, unit: kg, source: test}
  I_t: {value: 9000, unit: kg*m^2, source: test}
  m_s: {value: 20000, unit: kg, source: test}
  I_s: {value: 300000, unit: kg*m^2, source: test}
  m_a: {value: 500, unit: kg, source: test}
  k: {value: 1000, unit: kN/m, source: test}
  c: {value: 20, unit: kN*s/m, source: test}
  k_t: {value: 4000, unit: kN/m, source: test}
  c_t: {value: 2, unit: kN*s/m, source: test}
  b: {value: 1.5, unit: m, source: test}
  p: {value: 2, unit: m, source: test}
  s: {value: 6, unit: m, source: test}
  h: {value: 1, unit: m, source: test}
bodies:
  tractor: {mass: m_t, pitch_inertia: I_t, motions: [bounce, pitch, fore_aft]}
  trailer: {mass: m_s, pitch_inertia: I_s, cg: {x: -s, z: h}, motions: [bounce, pitch, fore_aft]}
joints:
  fifth_wheel: {type: pin, bodies: [tractor, trailer], at: {x: -p, z: h}}
axles:
  front: {body: tractor, x: b, mass: m_a, suspension: {stiffness: k, damping: c}, tire: {stiffness: k_t, damping: c_t}}
  rear: {body: tractor, x: -b, mass: m_a, suspension: {stiffness: k, damping: c}, tire: {stiffness: k_t, damping: c_t}}
  tandem: {body: trailer, x: "-(s + b)", mass: m_a, suspension: {stiffness: k, damping: c}, tire: {stiffness: k_t}}
points:
  nose: {body: trailer, x: -p, z: h}
  tandem_point: {body: trailer, x: "-(s + b)"}
  seat: {body: tractor, x: b, z: h}
outputs:
  fifth_wheel_vertical: {kind: joint_force, joint: fifth_wheel, component: vertical}
  fifth_wheel_fore_aft: {kind: joint_force, joint: fifth_wheel, component: fore_aft}
  trailer_pitch: {kind: pitch_acceleration, body: trailer}
  articulation: {kind: articulation_angle, joint: fifth_wheel}
  nose_over_tandem: {kind: relative_displacement, from: nose, to: tandem_point}
  rear_damper_rate: {kind: suspension_velocity, damper: rear}
  tandem_spring_rate: {kind: suspension_velocity, spring: tandem}
  seat_vertical: {kind: vertical_acceleration, point: seat}
  seat_fore_aft: {kind: fore_aft_acceleration, point: seat}
  tractor_pitch: {kind: pitch_acceleration, body: tractor}
vibration_totals:
  seat: {axes: {x: seat_fore_aft, z: seat_vertical, ry: tractor_pitch}}
  seat_health: {factors: health, axes: {z: seat_vertical, x: seat_fore_aft}}
