# Every mistake an anti-roll bar between independent wheels can have, once each
# (tests/bad_models.rs: independent_wheel_bars_report_every_problem_at_once).
model: independent_bar_errors
parameters:
  m: {value: 1400, unit: kg, source: test}
  I: {value: 500, unit: kg*m^2, source: test}
  m_w: {value: 40, unit: kg, source: test}
  k: {value: 30, unit: kN/m, source: test}
  k_t: {value: 220, unit: kN/m, source: test}
  a: {value: 1.2, unit: m, source: test}
  t: {value: 1.5, unit: m, source: test}
  k_bar: {value: 25, unit: kN*m/rad, source: test}
  half_t: {value: 0.75, unit: m, source: test}
bodies:
  car: {mass: m, pitch_inertia: I, roll_inertia: I, motions: [bounce, pitch, roll]}
  pod: {mass: m, motions: [bounce]}
axles:
  fl: {body: car, x: a, y: t/2, mass: m_w, suspension: {stiffness: k}, tire: {stiffness: k_t}}
  fr: {body: car, x: a, y: -t/2, mass: m_w, suspension: {stiffness: k}, tire: {stiffness: k_t}}
  rl: {body: car, x: -a, y: t/2, mass: m_w, suspension: {stiffness: k}, tire: {stiffness: k_t}}
  rc: {body: car, x: -a, y: t/2, mass: m_w, suspension: {stiffness: k}, tire: {stiffness: k_t}}
  beam: {body: car, x: -a, mass: m_w, track: t, roll_inertia: I, suspension: {stiffness: k}, tire: {stiffness: k_t}}
  rr: {body: car, x: -a, y: half_t, mass: m_w, suspension: {stiffness: k}, tire: {stiffness: k_t}}
  pod_wheel: {body: pod, x: 0, y: -t/2, mass: m_w, suspension: {stiffness: k}, tire: {stiffness: k_t}}
anti_roll_bars:
  both: {body: car, axle: beam, wheels: [fl, fr], roll_stiffness: k_bar}
  neither: {body: car, roll_stiffness: k_bar}
  not_a_list: {body: car, wheels: fl, roll_stiffness: k_bar}
  three: {body: car, wheels: [fl, fr, rl], roll_stiffness: k_bar}
  unknown: {body: car, wheels: [fl, fx], roll_stiffness: k_bar}
  beam_wheel: {body: car, wheels: [fl, beam], roll_stiffness: k_bar}
  other_body: {body: car, wheels: [fl, pod_wheel], roll_stiffness: k_bar}
  twice: {body: car, wheels: [fr, fr], roll_stiffness: k_bar}
  same_side: {body: car, wheels: [rl, rc], roll_stiffness: k_bar}
  same_value: {body: car, wheels: [rl, rr], roll_stiffness: k_bar}
  single_axle: {body: car, axle: fl, roll_stiffness: k_bar}
