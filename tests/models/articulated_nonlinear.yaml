# tests/models/articulated_outputs.yaml's tractor and semi-trailer with time-domain nonlinear
# elements on the trailer: its tandem's damper is asymmetric, its travel ends at bump and
# rebound stops, and every tire may leave the road. The fifth wheel's `joint_force` outputs of
# a nonlinear run then carry the elements' corrections (tests/joint_forces.rs checks them
# against the trailer's Newton–Euler; tests/planned.rs steps the compiled model against the
# file). Round test values, not a real vehicle.
model: articulated_nonlinear
parameters:
  m_t: {value: 3000, unit: kg, source: test}
  I_t: {value: 9000, unit: kg*m^2, source: test}
  m_s: {value: 20000, unit: kg, source: test}
  I_s: {value: 300000, unit: kg*m^2, source: test}
  m_a: {value: 500, unit: kg, source: test}
  k: {value: 1000, unit: kN/m, source: test}
  c: {value: 20, unit: kN*s/m, source: test}
  c_b: {value: 8, unit: kN*s/m, source: test}
  c_r: {value: 32, unit: kN*s/m, source: test}
  gap_b: {value: 15, unit: mm, source: test}
  gap_r: {value: 20, unit: mm, source: test}
  k_stop: {value: 8000, unit: kN/m, source: test}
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
  front: {body: tractor, x: b, mass: m_a, suspension: {stiffness: k, damping: c}, tire: {stiffness: k_t, damping: c_t, lift_off: true}}
  rear: {body: tractor, x: -b, mass: m_a, suspension: {stiffness: k, damping: c}, tire: {stiffness: k_t, damping: c_t, lift_off: true}}
  tandem:
    body: trailer
    x: -(s + b)
    mass: m_a
    suspension:
      stiffness: k
      damping: {bound: c_b, rebound: c_r}
      bump_stop: {gap: gap_b, stiffness: k_stop}
      rebound_stop: {gap: gap_r, stiffness: k_stop}
    tire: {stiffness: k_t, damping: c_t, lift_off: true}
points:
  seat: {body: tractor, x: b, z: h}
outputs:
  fifth_wheel_vertical: {kind: joint_force, joint: fifth_wheel, component: vertical}
  fifth_wheel_fore_aft: {kind: joint_force, joint: fifth_wheel, component: fore_aft}
  trailer_vertical: {kind: vertical_acceleration, point: trailer}
  trailer_fore_aft: {kind: fore_aft_acceleration, point: trailer}
  trailer_pitch: {kind: pitch_acceleration, body: trailer}
  tandem_travel: {kind: suspension_deflection, spring: tandem}
  tandem_rate: {kind: suspension_velocity, damper: tandem}
  tandem_tire: {kind: dynamic_tire_force, axle: tandem}
  seat_vertical: {kind: vertical_acceleration, point: seat}
