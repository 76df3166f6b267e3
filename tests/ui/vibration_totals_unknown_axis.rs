// A vibration total over an axis ISO 2631-1 does not have.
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
  body_vertical: {kind: vertical_acceleration, point: body}
vibration_totals:
  seat: {axes: {w: body_vertical}}
"#
);

fn main() {}
