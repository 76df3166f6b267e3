//! Generated model families for benchmarks and scaling tests (not vehicles anyone drives).
//!
//! A chain of `k` rigid bodies in a row, each with bounce, pitch and fore-aft motion, each on
//! two or three axles (each with its own suspension spring, damper and tire), consecutive
//! bodies joined by pin couplings; every body and axle has its own parameters. With
//! `fore_aft: momentum` or `locked` it has N = (a + 1) k + 1 generalised coordinates for `a`
//! axles per body:
//!
//! - [`chain_yaml`]: two axles per body, N = 3k + 1;
//! - [`road_train_yaml`]: a tractor pulling `t` trailers, three axles per unit, N = 4t + 5 —
//!   the family the issue "Fast at every size" timed (3 trailers: 17 DOF, 12: 53, 24: 101,
//!   48: 197) — with four outputs (the driver's seat and the last trailer's CG vertical
//!   accelerations, the tractor's front suspension travel and tire force).

use std::fmt::Write;

/// YAML of a chain of `k` bodies on two axles each (see the module documentation).
pub fn chain_yaml(k: usize, fore_aft: &str) -> String {
    chain(k, 2, fore_aft, &format!("chain_{fore_aft}_{k}"))
}

/// YAML of a tractor pulling `trailers` trailers, three axles per unit (see the module
/// documentation).
pub fn road_train_yaml(trailers: usize, fore_aft: &str) -> String {
    chain(
        trailers + 1,
        3,
        fore_aft,
        &format!("road_train_{fore_aft}_{trailers}"),
    )
}

fn chain(k: usize, axles: usize, fore_aft: &str, name: &str) -> String {
    let mut s = bodies(k, axles, fore_aft, name);
    if axles == 3 {
        // What a ride study of a road train reads: the driver's seat over the tractor's front
        // axle, the last trailer's CG, the tractor's front suspension and tire.
        let _ = writeln!(s, "points:");
        let _ = writeln!(s, "  driver_seat: {{body: body_1, x: b_f}}");
        let _ = writeln!(s, "  tail: {{body: body_{k}, x: -{}*L}}", k - 1);
        let _ = writeln!(s, "outputs:");
        let _ = writeln!(
            s,
            "  driver_seat_vertical: {{kind: vertical_acceleration, point: driver_seat}}"
        );
        let _ = writeln!(s, "  tail_vertical: {{kind: vertical_acceleration, point: tail}}");
        let _ = writeln!(
            s,
            "  front_suspension_travel: {{kind: suspension_deflection, spring: axle_1f}}"
        );
        let _ = writeln!(
            s,
            "  front_tire_force: {{kind: dynamic_tire_force, axle: axle_1f}}"
        );
    }
    s
}

fn bodies(k: usize, axles: usize, fore_aft: &str, name: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "model: {name}");
    let _ = writeln!(
        s,
        "description: generated road train of {k} pinned bodies on {axles} axles each (bench)"
    );
    let _ = writeln!(s, "fore_aft: {fore_aft}");
    let _ = writeln!(s, "parameters:");
    let p = |s: &mut String, name: &str, value: f64, unit: &str| {
        let _ = writeln!(
            s,
            "  {name}: {{value: {value}, unit: {unit}, assumed: true, note: \"bench\"}}"
        );
    };
    p(&mut s, "L", 8.0, "m");
    p(&mut s, "b_f", 2.5, "m");
    p(&mut s, "b_r", 2.5, "m");
    p(&mut s, "h_g", 1.0, "m");
    for i in 1..=k {
        // Loads vary along the train so that no two bodies are alike numerically either.
        let f = 1.0 + 0.05 * (i % 5) as f64;
        p(&mut s, &format!("m_{i}"), 10000.0 * f, "kg");
        p(&mut s, &format!("I_{i}"), 60000.0 * f, "kg*m^2");
        for end in ["f", "m", "r"].into_iter().filter(|e| axles == 3 || *e != "m") {
            p(&mut s, &format!("mu_{i}{end}"), 600.0, "kg");
            p(&mut s, &format!("k_{i}{end}"), 500.0 * f, "kN/m");
            p(&mut s, &format!("c_{i}{end}"), 20.0, "kN*s/m");
            p(&mut s, &format!("kt_{i}{end}"), 2000.0, "kN/m");
            p(&mut s, &format!("ct_{i}{end}"), 1000.0, "N*s/m");
        }
    }
    let _ = writeln!(s, "bodies:");
    for i in 1..=k {
        // CG of body i at x = −(i − 1) L, height h_g above the couplings.
        let _ = writeln!(
            s,
            "  body_{i}: {{mass: m_{i}, pitch_inertia: I_{i}, cg: {{x: -{}*L, z: h_g}}, motions: [bounce, pitch, fore_aft]}}",
            i - 1
        );
    }
    if k > 1 {
        let _ = writeln!(s, "joints:");
        for i in 1..k {
            // Halfway between the CGs of bodies i and i + 1, at coupling height.
            let _ = writeln!(
                s,
                "  coupling_{i}: {{type: pin, bodies: [body_{i}, body_{}], at: {{x: -{}*L, z: 0}}}}",
                i + 1,
                i as f64 - 0.5
            );
        }
    }
    let _ = writeln!(s, "axles:");
    for i in 1..=k {
        let mut ends = vec![
            ("f", format!("-{}*L + b_f", i - 1)),
            ("r", format!("-{}*L - b_r", i - 1)),
        ];
        if axles == 3 {
            // The middle axle under the body's CG.
            ends.insert(1, ("m", format!("-{}*L", i - 1)));
        }
        for (end, x) in ends {
            let _ = writeln!(
                s,
                "  axle_{i}{end}: {{body: body_{i}, x: {x}, mass: mu_{i}{end}, \
                 suspension: {{stiffness: k_{i}{end}, damping: c_{i}{end}}}, \
                 tire: {{stiffness: kt_{i}{end}, damping: ct_{i}{end}}}}}"
            );
        }
    }
    s
}
