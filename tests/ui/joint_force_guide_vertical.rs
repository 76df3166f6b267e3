// A joint_force output asks for the vertical force of a vertical guide, which slides freely.
ridegen::model!(
    Bad,
    yaml = r#"
model: cab
parameters:
  m_t: {value: 3000, unit: kg, source: test}
  m_c: {value: 800, unit: kg, source: test}
  m_a: {value: 500, unit: kg, source: test}
  k: {value: 1000, unit: kN/m, source: test}
  k_c: {value: 100, unit: kN/m, source: test}
  k_t: {value: 4000, unit: kN/m, source: test}
bodies:
  tractor: {mass: m_t, motions: [bounce, fore_aft]}
  cab: {mass: m_c, motions: [bounce, fore_aft]}
joints:
  cab_guide: {type: guide, bodies: [tractor, cab], at: {x: 0, z: 0}}
springs:
  cab_mount: {from: {body: cab, x: 0}, to: {body: tractor, x: 0}, stiffness: k_c}
axles:
  axle: {body: tractor, x: 0, mass: m_a, suspension: {stiffness: k}, tire: {stiffness: k_t}}
outputs:
  cab_lift: {kind: joint_force, joint: cab_guide, component: vertical}
"#
);

fn main() {}
