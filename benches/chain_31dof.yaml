model: chain_momentum_10
description: generated road train of 10 pinned bodies on two axles each (bench)
fore_aft: momentum
parameters:
  L: {value: 8, unit: m, assumed: true, note: "bench"}
  b_f: {value: 2.5, unit: m, assumed: true, note: "bench"}
  b_r: {value: 2.5, unit: m, assumed: true, note: "bench"}
  h_g: {value: 1, unit: m, assumed: true, note: "bench"}
  m_1: {value: 10500, unit: kg, assumed: true, note: "bench"}
  I_1: {value: 63000, unit: kg*m^2, assumed: true, note: "bench"}
  mu_1f: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_1f: {value: 525, unit: kN/m, assumed: true, note: "bench"}
  c_1f: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_1f: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_1f: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  mu_1r: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_1r: {value: 525, unit: kN/m, assumed: true, note: "bench"}
  c_1r: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_1r: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_1r: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  m_2: {value: 11000, unit: kg, assumed: true, note: "bench"}
  I_2: {value: 66000, unit: kg*m^2, assumed: true, note: "bench"}
  mu_2f: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_2f: {value: 550, unit: kN/m, assumed: true, note: "bench"}
  c_2f: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_2f: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_2f: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  mu_2r: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_2r: {value: 550, unit: kN/m, assumed: true, note: "bench"}
  c_2r: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_2r: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_2r: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  m_3: {value: 11500, unit: kg, assumed: true, note: "bench"}
  I_3: {value: 69000, unit: kg*m^2, assumed: true, note: "bench"}
  mu_3f: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_3f: {value: 575, unit: kN/m, assumed: true, note: "bench"}
  c_3f: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_3f: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_3f: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  mu_3r: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_3r: {value: 575, unit: kN/m, assumed: true, note: "bench"}
  c_3r: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_3r: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_3r: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  m_4: {value: 12000, unit: kg, assumed: true, note: "bench"}
  I_4: {value: 72000, unit: kg*m^2, assumed: true, note: "bench"}
  mu_4f: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_4f: {value: 600, unit: kN/m, assumed: true, note: "bench"}
  c_4f: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_4f: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_4f: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  mu_4r: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_4r: {value: 600, unit: kN/m, assumed: true, note: "bench"}
  c_4r: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_4r: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_4r: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  m_5: {value: 10000, unit: kg, assumed: true, note: "bench"}
  I_5: {value: 60000, unit: kg*m^2, assumed: true, note: "bench"}
  mu_5f: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_5f: {value: 500, unit: kN/m, assumed: true, note: "bench"}
  c_5f: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_5f: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_5f: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  mu_5r: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_5r: {value: 500, unit: kN/m, assumed: true, note: "bench"}
  c_5r: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_5r: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_5r: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  m_6: {value: 10500, unit: kg, assumed: true, note: "bench"}
  I_6: {value: 63000, unit: kg*m^2, assumed: true, note: "bench"}
  mu_6f: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_6f: {value: 525, unit: kN/m, assumed: true, note: "bench"}
  c_6f: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_6f: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_6f: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  mu_6r: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_6r: {value: 525, unit: kN/m, assumed: true, note: "bench"}
  c_6r: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_6r: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_6r: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  m_7: {value: 11000, unit: kg, assumed: true, note: "bench"}
  I_7: {value: 66000, unit: kg*m^2, assumed: true, note: "bench"}
  mu_7f: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_7f: {value: 550, unit: kN/m, assumed: true, note: "bench"}
  c_7f: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_7f: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_7f: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  mu_7r: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_7r: {value: 550, unit: kN/m, assumed: true, note: "bench"}
  c_7r: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_7r: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_7r: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  m_8: {value: 11500, unit: kg, assumed: true, note: "bench"}
  I_8: {value: 69000, unit: kg*m^2, assumed: true, note: "bench"}
  mu_8f: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_8f: {value: 575, unit: kN/m, assumed: true, note: "bench"}
  c_8f: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_8f: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_8f: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  mu_8r: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_8r: {value: 575, unit: kN/m, assumed: true, note: "bench"}
  c_8r: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_8r: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_8r: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  m_9: {value: 12000, unit: kg, assumed: true, note: "bench"}
  I_9: {value: 72000, unit: kg*m^2, assumed: true, note: "bench"}
  mu_9f: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_9f: {value: 600, unit: kN/m, assumed: true, note: "bench"}
  c_9f: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_9f: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_9f: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  mu_9r: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_9r: {value: 600, unit: kN/m, assumed: true, note: "bench"}
  c_9r: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_9r: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_9r: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  m_10: {value: 10000, unit: kg, assumed: true, note: "bench"}
  I_10: {value: 60000, unit: kg*m^2, assumed: true, note: "bench"}
  mu_10f: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_10f: {value: 500, unit: kN/m, assumed: true, note: "bench"}
  c_10f: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_10f: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_10f: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
  mu_10r: {value: 600, unit: kg, assumed: true, note: "bench"}
  k_10r: {value: 500, unit: kN/m, assumed: true, note: "bench"}
  c_10r: {value: 20, unit: kN*s/m, assumed: true, note: "bench"}
  kt_10r: {value: 2000, unit: kN/m, assumed: true, note: "bench"}
  ct_10r: {value: 1000, unit: N*s/m, assumed: true, note: "bench"}
bodies:
  body_1: {mass: m_1, pitch_inertia: I_1, cg: {x: -0*L, z: h_g}, motions: [bounce, pitch, fore_aft]}
  body_2: {mass: m_2, pitch_inertia: I_2, cg: {x: -1*L, z: h_g}, motions: [bounce, pitch, fore_aft]}
  body_3: {mass: m_3, pitch_inertia: I_3, cg: {x: -2*L, z: h_g}, motions: [bounce, pitch, fore_aft]}
  body_4: {mass: m_4, pitch_inertia: I_4, cg: {x: -3*L, z: h_g}, motions: [bounce, pitch, fore_aft]}
  body_5: {mass: m_5, pitch_inertia: I_5, cg: {x: -4*L, z: h_g}, motions: [bounce, pitch, fore_aft]}
  body_6: {mass: m_6, pitch_inertia: I_6, cg: {x: -5*L, z: h_g}, motions: [bounce, pitch, fore_aft]}
  body_7: {mass: m_7, pitch_inertia: I_7, cg: {x: -6*L, z: h_g}, motions: [bounce, pitch, fore_aft]}
  body_8: {mass: m_8, pitch_inertia: I_8, cg: {x: -7*L, z: h_g}, motions: [bounce, pitch, fore_aft]}
  body_9: {mass: m_9, pitch_inertia: I_9, cg: {x: -8*L, z: h_g}, motions: [bounce, pitch, fore_aft]}
  body_10: {mass: m_10, pitch_inertia: I_10, cg: {x: -9*L, z: h_g}, motions: [bounce, pitch, fore_aft]}
joints:
  coupling_1: {type: pin, bodies: [body_1, body_2], at: {x: -0.5*L, z: 0}}
  coupling_2: {type: pin, bodies: [body_2, body_3], at: {x: -1.5*L, z: 0}}
  coupling_3: {type: pin, bodies: [body_3, body_4], at: {x: -2.5*L, z: 0}}
  coupling_4: {type: pin, bodies: [body_4, body_5], at: {x: -3.5*L, z: 0}}
  coupling_5: {type: pin, bodies: [body_5, body_6], at: {x: -4.5*L, z: 0}}
  coupling_6: {type: pin, bodies: [body_6, body_7], at: {x: -5.5*L, z: 0}}
  coupling_7: {type: pin, bodies: [body_7, body_8], at: {x: -6.5*L, z: 0}}
  coupling_8: {type: pin, bodies: [body_8, body_9], at: {x: -7.5*L, z: 0}}
  coupling_9: {type: pin, bodies: [body_9, body_10], at: {x: -8.5*L, z: 0}}
axles:
  axle_1f: {body: body_1, x: -0*L + b_f, mass: mu_1f, suspension: {stiffness: k_1f, damping: c_1f}, tire: {stiffness: kt_1f, damping: ct_1f}}
  axle_1r: {body: body_1, x: -0*L - b_r, mass: mu_1r, suspension: {stiffness: k_1r, damping: c_1r}, tire: {stiffness: kt_1r, damping: ct_1r}}
  axle_2f: {body: body_2, x: -1*L + b_f, mass: mu_2f, suspension: {stiffness: k_2f, damping: c_2f}, tire: {stiffness: kt_2f, damping: ct_2f}}
  axle_2r: {body: body_2, x: -1*L - b_r, mass: mu_2r, suspension: {stiffness: k_2r, damping: c_2r}, tire: {stiffness: kt_2r, damping: ct_2r}}
  axle_3f: {body: body_3, x: -2*L + b_f, mass: mu_3f, suspension: {stiffness: k_3f, damping: c_3f}, tire: {stiffness: kt_3f, damping: ct_3f}}
  axle_3r: {body: body_3, x: -2*L - b_r, mass: mu_3r, suspension: {stiffness: k_3r, damping: c_3r}, tire: {stiffness: kt_3r, damping: ct_3r}}
  axle_4f: {body: body_4, x: -3*L + b_f, mass: mu_4f, suspension: {stiffness: k_4f, damping: c_4f}, tire: {stiffness: kt_4f, damping: ct_4f}}
  axle_4r: {body: body_4, x: -3*L - b_r, mass: mu_4r, suspension: {stiffness: k_4r, damping: c_4r}, tire: {stiffness: kt_4r, damping: ct_4r}}
  axle_5f: {body: body_5, x: -4*L + b_f, mass: mu_5f, suspension: {stiffness: k_5f, damping: c_5f}, tire: {stiffness: kt_5f, damping: ct_5f}}
  axle_5r: {body: body_5, x: -4*L - b_r, mass: mu_5r, suspension: {stiffness: k_5r, damping: c_5r}, tire: {stiffness: kt_5r, damping: ct_5r}}
  axle_6f: {body: body_6, x: -5*L + b_f, mass: mu_6f, suspension: {stiffness: k_6f, damping: c_6f}, tire: {stiffness: kt_6f, damping: ct_6f}}
  axle_6r: {body: body_6, x: -5*L - b_r, mass: mu_6r, suspension: {stiffness: k_6r, damping: c_6r}, tire: {stiffness: kt_6r, damping: ct_6r}}
  axle_7f: {body: body_7, x: -6*L + b_f, mass: mu_7f, suspension: {stiffness: k_7f, damping: c_7f}, tire: {stiffness: kt_7f, damping: ct_7f}}
  axle_7r: {body: body_7, x: -6*L - b_r, mass: mu_7r, suspension: {stiffness: k_7r, damping: c_7r}, tire: {stiffness: kt_7r, damping: ct_7r}}
  axle_8f: {body: body_8, x: -7*L + b_f, mass: mu_8f, suspension: {stiffness: k_8f, damping: c_8f}, tire: {stiffness: kt_8f, damping: ct_8f}}
  axle_8r: {body: body_8, x: -7*L - b_r, mass: mu_8r, suspension: {stiffness: k_8r, damping: c_8r}, tire: {stiffness: kt_8r, damping: ct_8r}}
  axle_9f: {body: body_9, x: -8*L + b_f, mass: mu_9f, suspension: {stiffness: k_9f, damping: c_9f}, tire: {stiffness: kt_9f, damping: ct_9f}}
  axle_9r: {body: body_9, x: -8*L - b_r, mass: mu_9r, suspension: {stiffness: k_9r, damping: c_9r}, tire: {stiffness: kt_9r, damping: ct_9r}}
  axle_10f: {body: body_10, x: -9*L + b_f, mass: mu_10f, suspension: {stiffness: k_10f, damping: c_10f}, tire: {stiffness: kt_10f, damping: ct_10f}}
  axle_10r: {body: body_10, x: -9*L - b_r, mass: mu_10r, suspension: {stiffness: k_10r, damping: c_10r}, tire: {stiffness: kt_10r, damping: ct_10r}}
outputs:
  body_1_vertical: {kind: vertical_acceleration, point: body_1}
  suspension_deflection_1f: {kind: suspension_deflection, spring: axle_1f}
  tire_force_10r: {kind: dynamic_tire_force, axle: axle_10r}
