//! Joint reactions checked against Newton–Euler, written here from the documented conventions
//! (docs/model-format.md) and the model's data, not from the derivation's multipliers:
//!
//! - statics: the force and moment balance of the trailer (body plus its axles) with the static
//!   contact loads;
//! - dynamics, frequency domain: every body's vertical, fore-aft and pitch equation of motion
//!   with the joint forces, the element forces and its inertia, at several frequencies and
//!   inputs; the total vertical momentum rate against the sum of all tire forces;
//! - dynamics, time domain: the `joint_force` output of a `simulate` run against the trailer's
//!   Newton–Euler from other outputs (its CG's accelerations, its suspensions' deflections and
//!   rates) at every sample — linear, and nonlinear with the element laws (asymmetric dampers,
//!   stops) evaluated here from the model's parameters;
//! - the roll moment of a `roll: coupled` fifth wheel: by hand from an off-centre load, and
//!   from the trailer's moment balance about the x axis.
//!
//! Conventions: x forward, z up, pitch nose-up positive; a body point at `(x_p, z_p)` moves
//! vertically by `z + (x_p − x_g) θ` and fore-aft by `x − (z_p − z_g) θ`; a joint's force is the
//! force on its second body.

use nalgebra::{Complex, DMatrix, DVector};
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::response::default_requests;
use ridegen_analysis::simulate::{SimulationSettings, road_input, simulate_on};
use ridegen_model_spec::derive::{Derivation, derive};
use ridegen_model_spec::spec::{Anchor, Field, JointComponent, Model, Motion, ParameterSet, load};
use ridegen_runtime::road::RoadProfile;
use std::path::Path;

type C = Complex<f64>;

fn model_text(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name);
    std::fs::read_to_string(p).expect("bundled model is readable")
}

fn value(f: &Field, p: &ParameterSet) -> f64 {
    f.expr.eval(&|s| p.lookup(s)).expect("evaluates")
}

/// Relative agreement that fails on NaN.
fn close(a: f64, b: f64, scale: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * scale
}

/// The full coordinates' complex amplitudes (name → value) at `ω` for a unit input at contact
/// `j`, from the reduced solution and J.
struct Motion1<'a> {
    d: &'a Derivation,
    full: Vec<C>,
    omega: f64,
    r: Vec<C>,
    rd: Vec<C>,
    q: DVector<C>,
}

impl<'a> Motion1<'a> {
    fn solve(
        d: &'a Derivation,
        im: &InterpretedModel,
        p: &ParameterSet,
        omega: f64,
        j: usize,
    ) -> Motion1<'a> {
        let n = d.coordinates.len();
        let w = C::new(0.0, omega);
        let a = DMatrix::from_fn(n, n, |r, c| {
            C::new(im.stiffness[(r, c)] - omega * omega * im.mass[(r, c)], 0.0) + w * im.damping[(r, c)]
        });
        let b = DVector::from_fn(n, |r, _| {
            C::new(im.input_stiffness[(r, j)], 0.0) + w * im.input_damping[(r, j)]
        });
        let q = a.lu().solve(&b).expect("regular");
        let jac = d.constraint_jacobian.eval(p).expect("evaluates");
        let nf = d.full_coordinates.len();
        let full = (0..nf)
            .map(|i| (0..n).map(|c| q[c] * jac[i * n + c]).sum())
            .collect();
        let nr = d.inputs.len();
        let mut r = vec![C::new(0.0, 0.0); nr];
        r[j] = C::new(1.0, 0.0);
        let rd = r.iter().map(|x| w * x).collect();
        Motion1 {
            d,
            full,
            omega,
            r,
            rd,
            q,
        }
    }

    fn coord(&self, name: &str) -> C {
        self.d
            .full_coordinates
            .iter()
            .position(|c| c == name)
            .map_or(C::new(0.0, 0.0), |i| self.full[i])
    }

    fn accel(&self, x: C) -> C {
        x * (-self.omega * self.omega)
    }

    fn rate(&self, x: C) -> C {
        x * C::new(0.0, self.omega)
    }

    /// Vertical displacement of an anchor (the test's own kinematics).
    fn anchor(&self, m: &Model, p: &ParameterSet, a: &Anchor) -> C {
        match a {
            Anchor::Ground => C::new(0.0, 0.0),
            Anchor::Axle(i) => self.coord(&format!("{}.bounce", m.axles[*i].name)),
            Anchor::Body { body, x, .. } => {
                let b = &m.bodies[*body];
                self.coord(&format!("{}.bounce", b.name))
                    + self.coord(&format!("{}.pitch", b.name)) * (value(x, p) - value(&b.cg_x, p))
            }
            Anchor::AxlePoint { .. } => {
                panic!("this reference kinematics is the pitch plane's: no beam axles")
            }
        }
    }

    /// A linear output map of the derivation evaluated on this motion.
    fn output(&self, row: &ridegen_model_spec::derive::OutputMap, p: &ParameterSet) -> C {
        let ev = |e: &ridegen_model_spec::symbolic::Expr| e.eval(&|s| p.lookup(s)).expect("evaluates");
        let mut y = C::new(0.0, 0.0);
        for (c, q) in self.q.iter().enumerate() {
            y += *q
                * (ev(&row.displacement[c]) + C::new(0.0, self.omega) * ev(&row.velocity[c])
                    - self.omega * self.omega * ev(&row.acceleration[c]));
        }
        for j in 0..self.r.len() {
            y += self.r[j] * ev(&row.road[j]) + self.rd[j] * ev(&row.road_rate[j]);
        }
        y
    }
}

/// The joint forces (vertical, fore-aft) on each body, from the derivation's joint forces:
/// `+F` on the joint's second body, `−F` on its first, applied at the joint point.
fn joint_loads(d: &Derivation, mo: &Motion1, p: &ParameterSet) -> Vec<(usize, JointComponent, C, f64, f64)> {
    let m = &d.model;
    let mut out = Vec::new();
    for f in &d.joint_forces {
        let joint = &m.joints[f.joint];
        let value_c = mo.output(&f.dynamic, p);
        let (x, z) = (value(&joint.x, p), value(&joint.z, p));
        out.push((joint.bodies[1], f.component, value_c, x, z));
        out.push((joint.bodies[0], f.component, -value_c, x, z));
    }
    out
}

/// Every body's three Newton–Euler equations, every contact alone, at several frequencies.
fn check_newton_euler(file: &str) {
    let m = load(&model_text(file), file).expect("loads");
    let d = derive(&m).expect("derives");
    let p = m.default_parameters();
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    assert!(!d.joint_forces.is_empty(), "{file} has joint forces");
    for &f_hz in &[0.3, 1.1, 2.7, 6.0, 13.0] {
        let omega = 2.0 * std::f64::consts::PI * f_hz;
        for j in 0..d.inputs.len() {
            let mo = Motion1::solve(&d, &im, &p, omega, j);
            let loads = joint_loads(&d, &mo, &p);
            let mut total_tire = C::new(0.0, 0.0);
            let mut momentum_rate = C::new(0.0, 0.0);
            for (bi, b) in m.bodies.iter().enumerate() {
                let (xg, zg) = (value(&b.cg_x, &p), value(&b.cg_z, &p));
                let mass = value(&b.mass, &p);
                let z = mo.coord(&format!("{}.bounce", b.name));
                let th = mo.coord(&format!("{}.pitch", b.name));
                let x = mo.coord(&format!("{}.fore_aft", b.name));
                momentum_rate += mo.accel(z) * mass;
                let axle_mass: f64 = m
                    .axles
                    .iter()
                    .filter(|a| a.body == bi)
                    .map(|a| value(&a.mass, &p))
                    .sum();
                // Forces and moments about the CG on the body.
                let (mut fz, mut fx, mut my) = (C::new(0.0, 0.0), C::new(0.0, 0.0), C::new(0.0, 0.0));
                for &(body, comp, f, px, pz) in &loads {
                    if body != bi {
                        continue;
                    }
                    match comp {
                        JointComponent::Vertical => {
                            fz += f;
                            my += f * (px - xg);
                        }
                        JointComponent::ForeAft => {
                            fx += f;
                            my -= f * (pz - zg);
                        }
                        // Pitch-plane models: no roll coupling.
                        JointComponent::RollMoment => unreachable!("{file} couples no roll"),
                    }
                }
                for (list, is_spring) in [(&m.springs, true), (&m.dampers, false)] {
                    for e in list.iter() {
                        let k = value(&e.coefficient, &p);
                        let delta = mo.anchor(&m, &p, &e.from) - mo.anchor(&m, &p, &e.to);
                        let tension = if is_spring { delta * k } else { mo.rate(delta) * k };
                        for (end, sign) in [(&e.from, -1.0), (&e.to, 1.0)] {
                            if let Anchor::Body { body, x, .. } = end
                                && *body == bi
                            {
                                fz += tension * sign;
                                my += tension * sign * (value(x, &p) - xg);
                            }
                        }
                    }
                }
                let scale = (mo.accel(z) * mass).norm() + fz.norm() + 1.0;
                let what = format!("{file} {f_hz} Hz input {j} body {}", b.name);
                if b.has(Motion::Bounce) {
                    let res = mo.accel(z) * mass - fz;
                    assert!(
                        close(res.norm(), 0.0, scale, 1e-9),
                        "{what} vertical: residual {res}"
                    );
                }
                if b.has(Motion::Pitch) {
                    let inertia = value(b.pitch_inertia.as_ref().expect("pitches"), &p);
                    let res = mo.accel(th) * inertia - my;
                    let scale = (mo.accel(th) * inertia).norm() + my.norm() + 1.0;
                    assert!(
                        close(res.norm(), 0.0, scale, 1e-9),
                        "{what} pitch: residual {res}"
                    );
                }
                if b.has(Motion::ForeAft) {
                    // The axles ride fore-aft with the body's CG.
                    let res = mo.accel(x) * (mass + axle_mass) - fx;
                    let scale = (mo.accel(x) * (mass + axle_mass)).norm() + fx.norm() + 1.0;
                    assert!(
                        close(res.norm(), 0.0, scale, 1e-9),
                        "{what} fore-aft: residual {res}"
                    );
                }
            }
            for (ai, a) in m.axles.iter().enumerate() {
                let za = mo.coord(&format!("{}.bounce", a.name));
                let kt = value(&a.tire.stiffness, &p);
                let ct = a.tire.damping.as_ref().map_or(0.0, |c| value(c, &p));
                total_tire += (mo.r[ai] - za) * kt + (mo.rd[ai] - mo.rate(za)) * ct;
                momentum_rate += mo.accel(za) * value(&a.mass, &p);
            }
            let scale = total_tire.norm() + momentum_rate.norm();
            assert!(
                close(total_tire.re, momentum_rate.re, scale, 1e-9)
                    && close(total_tire.im, momentum_rate.im, scale, 1e-9),
                "{file} {f_hz} Hz input {j}: Σ tire forces {total_tire} vs momentum rate {momentum_rate}"
            );
        }
    }
}

#[test]
fn joint_forces_satisfy_every_bodys_newton_euler_equations() {
    check_newton_euler("tractor_semitrailer.yaml");
    check_newton_euler("tractor_suspended_cab.yaml");
}

/// `ridegen static`'s joint loads: the trailer with its axles is held by the fifth wheel and
/// its tires, so the pin's vertical force plus the trailer's contact loads carry its weight,
/// and their moments about the pin balance the weights'.
#[test]
fn static_fifth_wheel_load_balances_the_trailer() {
    let file = "tractor_semitrailer.yaml";
    let m = load(&model_text(file), file).expect("loads");
    let d = derive(&m).expect("derives");
    let p = m.default_parameters();
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    let eq = im.static_equilibrium().expect("static");
    let g = p.get("g").expect("g");
    let joint = m
        .joints
        .iter()
        .find(|j| j.name == "fifth_wheel")
        .expect("fifth wheel");
    let load = eq
        .joints
        .iter()
        .find(|j| j.name == "fifth_wheel")
        .expect("reported");
    let pin = load.vertical_n.expect("a pin carries vertical load");
    // No fore-aft force acts statically (all elements are vertical).
    let fx = load.fore_aft_n.expect("both bodies have fore_aft");
    assert!(fx.abs() <= 1e-9 * pin, "static fore-aft force {fx}");
    let trailer = joint.bodies[1];
    let xp = value(&joint.x, &p);
    let body = &m.bodies[trailer];
    let mut weight = value(&body.mass, &p) * g;
    let mut weight_moment = weight * (value(&body.cg_x, &p) - xp);
    let mut support = pin;
    let mut support_moment = 0.0;
    for (a, axle) in m.axles.iter().enumerate().filter(|(_, a)| a.body == trailer) {
        let w = value(&axle.mass, &p) * g;
        let xa = value(&axle.x, &p) - xp;
        weight += w;
        weight_moment += w * xa;
        let contact = eq.contact_loads[a].1;
        support += contact;
        support_moment += contact * xa;
    }
    assert!(
        pin > 0.1 * weight && pin < weight,
        "the pin carries part of the trailer: {pin} of {weight}"
    );
    assert!(
        close(support, weight, weight, 1e-9),
        "vertical: {support} vs weight {weight}"
    );
    assert!(
        close(support_moment, weight_moment, weight_moment.abs(), 1e-9),
        "moment about the pin: {support_moment} vs {weight_moment}"
    );
    // The tractor carries the rest: Σ its contacts − pin = its weight with its axles.
    let tractor = joint.bodies[0];
    let mut tw = value(&m.bodies[tractor].mass, &p) * g;
    let mut tc = -pin;
    for (a, axle) in m.axles.iter().enumerate().filter(|(_, a)| a.body == tractor) {
        tw += value(&axle.mass, &p) * g;
        tc += eq.contact_loads[a].1;
    }
    assert!(close(tc, tw, tw, 1e-9), "tractor: {tc} vs {tw}");
}

/// A guide transmits no vertical force, and a joint's components that the model does not
/// constrain are reported as absent, not zero.
#[test]
fn unconstrained_components_are_absent() {
    let file = "tractor_suspended_cab.yaml";
    let m = load(&model_text(file), file).expect("loads");
    let d = derive(&m).expect("derives");
    let p = m.default_parameters();
    let eq = InterpretedModel::new(&d, &p)
        .expect("evaluates")
        .static_equilibrium()
        .expect("static");
    for (j, load) in m.joints.iter().zip(&eq.joints) {
        assert_eq!(j.name, load.name);
        let comps = j.components(&m);
        assert_eq!(
            load.vertical_n.is_some(),
            comps.contains(&JointComponent::Vertical),
            "{}",
            j.name
        );
        assert_eq!(
            load.fore_aft_n.is_some(),
            comps.contains(&JointComponent::ForeAft),
            "{}",
            j.name
        );
    }
}

/// In a time-domain run, the `joint_force` outputs equal the trailer's Newton–Euler assembled
/// from other outputs at every sample: `F_z = m_s z̈_g + Σ (k Δ + c Δ̇)` over its suspensions and
/// `I_s θ̈ = F_z (x_p − x_g) − F_x (z_p − z_g) − Σ (k Δ + c Δ̇)(x_a − x_g)`.
#[test]
fn simulated_fifth_wheel_force_is_the_trailers_newton_euler() {
    let file = "tractor_semitrailer.yaml";
    let mut text = model_text(file);
    let mut extra = String::from("\n  fw_z: {kind: joint_force, joint: fifth_wheel, component: vertical}\n");
    extra += "  fw_x: {kind: joint_force, joint: fifth_wheel, component: fore_aft}\n";
    extra += "  trailer_az: {kind: vertical_acceleration, point: trailer}\n";
    extra += "  trailer_pitch: {kind: pitch_acceleration, body: trailer}\n";
    for a in ["axle_4", "axle_5", "axle_6"] {
        extra += &format!("  {a}_defl: {{kind: suspension_deflection, spring: {a}}}\n");
        extra += &format!("  {a}_rate: {{kind: suspension_velocity, damper: {a}}}\n");
    }
    let at = text.find("\noutputs:").expect("outputs section") + "\noutputs:".len();
    text.insert_str(at, &extra);
    let m = load(&text, file).expect("loads");
    let d = derive(&m).expect("derives");
    let p = m.default_parameters();
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    let requests = default_requests(&im);
    let settings = SimulationSettings {
        road: RoadProfile::parse("iso8608:C").expect("road"),
        speed_mps: 20.0,
        duration_s: 3.0,
        rate_hz: 500.0,
        seed: 5,
        lead_in_s: 0.5,
        tracks: None,
    };
    let road = road_input(&im, &p, &settings).expect("road");
    let sim = simulate_on(&im, &requests, &road).expect("simulates");
    let series = |name: &str| &sim.outputs.iter().find(|o| o.name == name).expect(name).raw;
    let trailer = &m.bodies[1];
    let (ms, is) = (
        value(&trailer.mass, &p),
        value(trailer.pitch_inertia.as_ref().expect("pitches"), &p),
    );
    let (xg, zg) = (value(&trailer.cg_x, &p), value(&trailer.cg_z, &p));
    let joint = &m.joints[0];
    let (xp, zp) = (value(&joint.x, &p), value(&joint.z, &p));
    let (fz, fx) = (series("fw_z"), series("fw_x"));
    let (az, ath) = (series("trailer_az"), series("trailer_pitch"));
    let peak = fz.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    assert!(
        peak > 100.0,
        "the fifth wheel's dynamic force is exercised: {peak} N"
    );
    for i in 0..fz.len() {
        let (mut susp, mut susp_moment) = (0.0, 0.0);
        for a in ["axle_4", "axle_5", "axle_6"] {
            let ai = m.axles.iter().position(|x| x.name == a).expect("axle");
            let k = value(
                &m.springs
                    .iter()
                    .find(|s| s.name == a)
                    .expect("spring")
                    .coefficient,
                &p,
            );
            let c = value(
                &m.dampers
                    .iter()
                    .find(|s| s.name == a)
                    .expect("damper")
                    .coefficient,
                &p,
            );
            let f = k * series(&format!("{a}_defl"))[i] + c * series(&format!("{a}_rate"))[i];
            susp += f;
            susp_moment += f * (value(&m.axles[ai].x, &p) - xg);
        }
        let vertical = ms * az[i] + susp;
        assert!(
            close(fz[i], vertical, peak, 1e-9),
            "sample {i}: F_z {} vs Newton {vertical}",
            fz[i]
        );
        let moment = fz[i] * (xp - xg) - fx[i] * (zp - zg) - susp_moment;
        let scale = peak * (xp - xg).abs();
        assert!(
            close(is * ath[i], moment, scale, 1e-9),
            "sample {i}: I θ̈ {} vs moments {moment}",
            is * ath[i]
        );
    }
}

/// `pitch_acceleration` of a rigid body is the difference of two points' vertical
/// accelerations over their distance; `relative_displacement` is the difference of the two
/// points' displacements; `articulation_angle` is the difference of the pitch angles.
#[test]
fn rotational_and_relative_outputs_follow_rigid_body_kinematics() {
    let file = "tractor_semitrailer.yaml";
    let mut text = model_text(file);
    let extra = "
  nose_az: {kind: vertical_acceleration, point: nose}
  tail_az: {kind: vertical_acceleration, point: tail}
  nose_z: {kind: vertical_displacement, point: nose}
  tail_z: {kind: vertical_displacement, point: tail}
  nose_tail: {kind: relative_displacement, from: nose, to: tail}
  tractor_pitch_acc: {kind: pitch_acceleration, body: tractor}
  trailer_pitch_acc: {kind: pitch_acceleration, body: trailer}
  articulation: {kind: articulation_angle, joint: fifth_wheel}
";
    let at = text.find("\noutputs:").expect("outputs section") + "\noutputs:".len();
    text.insert_str(at, extra);
    let at = text.find("\npoints:").expect("points section") + "\npoints:".len();
    text.insert_str(
        at,
        "\n  nose: {body: trailer, x: -b_6, z: a_1}\n  tail: {body: trailer, x: -(b_6 + b_5 + b_8), z: 0}",
    );
    let m = load(&text, file).expect("loads");
    let d = derive(&m).expect("derives");
    let p = m.default_parameters();
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    let out = |name: &str| &d.outputs[d.outputs.iter().position(|o| o.name == name).expect(name)];
    let span = p.get("b_5").expect("b_5") + p.get("b_8").expect("b_8");
    for &f_hz in &[0.7, 2.0, 9.0] {
        let omega = 2.0 * std::f64::consts::PI * f_hz;
        for j in 0..d.inputs.len() {
            let mo = Motion1::solve(&d, &im, &p, omega, j);
            let y = |n: &str| mo.output(out(n), &p);
            let pitch = (y("nose_az") - y("tail_az")) / span;
            let got = y("trailer_pitch_acc");
            assert!(
                (got - pitch).norm() <= 1e-9 * (pitch.norm() + 1e-12),
                "{f_hz} Hz {j}: {got} vs {pitch}"
            );
            let rel = y("nose_z") - y("tail_z");
            assert!(
                (y("nose_tail") - rel).norm() <= 1e-12 * (rel.norm() + 1e-15),
                "relative displacement"
            );
            let art = mo.coord("trailer.pitch") - mo.coord("tractor.pitch");
            assert!(
                (y("articulation") - art).norm() <= 1e-12 * (art.norm() + 1e-15),
                "articulation"
            );
            let tractor_pitch = mo.accel(mo.coord("tractor.pitch"));
            assert!(
                (y("tractor_pitch_acc") - tractor_pitch).norm() <= 1e-12 * (tractor_pitch.norm() + 1e-15)
            );
        }
    }
}

/// A variation study limits the dynamic fifth-wheel load through a `joint_force` output with
/// the `rms` measure: the limit decides feasibility on the side of the value it reports. The
/// static measures are refused for joint forces, located, with the alternative in the hint.
#[test]
fn a_study_limits_the_dynamic_fifth_wheel_load() {
    use ridegen_analysis::study::StudyError;
    use ridegen_analysis::variation::engine::{CasePlan, Interpreted, Workspace, evaluate};
    use ridegen_analysis::variation::spec::load_variation_str;
    let dir = tempfile::tempdir().expect("temp dir");
    let mut model = model_text("tractor_semitrailer.yaml");
    let at = model.find("\noutputs:").expect("outputs") + "\noutputs:".len();
    model.insert_str(
        at,
        "\n  fw_z: {kind: joint_force, joint: fifth_wheel, component: vertical}",
    );
    std::fs::write(dir.path().join("model.yaml"), &model).expect("writes");
    let base =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/best_comfort.yaml"))
            .expect("study")
            .replace("model: ../models/tractor_semitrailer.yaml", "model: model.yaml");
    let study_path = dir.path().join("study.yaml");
    assert_eq!(
        base.matches("constraints:\n").count(),
        1,
        "one constraints section"
    );
    let with = |constraint: &str| base.replace("constraints:\n", &format!("constraints:\n{constraint}\n"));
    let v = load_variation_str(
        &with("  fifth_wheel: {measure: rms, outputs: fw_z, max: 1000 kN}"),
        &study_path,
    )
    .expect("loads");
    let plan = CasePlan::new(&v).expect("plan");
    let mut backend = Interpreted::new(&v.study.derivation);
    let mut work = Workspace::default();
    let k = v
        .constraints
        .iter()
        .position(|c| c.name == "fifth_wheel")
        .expect("constraint");
    let e = evaluate(&plan, &v.study, &mut backend, &[], &mut work).expect("evaluates");
    let worst = e.constraint_values[k].0;
    assert!(
        worst.is_finite() && worst > 100.0,
        "r.m.s. dynamic fifth-wheel force {worst} N"
    );
    // The violation is the other constraints' (`e.violation` at the generous limit) plus this
    // one's `v/max − 1` when its limit is below the value.
    for (limit, extra) in [(worst * 1.01, 0.0), (worst * 0.99, 1.0 / 0.99 - 1.0)] {
        let text = with(&format!(
            "  fifth_wheel: {{measure: rms, outputs: fw_z, max: {limit}}}"
        ));
        let v = load_variation_str(&text, &study_path).expect("loads");
        let plan = CasePlan::new(&v).expect("plan");
        let mut backend = Interpreted::new(&v.study.derivation);
        let got = evaluate(&plan, &v.study, &mut backend, &[], &mut work).expect("evaluates");
        assert!(
            (got.violation - (e.violation + extra)).abs() <= 1e-9,
            "limit {limit} N against {worst} N: violation {} vs {} + {extra}",
            got.violation,
            e.violation
        );
    }
    let bad = with("  fifth_wheel: {measure: static, outputs: fw_z, max: 200 kN}");
    let err = match load_variation_str(&bad, &study_path) {
        Err(StudyError::Invalid(d)) => d.to_string(),
        other => panic!("expected a located error, got {:?}", other.map(|_| ())),
    };
    assert!(
        err.contains("'fw_z' is a joint_force output: the static measure is not available"),
        "{err}"
    );
    assert!(
        err.contains("constraints.fifth_wheel.outputs") && err.contains("measure: rms"),
        "{err}"
    );
}

/// The force a spring or damper element carries, tension positive, at deflection `delta` and
/// rate `rate`: its nonlinear law written here from the documented table
/// (docs/model-format.md, "Nonlinear elements"), or the linear one.
fn tension(
    e: &ridegen_model_spec::spec::Element,
    is_spring: bool,
    delta: f64,
    rate: f64,
    p: &ParameterSet,
    nonlinear: bool,
) -> f64 {
    use ridegen_model_spec::kinds::DamperLaw;
    if is_spring {
        let mut f = value(&e.coefficient, p) * delta;
        if nonlinear {
            if let Some(stop) = &e.bump_stop {
                let gap = value(&stop.gap, p);
                if delta < -gap {
                    f += value(&stop.stiffness, p) * (delta + gap);
                }
            }
            if let Some(stop) = &e.rebound_stop {
                let gap = value(&stop.gap, p);
                if delta > gap {
                    f += value(&stop.stiffness, p) * (delta - gap);
                }
            }
        }
        f
    } else {
        match (&e.law, nonlinear) {
            (DamperLaw::BoundRebound { bound, rebound }, true) => {
                let c = if rate < 0.0 { bound } else { rebound };
                value(c, p) * rate
            }
            (DamperLaw::Table { .. }, true) => panic!("tables are not used here"),
            _ => value(&e.coefficient, p) * rate,
        }
    }
}

/// What the trailer's Newton–Euler check found: the largest residual of each equation over
/// the record, relative to the vertical force's r.m.s. (the pitch equation's to its peak
/// moment about the CG).
struct Agreement {
    vertical: f64,
    fore_aft: f64,
    pitch: f64,
    /// The vertical residual with the elements' linear laws instead (what a joint force
    /// without the corrections would have to match).
    vertical_linear_laws: f64,
}

/// Simulates `text` (a model whose joint `fifth_wheel` pins `[tractor, trailer]`) with outputs
/// added for the fifth wheel's force and the trailer's motion and suspension, and checks at
/// every sample the trailer's vertical, fore-aft and pitch equations:
/// `m_s z̈_g = F_z + Σ f_end`, `(m_s + Σ m_axle) ẍ_g = F_x`,
/// `I_s θ̈ = F_z (x_p − x_g) − F_x (z_p − z_g) + Σ f_end (x_end − x_g)`, over the springs' and
/// dampers' ends on the trailer (`f_end = ∓ tension` at the `from` / `to` end).
fn trailer_newton_euler(file: &str, text: &str, settings: &SimulationSettings, nonlinear: bool) -> Agreement {
    let probe = load(text, file).expect("loads");
    let trailer_index = probe
        .bodies
        .iter()
        .position(|b| b.name == "trailer")
        .expect("trailer");
    let on_trailer = |e: &ridegen_model_spec::spec::Element| {
        [&e.from, &e.to]
            .iter()
            .any(|a| matches!(a, Anchor::Body { body, .. } if *body == trailer_index))
    };
    let mut extra = String::from("\n  ne_fz: {kind: joint_force, joint: fifth_wheel, component: vertical}\n");
    extra += "  ne_fx: {kind: joint_force, joint: fifth_wheel, component: fore_aft}\n";
    extra += "  ne_az: {kind: vertical_acceleration, point: trailer}\n";
    extra += "  ne_ax: {kind: fore_aft_acceleration, point: trailer}\n";
    extra += "  ne_pitch: {kind: pitch_acceleration, body: trailer}\n";
    for e in probe.springs.iter().filter(|e| on_trailer(e)) {
        extra += &format!(
            "  ne_s_{0}_defl: {{kind: suspension_deflection, spring: {0}}}\n",
            e.name
        );
        extra += &format!(
            "  ne_s_{0}_rate: {{kind: suspension_velocity, spring: {0}}}\n",
            e.name
        );
    }
    for e in probe.dampers.iter().filter(|e| on_trailer(e)) {
        extra += &format!(
            "  ne_d_{0}_rate: {{kind: suspension_velocity, damper: {0}}}\n",
            e.name
        );
    }
    let mut text = text.to_string();
    let at = text.find("\noutputs:").expect("outputs section") + "\noutputs:".len();
    text.insert_str(at, &extra);
    let m = load(&text, file).expect("loads");
    let d = derive(&m).expect("derives");
    let p = m.default_parameters();
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    assert_eq!(d.nonlinear.is_empty(), !nonlinear, "{file}");
    let requests = default_requests(&im);
    let road = road_input(&im, &p, settings).expect("road");
    let sim = simulate_on(&im, &requests, &road).expect("simulates");
    if nonlinear {
        // The trailer's elements leave their linear laws: its damper rebounds, and a stop
        // engages or a wheel lifts.
        let trailer_elements: Vec<&str> = m
            .springs
            .iter()
            .chain(&m.dampers)
            .filter(|e| on_trailer(e))
            .map(|e| e.name.as_str())
            .collect();
        let active = |state: &str| {
            sim.nonlinear.iter().any(|a| {
                a.state == state && a.fraction > 0.0 && trailer_elements.contains(&a.element.as_str())
            })
        };
        assert!(active("in rebound"), "{file}: a trailer damper rebounds");
        assert!(
            active("on the bump stop") || active("on the rebound stop"),
            "{file}: a trailer stop engages: {:?}",
            sim.nonlinear
        );
        eprintln!("{file}: {:?}", sim.nonlinear);
    }
    let series = |name: &str| &sim.outputs.iter().find(|o| o.name == name).expect(name).raw;
    let trailer = &m.bodies[trailer_index];
    let ms = value(&trailer.mass, &p);
    let is = value(trailer.pitch_inertia.as_ref().expect("pitches"), &p);
    let axles: f64 = m
        .axles
        .iter()
        .filter(|a| a.body == trailer_index)
        .map(|a| value(&a.mass, &p))
        .sum();
    let (xg, zg) = (value(&trailer.cg_x, &p), value(&trailer.cg_z, &p));
    let joint = m
        .joints
        .iter()
        .find(|j| j.name == "fifth_wheel")
        .expect("fifth wheel");
    assert_eq!(joint.bodies[1], trailer_index);
    let (xp, zp) = (value(&joint.x, &p), value(&joint.z, &p));
    let (fz, fx) = (series("ne_fz"), series("ne_fx"));
    let (az, ax, ath) = (series("ne_az"), series("ne_ax"), series("ne_pitch"));
    let rms = (fz.iter().map(|v| v * v).sum::<f64>() / fz.len() as f64).sqrt();
    let peak = fz
        .iter()
        .fold(0.0_f64, |a, v| ridegen_runtime::float::max_nan(a, v.abs()));
    assert!(
        rms > 100.0,
        "{file}: the fifth wheel's dynamic force is exercised: {rms} N"
    );
    // The trailer's element forces and their moments about its CG at sample i.
    let elements = |i: usize, laws: bool| -> (f64, f64) {
        let (mut f, mut moment) = (0.0, 0.0);
        for (list, is_spring, tag) in [(&m.springs, true, "s"), (&m.dampers, false, "d")] {
            for e in list.iter().filter(|e| on_trailer(e)) {
                let delta = if is_spring {
                    series(&format!("ne_{tag}_{}_defl", e.name))[i]
                } else {
                    0.0
                };
                let rate = series(&format!("ne_{tag}_{}_rate", e.name))[i];
                let t = tension(e, is_spring, delta, rate, &p, laws);
                for (end, sign) in [(&e.from, -1.0), (&e.to, 1.0)] {
                    if let Anchor::Body { body, x, .. } = end
                        && *body == trailer_index
                    {
                        f += sign * t;
                        moment += sign * t * (value(x, &p) - xg);
                    }
                }
            }
        }
        (f, moment)
    };
    let mut agreement = Agreement {
        vertical: 0.0,
        fore_aft: 0.0,
        pitch: 0.0,
        vertical_linear_laws: 0.0,
    };
    let worst = |w: &mut f64, r: f64| *w = ridegen_runtime::float::max_nan(*w, r.abs() / rms);
    for i in 0..fz.len() {
        let (f, moment) = elements(i, nonlinear);
        worst(&mut agreement.vertical, ms * az[i] - (fz[i] + f));
        worst(&mut agreement.fore_aft, (ms + axles) * ax[i] - fx[i]);
        // The pitch equation is the reduced system's, as exact as the stepping: relative to
        // the peak moment of the joint force about the CG.
        let arm = (xp - xg).abs();
        worst(
            &mut agreement.pitch,
            (is * ath[i] - (fz[i] * (xp - xg) - fx[i] * (zp - zg) + moment)) / arm * rms / peak,
        );
        let (f_lin, _) = elements(i, false);
        worst(&mut agreement.vertical_linear_laws, ms * az[i] - (fz[i] + f_lin));
    }
    eprintln!(
        "{file}: Newton–Euler residuals / r.m.s. {rms:.1} N: vertical {:.2e}, fore-aft {:.2e}, pitch {:.2e} (linear laws: {:.2e})",
        agreement.vertical, agreement.fore_aft, agreement.pitch, agreement.vertical_linear_laws
    );
    agreement
}

fn assert_agrees(file: &str, a: &Agreement) {
    // `!(x <= tol)` fails on NaN.
    for (what, r) in [
        ("vertical", a.vertical),
        ("fore-aft", a.fore_aft),
        ("pitch", a.pitch),
    ] {
        assert!(r <= 1e-9, "{file} {what}: residual {r:e} of the force's r.m.s.");
    }
}

/// A nonlinear run's fifth-wheel force (lift-off, asymmetric dampers and stops active on the
/// trailer) is the trailer's Newton–Euler with the elements' real forces at every sample, to
/// 1e-9 of the force's r.m.s.; the same balance with the linear laws misses by far more (the
/// corrections are what it tests).
#[test]
fn nonlinear_fifth_wheel_force_is_the_trailers_newton_euler() {
    let cases = [
        (
            "articulated_nonlinear.yaml",
            std::fs::read_to_string(
                Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/articulated_nonlinear.yaml"),
            )
            .expect("readable"),
            "iso8608:D",
            60.0,
        ),
        (
            "tractor_semitrailer_nonlinear.yaml",
            model_text("tractor_semitrailer_nonlinear.yaml"),
            "iso8608:E",
            60.0,
        ),
    ];
    for (file, text, road, kmh) in cases {
        let settings = SimulationSettings {
            road: RoadProfile::parse(road).expect("road"),
            speed_mps: kmh / 3.6,
            duration_s: 4.0,
            rate_hz: 1000.0,
            seed: 7,
            lead_in_s: 1.0,
            tracks: None,
        };
        let a = trailer_newton_euler(file, &text, &settings, true);
        assert_agrees(file, &a);
        assert!(
            a.vertical_linear_laws > 1e-3,
            "{file}: the elements' corrections matter: {:e}",
            a.vertical_linear_laws
        );
    }
}

/// A small 3-D tractor and semi-trailer whose fifth wheel couples roll: the tractor on four
/// independent wheels, the trailer (its CG `e` to the left of the centre line) on one wheel on
/// the centre line, so that only the fifth wheel's plate can hold the trailer's roll.
const COUPLED_ROLL: &str = "model: coupled_roll
parameters:
  m_t: {value: 6000, unit: kg, source: test}
  I_t: {value: 20000, unit: kg*m^2, source: test}
  Ix_t: {value: 3000, unit: kg*m^2, source: test}
  m_s: {value: 18000, unit: kg, source: test}
  I_s: {value: 250000, unit: kg*m^2, source: test}
  Ix_s: {value: 15000, unit: kg*m^2, source: test}
  m_w: {value: 300, unit: kg, source: test}
  k: {value: 400, unit: kN/m, source: test}
  c: {value: 10, unit: kN*s/m, source: test}
  k_s: {value: 1500, unit: kN/m, source: test}
  k_t: {value: 2000, unit: kN/m, source: test}
  a: {value: 1.6, unit: m, source: test}
  t: {value: 2, unit: m, source: test}
  p: {value: 1.2, unit: m, source: test}
  s: {value: 5, unit: m, source: test}
  h: {value: 1.1, unit: m, source: test}
  e: {value: 0.25, unit: m, source: test}
bodies:
  tractor: {mass: m_t, pitch_inertia: I_t, roll_inertia: Ix_t, motions: [bounce, pitch, roll]}
  trailer: {mass: m_s, pitch_inertia: I_s, roll_inertia: Ix_s, cg: {x: -s, y: e, z: h}, motions: [bounce, pitch, roll]}
joints:
  fifth_wheel: {type: pin, bodies: [tractor, trailer], at: {x: -p, z: h}, roll: coupled}
axles:
  fl: {body: tractor, x: a, y: t/2, mass: m_w, suspension: {stiffness: k, damping: c}, tire: {stiffness: k_t}}
  fr: {body: tractor, x: a, y: -t/2, mass: m_w, suspension: {stiffness: k, damping: c}, tire: {stiffness: k_t}}
  rl: {body: tractor, x: -a, y: t/2, mass: m_w, suspension: {stiffness: k, damping: c}, tire: {stiffness: k_t}}
  rr: {body: tractor, x: -a, y: -t/2, mass: m_w, suspension: {stiffness: k, damping: c}, tire: {stiffness: k_t}}
  tandem: {body: trailer, x: -(s + a), mass: m_w, suspension: {stiffness: k_s, damping: c}, tire: {stiffness: k_t}}
outputs:
  roll_moment: {kind: joint_force, joint: fifth_wheel, component: roll_moment}
  vertical: {kind: joint_force, joint: fifth_wheel, component: vertical}
";

/// `ridegen static --format json` of a model text (written to a temporary file).
fn static_json(name: &str, text: &str) -> serde_json::Value {
    let dir = std::env::temp_dir().join(format!("ridegen-joint-forces-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary folder");
    let file = dir.join(format!("{name}.yaml"));
    std::fs::write(&file, text).expect("writes the model");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(["static", file.to_str().expect("UTF-8 path"), "--format", "json"])
        .output()
        .expect("runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let _ = std::fs::remove_dir_all(&dir);
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// The roll moment of a roll-coupled fifth wheel, by hand: the trailer's weight `m_s g` acts
/// `e` left of the centre line, where the pin's vertical force and the trailer's one wheel
/// act, so the plate must hold `M = m_s g e` (positive: it pushes the trailer's left side up);
/// and in pitch about the pin `F_z = m_s g (x_w − x_g)/(x_w − x_p)` (the trailer's wheel at
/// `x_w`). `ridegen static` reports both (text and JSON); a joint that does not couple roll
/// reports `null`.
#[test]
fn static_roll_moment_holds_an_off_centre_trailer_load() {
    let m = load(COUPLED_ROLL, "coupled_roll.yaml").expect("loads");
    let p = m.default_parameters();
    let v = |name: &str| p.get(name).expect(name);
    let g = v("g");
    let moment = v("m_s") * g * v("e");
    let (xg, xp, xw) = (-v("s"), -v("p"), -(v("s") + v("a")));
    let vertical = v("m_s") * g * (xw - xg) / (xw - xp);
    let json = static_json("coupled_roll", COUPLED_ROLL);
    let joint = &json["joints"][0];
    assert_eq!(joint["name"], "fifth_wheel");
    let got = joint["roll_moment_nm"]
        .as_f64()
        .expect("a coupled joint has a roll moment");
    assert!(
        close(got, moment, moment, 1e-9),
        "roll moment {got} N·m vs m_s g e = {moment}"
    );
    let fz = joint["vertical_n"].as_f64().expect("a pin has a vertical force");
    assert!(
        close(fz, vertical, vertical, 1e-9),
        "vertical {fz} N vs {vertical}"
    );
    assert!(joint["fore_aft_n"].is_null(), "no fore-aft motion: {joint}");
    // The same through the library, and the text report's column.
    let d = derive(&m).expect("derives");
    let eq = InterpretedModel::new(&d, &p)
        .expect("evaluates")
        .static_equilibrium()
        .expect("static");
    let lib = eq.joints[0].roll_moment_nm.expect("coupled");
    assert!(close(lib, moment, moment, 1e-9), "{lib} vs {moment}");
    // The roll-moment output is the dynamic moment, in N·m.
    assert_eq!(d.outputs[0].unit, "N*m");
    // A free roll joint transmits none: null, and an output of it is refused.
    let free = COUPLED_ROLL
        .replace("roll: coupled}", "roll: free}")
        .replace(
            "  roll_moment: {kind: joint_force, joint: fifth_wheel, component: roll_moment}\n",
            "",
        )
        // Free roll about the pin: the trailer needs a roll support of its own.
        .replace(
            "  tandem: {body: trailer, x: -(s + a), mass: m_w, suspension: {stiffness: k_s, damping: c}, tire: {stiffness: k_t}}",
            "  tl: {body: trailer, x: -(s + a), y: t/2, mass: m_w, suspension: {stiffness: k_s, damping: c}, tire: {stiffness: k_t}}\n  \
             tr: {body: trailer, x: -(s + a), y: -t/2, mass: m_w, suspension: {stiffness: k_s, damping: c}, tire: {stiffness: k_t}}",
        );
    let json = static_json("free_roll", &free);
    assert!(
        json["joints"][0]["roll_moment_nm"].is_null(),
        "{}",
        json["joints"][0]
    );
    assert!(json["joints"][0]["vertical_n"].as_f64().is_some());
}

/// The bundled 3-D tractor semi-trailer with its trailer's CG moved `e_s` to the left: the
/// fifth wheel's static roll moment balances the trailer with its axles about the x axis,
/// `M = m_s g e_s + Σ m_a g y_a − F_z y_p − Σ P_c y_c` (the contact loads `P_c` at `y_c`, the
/// pin at `y_p`), and is shared with the trailer's axles (`M ≠ m_s g e_s`). Without the offset
/// the moment vanishes (the vehicle is symmetric).
#[test]
fn static_roll_moment_balances_the_3d_trailer_about_x() {
    let file = "tractor_semitrailer_3d.yaml";
    let original = model_text(file);
    let cg = "cg: {x: -(b_6 + b_5), z: a_1 + a_2}";
    assert!(original.contains(cg), "the trailer's CG line");
    let text = original.replacen(cg, "cg: {x: -(b_6 + b_5), y: e_s, z: a_1 + a_2}", 1).replacen(
        "\nparameters:\n",
        "\nparameters:\n  e_s: {value: 0.3, unit: m, source: test, description: lateral offset of the load}\n",
        1,
    );
    for (text, offset) in [(&text, true), (&original, false)] {
        let m = load(text, file).expect("loads");
        let d = derive(&m).expect("derives");
        let p = m.default_parameters();
        let eq = InterpretedModel::new(&d, &p)
            .expect("evaluates")
            .static_equilibrium()
            .expect("static");
        let g = p.get("g").expect("g");
        let ji = m
            .joints
            .iter()
            .position(|j| j.name == "fifth_wheel")
            .expect("fifth wheel");
        let joint = &m.joints[ji];
        let trailer = joint.bodies[1];
        let body = &m.bodies[trailer];
        let load = &eq.joints[ji];
        let fz = load.vertical_n.expect("vertical");
        let moment = load.roll_moment_nm.expect("the 3-D fifth wheel couples roll");
        let weight_moment = value(&body.mass, &p) * g * value(&body.cg_y, &p);
        let mut balance = weight_moment - fz * value(&joint.y, &p);
        let contacts = m.wheels();
        for (c, &(a, w)) in contacts.iter().enumerate() {
            let axle = &m.axles[a];
            if axle.body != trailer {
                continue;
            }
            if w == 0 {
                balance += value(&axle.mass, &p) * g * value(&axle.y, &p);
            }
            let y = axle.wheels[w].y.eval(&|s| p.lookup(s)).expect("evaluates");
            balance -= eq.contact_loads[c].1 * y;
        }
        let scale = value(&body.mass, &p) * g * 0.3;
        assert!(
            close(moment, balance, scale, 1e-9),
            "offset {offset}: roll moment {moment} vs balance {balance}"
        );
        if offset {
            assert!(
                moment > 0.05 * weight_moment && moment < 0.95 * weight_moment,
                "the plate and the trailer's axles share the moment: {moment} of {weight_moment}"
            );
        } else {
            assert!(moment.abs() <= 1e-9 * scale, "symmetric: {moment}");
        }
    }
}
