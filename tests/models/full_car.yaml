# A 7-DOF full car with roll, written as a user would from docs/model-format.md: one body
# (bounce, pitch, roll), four independent wheels, an anti-roll bar across the front wheels, and
# the driver's seat left of the centre line. Test data: every value is assumed.
model: full_car
description: >
  Passenger car: body bounce, pitch and roll on four independent wheels (each bounces), a front
  anti-roll bar; 7 degrees of freedom, four road contacts on two tracks.
parameters:
  m: {value: 1400, unit: kg, assumed: true, description: "Sprung mass", note: "A typical mid-size passenger car (test data)."}
  I_y: {value: 2200, unit: kg*m^2, assumed: true, description: "Pitch inertia", note: "A typical mid-size passenger car (test data)."}
  I_x: {value: 500, unit: kg*m^2, assumed: true, description: "Roll inertia", note: "A typical mid-size passenger car (test data)."}
  m_w: {value: 40, unit: kg, assumed: true, description: "Unsprung mass per wheel", note: "A typical mid-size passenger car (test data)."}
  k_f: {value: 30, unit: kN/m, assumed: true, description: "Front spring rate (per wheel)", note: "A typical mid-size passenger car (test data)."}
  k_r: {value: 26, unit: kN/m, assumed: true, description: "Rear spring rate (per wheel)", note: "A typical mid-size passenger car (test data)."}
  c_f: {value: 2.2, unit: kN*s/m, assumed: true, description: "Front damping (per wheel)", note: "A typical mid-size passenger car (test data)."}
  c_r: {value: 2.0, unit: kN*s/m, assumed: true, description: "Rear damping (per wheel)", note: "A typical mid-size passenger car (test data)."}
  k_t: {value: 220, unit: kN/m, assumed: true, description: "Tire rate", note: "A typical mid-size passenger car (test data)."}
  a: {value: 1.2, unit: m, assumed: true, description: "Front axle ahead of the CG", note: "A typical mid-size passenger car (test data)."}
  b: {value: 1.5, unit: m, assumed: true, description: "Rear axle behind the CG", note: "A typical mid-size passenger car (test data)."}
  t_f: {value: 1.55, unit: m, assumed: true, description: "Front track", note: "A typical mid-size passenger car (test data)."}
  t_r: {value: 1.5, unit: m, assumed: true, description: "Rear track", note: "A typical mid-size passenger car (test data)."}
  k_bar: {value: 25, unit: kN*m/rad, assumed: true, description: "Front anti-roll bar roll stiffness", note: "A typical mid-size passenger car (test data)."}
  seat_x: {value: 0.3, unit: m, assumed: true, description: "Seat ahead of the CG", note: "A typical mid-size passenger car (test data)."}
  seat_y: {value: 0.38, unit: m, assumed: true, description: "Seat left of the centre line", note: "A typical mid-size passenger car (test data)."}
  seat_z: {value: 0.25, unit: m, assumed: true, description: "Seat above the CG", note: "A typical mid-size passenger car (test data)."}
bodies:
  body: {mass: m, pitch_inertia: I_y, roll_inertia: I_x, motions: [bounce, pitch, roll]}
axles:
  fl: {body: body, x: a, y: t_f/2, mass: m_w, suspension: {stiffness: k_f, damping: c_f}, tire: {stiffness: k_t}}
  fr: {body: body, x: a, y: -t_f/2, mass: m_w, suspension: {stiffness: k_f, damping: c_f}, tire: {stiffness: k_t}}
  rl: {body: body, x: -b, y: t_r/2, mass: m_w, suspension: {stiffness: k_r, damping: c_r}, tire: {stiffness: k_t}}
  rr: {body: body, x: -b, y: -t_r/2, mass: m_w, suspension: {stiffness: k_r, damping: c_r}, tire: {stiffness: k_t}}
anti_roll_bars:
  front: {body: body, wheels: [fl, fr], roll_stiffness: k_bar}
points:
  seat: {body: body, x: seat_x, y: seat_y, z: seat_z}
outputs:
  driver_seat_vertical: {kind: vertical_acceleration, point: seat}
  body_roll: {kind: roll_acceleration, body: body}
