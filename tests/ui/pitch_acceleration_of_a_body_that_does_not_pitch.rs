// A pitch_acceleration output names a body without the pitch motion.
ridegen::model!(
    Bad,
    yaml = r#"
model: quarter
parameters:
  m_s: {value: 250, unit: kg, source: test}
  m_u: {value: 35, unit: kg, source: test}
  k_s: {value: 16, unit: N/mm, source: test}
  k_t: {value: 160, unit: kN/m, source: test}
bodies:
  body: {mass: m_s, motions: [bounce]}
axles:
  wheel: {body: body, x: 0, mass: m_u, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}
outputs:
  body_pitch: {kind: pitch_acceleration, body: body}
"#
);

fn main() {}
