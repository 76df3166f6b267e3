// A tabulated damper whose rows do not pass through [0, 0], and a tire whose lift_off is not a
// boolean: both reported at the YAML.
ridegen::model!(
    Bad,
    yaml = r#"
model: quarter
parameters:
  m_s: {value: 250, unit: kg, source: test}
  m_u: {value: 35, unit: kg, source: test}
  k_s: {value: 16, unit: N/mm, source: test}
  k_t: {value: 160, unit: kN/m, source: test}
  v_1: {value: 0.2, unit: m/s, source: test}
  f_1: {value: 300, unit: N, source: test}
bodies:
  body: {mass: m_s, motions: [bounce]}
axles:
  wheel:
    body: body
    x: 0
    mass: m_u
    suspension: {stiffness: k_s, damping: {table: [[v_1, f_1]]}}
    tire: {stiffness: k_t, lift_off: "yes"}
"#
);

fn main() {}
