//! The Lagrangian derivation: [`Model`] → exact M, C, K, road-input and output matrices.
//!
//! # Method
//! 1. **Kinematics** (`kinematics`). Every physical displacement of the model — each body's
//!    bounce `z`, pitch `θ`, roll `φ` and fore-aft `x` as declared, each axle's bounce and a
//!    beam axle's roll — is a *full* coordinate. Small motions: a body point at station `x_p`,
//!    lateral `y_p`, height `z_p` moves vertically by `z + (x_p − x_g) θ + (y_p − y_g) φ` and
//!    fore-aft by `x − (z_p − z_g) θ`; a beam axle's point at `y` by `z_a + (y − y_a) φ_a`. An axle moves fore-aft with
//!    its parent body's CG (the paper's Eq. 6 lumps axle masses into m7, m8 the same way).
//! 2. **Constraints** (`constraints`). Joints (pin: both components of the joint point
//!    coincide; guide: fore-aft only) and the fore-aft treatment (momentum: `Σ m x = 0`;
//!    locked: lead body `x = 0`) are linear equations `A q_full = 0`. Exact Gauss–Jordan
//!    elimination solves them for the dependent coordinates, giving `q_full = J q`.
//! 3. **Energies.** With `v = q̇`, road displacements `r` and rates `ṙ` as symbols:
//!    `T = ½ Σ m (ẋ² + ż²) + ½ Σ (I_y θ̇² + I_x φ̇² + 2 I_xy φ̇ θ̇)`,
//!    `V = ½ Σ k Δ² + ½ Σ k_t (z_w − r)² + ½ Σ k_φ (φ_b − φ_a)²`,
//!    `D = ½ Σ c Δ̇² + ½ Σ c_t (ż_a − ṙ)²`.
//! 4. **Lagrange's equations** `d/dt ∂T/∂q̇ − ∂T/∂q + ∂D/∂q̇ + ∂V/∂q = 0` give, since T is a
//!    quadratic form in `q̇` with constant coefficients, `M_ij = ∂²T/∂q̇_i∂q̇_j`,
//!    `C_ij = ∂²D/∂q̇_i∂q̇_j`, `K_ij = ∂²V/∂q_i∂q_j`, `Kq_ij = −∂²V/∂q_i∂r_j`,
//!    `Cq_ij = −∂²D/∂q̇_i∂ṙ_j`, so that `M q̈ + C q̇ + K q = Kq r + Cq ṙ`. Under `fore_aft:
//!    momentum`, M is formed from the `free` formulation (the lead body's `x` kept, entries
//!    polynomial) as the Schur complement `M_qq − b bᵀ / M_xx` — zero momentum is
//!    `∂T/∂ẋ = 0` — which equals the Hessian over the eliminated rows exactly and costs far
//!    less on long articulated chains (see `momentum_mass`).
//! 5. **Gravity** enters only the static equilibrium: `K q_s = f_g`, `f_g = −∂V_g/∂q`,
//!    `V_g = g Σ m z`. (Geometric stiffness of gravity — the pendulum term `m g h θ²/2` — is
//!    neglected, as in the paper and in standard ride models.)
//!
//! Everything is exact (rational coefficients, parameter symbols); floating point enters only
//! in [`Derivation::evaluate`].

mod constraints;
mod energy;
pub(crate) mod kinematics;
mod numeric;
mod print;
mod reactions;
pub mod structure;

pub use energy::{EnergyTerm, QuadraticForm};
pub(crate) use numeric::numeric_checks;
pub use numeric::{
    CONDITIONING_HZ, Contribution, DEGENERATE_PIVOT, Degeneracy, EvalError, NumericModel, NumericNonlinear,
    short,
};

use crate::diagnostics::{Diagnostic, Diagnostics, Severity};
use crate::kinds::{self, DeriveCx};
use crate::spec::{CoordinateId, ForeAft, Located, Model, Motion};
use crate::symbolic::{Expr, Symbol};
use kinematics::{Kinematics, Lin};

/// A generalised coordinate of the derived model.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    /// `<body>.<motion>` or `<axle>.bounce`.
    pub name: String,
    /// Which displacement it is.
    pub id: CoordinateId,
    /// SI unit (`m` or `rad`).
    pub unit: &'static str,
    /// A fore-aft coordinate kept under `fore_aft: free`: no stiffness, a 0 Hz rigid-body mode.
    pub free: bool,
}

/// A road input: the vertical displacement of one tire's contact point.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadInput {
    /// Contact name (e.g. `q_1`).
    pub name: String,
    /// Axle index in the model.
    pub axle: usize,
    /// The contact's lateral position `y` (m, left positive), exact: 0 for every contact of a
    /// pitch-plane model; a two-track road puts `y > 0` on its left track, `y < 0` on its right.
    pub lateral: Expr,
    /// The contact's longitudinal station `x` (m, forward positive), exact in the parameters:
    /// its distance behind the front contact sets the wheelbase delay, and its derivative the
    /// delay's sensitivity to a geometry parameter.
    pub station: Expr,
}

/// A dense matrix of exact expressions, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct SymMatrix {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Entries, row-major.
    pub entries: Vec<Expr>,
}

impl SymMatrix {
    fn zeros(rows: usize, cols: usize) -> SymMatrix {
        SymMatrix {
            rows,
            cols,
            entries: vec![Expr::zero(); rows * cols],
        }
    }

    /// Entry (i, j).
    pub fn get(&self, i: usize, j: usize) -> &Expr {
        &self.entries[i * self.cols + j]
    }

    fn set(&mut self, i: usize, j: usize, e: Expr) {
        self.entries[i * self.cols + j] = e;
    }

    /// Whether `A = Aᵀ` exactly.
    pub fn is_symmetric(&self) -> bool {
        self.rows == self.cols && (0..self.rows).all(|i| (0..i).all(|j| self.get(i, j) == self.get(j, i)))
    }
}

/// An output as a linear combination `y = a·q + b·q̇ + c·q̈ + d·r + e·ṙ`.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputMap {
    /// Output name.
    pub name: String,
    /// What it measures.
    pub kind: crate::spec::OutputQuantity,
    /// SI unit.
    pub unit: &'static str,
    /// Coefficients of q (N).
    pub displacement: Vec<Expr>,
    /// Coefficients of q̇ (N).
    pub velocity: Vec<Expr>,
    /// Coefficients of q̈ (N).
    pub acceleration: Vec<Expr>,
    /// Coefficients of r (R).
    pub road: Vec<Expr>,
    /// Coefficients of ṙ (R).
    pub road_rate: Vec<Expr>,
}

impl OutputMap {
    /// Whether it reads nothing: every coefficient identically zero.
    pub fn is_zero(&self) -> bool {
        [
            &self.displacement,
            &self.velocity,
            &self.acceleration,
            &self.road,
            &self.road_rate,
        ]
        .iter()
        .all(|row| row.iter().all(Expr::is_zero))
    }

    /// An output of `kind` that reads nothing yet, over `n` coordinates and `r` road inputs.
    pub(crate) fn zero(name: &str, kind: crate::spec::OutputQuantity, n: usize, r: usize) -> OutputMap {
        OutputMap {
            name: name.to_string(),
            kind,
            unit: kind.unit(),
            displacement: vec![Expr::zero(); n],
            velocity: vec![Expr::zero(); n],
            acceleration: vec![Expr::zero(); n],
            road: vec![Expr::zero(); r],
            road_rate: vec![Expr::zero(); r],
        }
    }
}

/// The potential energy V over `(q, r)` and the dissipation D over `(q̇, ṙ)` being assembled:
/// variable `i < n` is a coordinate, `n + j` road input `j`.
pub(crate) struct EnergyTerms {
    /// V.
    pub potential: QuadraticForm,
    /// D.
    pub dissipation: QuadraticForm,
}

/// A tire's contact, for static loads.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Contact name.
    pub name: String,
    /// Tire stiffness.
    pub tire_stiffness: Expr,
    /// The vertical displacement of the tire's upper end (the axle, or a beam axle's wheel) as
    /// coefficients of q.
    pub axle_displacement: Vec<Expr>,
}

/// A dependent displacement eliminated by the constraints, as coefficients of q.
#[derive(Debug, Clone, PartialEq)]
pub struct Eliminated {
    /// Its name.
    pub name: String,
    /// `q_dep = Σ coefficient_i q_i`.
    pub coefficients: Vec<Expr>,
}

/// The derived equations of motion `M q̈ + C q̇ + K q = Kq r + Cq ṙ`, all exact.
#[derive(Debug, Clone)]
pub struct Derivation {
    /// The model it was derived from.
    pub model: Model,
    /// Generalised coordinates q, in order.
    pub coordinates: Vec<Coordinate>,
    /// Road inputs r, in axle order.
    pub inputs: Vec<RoadInput>,
    /// M (N×N).
    pub mass: SymMatrix,
    /// C (N×N).
    pub damping: SymMatrix,
    /// K (N×N).
    pub stiffness: SymMatrix,
    /// Kq (N×R).
    pub input_stiffness: SymMatrix,
    /// Cq (N×R).
    pub input_damping: SymMatrix,
    /// Outputs in declared order.
    pub outputs: Vec<OutputMap>,
    /// Generalised gravity force f_g (N), for `K q_s = f_g`.
    pub gravity_force: Vec<Expr>,
    /// Tire contacts, for static loads.
    pub contacts: Vec<Contact>,
    /// `g Σ m`.
    pub total_weight: Expr,
    /// Eliminated displacements.
    pub eliminated: Vec<Eliminated>,
    /// `q_full = J q`: rows are [`Derivation::full_coordinates`], columns are q.
    pub constraint_jacobian: SymMatrix,
    /// Names of the full coordinates (every physical displacement), rows of J.
    pub full_coordinates: Vec<String>,
    /// T over q̇ (variables: the coordinates).
    pub kinetic: QuadraticForm,
    /// V over (q, r) (variables: the coordinates, then the road inputs).
    pub potential: QuadraticForm,
    /// D over (q̇, ṙ).
    pub dissipation: QuadraticForm,
    /// Every joint's reaction, per component it constrains (see [`JointForce`]).
    pub joint_forces: Vec<JointForce>,
    /// The elements whose force leaves its linear law in the time domain (tires with
    /// `lift_off`, asymmetric or tabulated dampers, bump and rebound stops), as exact
    /// corrections to the linear model (see [`NonlinearElement`]).
    pub nonlinear: Vec<NonlinearElement>,
}

/// One element whose real force differs from the linear model's by a continuous
/// piecewise-linear correction `λ = φ(y)` of one value `y` it reads (the scheme is
/// `ridegen_runtime::nonlinear`'s, whose docs give each kind's `y`, `φ` and force row):
///
/// `y = gain_x R·q + gain_v R·q̇ + y₀ + k_in r_c + c_in ṙ_c`; the correction adds `F λ` to the
/// generalised forces. `y₀` is the static load of the tire's contact for a tire (from the
/// static equilibrium, so not an expression here), else 0.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearElement {
    /// The element's name (a tire's axle, a damper's or spring's name).
    pub name: String,
    /// What it is.
    pub kind: NonlinearKind,
    /// `R` over q.
    pub reading: Vec<Expr>,
    /// `F` over q.
    pub force: Vec<Expr>,
    /// `g_x`.
    pub gain_x: Expr,
    /// `g_v`.
    pub gain_v: Expr,
    /// The road input read (a tire's contact) with `k_in`, `c_in`.
    pub input: Option<(usize, Expr, Expr)>,
    /// `φ`'s breakpoints `(y, λ)`, increasing in `y` at any valid parameter set.
    pub points: Vec<[Expr; 2]>,
    /// `φ`'s slope below the first breakpoint.
    pub below: Expr,
    /// `φ`'s slope above the last breakpoint.
    pub above: Expr,
    /// The element is in its reported state (`kind.state()`) when `y` is above (`true`) or
    /// below (`false`) `threshold`.
    pub state_above: bool,
    /// See `state_above`.
    pub threshold: Expr,
    /// The file's position of what declared it.
    pub pos: crate::yaml::Pos,
    /// Its key path.
    pub path: String,
}

/// What a [`NonlinearElement`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NonlinearKind {
    /// A tire with `lift_off: true`, by contact (road input) index: its force never pulls.
    LiftOff(usize),
    /// A damper with bound/rebound coefficients or a table, by damper index.
    Damper(usize),
    /// A spring's bump stop, by spring index.
    BumpStop(usize),
    /// A spring's rebound stop, by spring index.
    ReboundStop(usize),
}

impl NonlinearKind {
    /// The name of its reported state ("axle_4 airborne").
    pub fn state(self) -> &'static str {
        match self {
            NonlinearKind::LiftOff(_) => "airborne",
            NonlinearKind::Damper(_) => "in rebound",
            NonlinearKind::BumpStop(_) => "on the bump stop",
            NonlinearKind::ReboundStop(_) => "on the rebound stop",
        }
    }
}

/// The force a joint exerts on its **second** body (the trailer at a fifth wheel), in one
/// component (vertical up, fore-aft forward positive), from the Lagrange multiplier of its
/// constraint row (`reactions`).
#[derive(Debug, Clone, PartialEq)]
pub struct JointForce {
    /// Index into the model's joints.
    pub joint: usize,
    /// The component.
    pub component: crate::kinds::JointComponent,
    /// The dynamic force about the static equilibrium, linear in q, q̇, q̈, r, ṙ (named
    /// `<joint>.<component>`).
    pub dynamic: OutputMap,
    /// The force in the unloaded geometry (q = 0) under gravity: the static force is
    /// `gravity + dynamic.displacement · q_s`.
    pub gravity: Expr,
    /// Per time-domain element ([`Derivation::nonlinear`], in order): the coefficient of its
    /// correction `λ_e` in the force, so that in a nonlinear run the force is
    /// `dynamic + Σ_e corrections[e] λ_e` (its force acts along the element's full-coordinate
    /// row, and so on the multiplier; zero for an element whose force does not reach the
    /// joint's eliminated coordinates).
    pub corrections: Vec<Expr>,
}

/// The three energies of a model over the columns of a [`DeriveCx`].
pub(crate) struct Energies {
    /// T over q̇.
    pub kinetic: QuadraticForm,
    /// V over (q, r).
    pub potential: QuadraticForm,
    /// D over (q̇, ṙ).
    pub dissipation: QuadraticForm,
}

/// Assembles T (bodies' and axles' masses and inertias; an axle moves fore-aft with its parent
/// body's CG), and V and D from every element kind, over the columns of `cx` and `nr` road
/// inputs.
pub(crate) fn energies(cx: &DeriveCx, nr: usize) -> Energies {
    let (model, kin, n) = (cx.model, cx.kin, cx.n);
    let mut kinetic = QuadraticForm::new(n);
    for (i, b) in model.bodies.iter().enumerate() {
        for motion in [Motion::Bounce, Motion::ForeAft] {
            if b.has(motion) {
                kinetic.add(
                    &b.mass.expr,
                    cx.direction(&kin.coordinate(CoordinateId::Body(i, motion))),
                );
            }
        }
        if let (true, Some(inertia)) = (b.has(Motion::Pitch), &b.pitch_inertia) {
            kinetic.add(
                &inertia.expr,
                cx.direction(&kin.coordinate(CoordinateId::Body(i, Motion::Pitch))),
            );
        }
        if let (true, Some(inertia)) = (b.has(Motion::Roll), &b.roll_inertia) {
            kinetic.add(
                &inertia.expr,
                cx.direction(&kin.coordinate(CoordinateId::Body(i, Motion::Roll))),
            );
        }
        // The product of inertia: `I_xy φ̇ θ̇ = ½ I_xy ((φ̇ + θ̇)² − φ̇² − θ̇²)`, three terms of
        // the structured form.
        if let (true, true, Some(ixy)) = (b.has(Motion::Roll), b.has(Motion::Pitch), &b.inertia_xy) {
            let roll = kin.coordinate(CoordinateId::Body(i, Motion::Roll));
            let pitch = kin.coordinate(CoordinateId::Body(i, Motion::Pitch));
            let both = Lin(roll.0.iter().zip(&pitch.0).map(|(a, b)| a + b).collect());
            kinetic.add(&ixy.expr, cx.direction(&both));
            kinetic.add(&ixy.expr.neg(), cx.direction(&roll));
            kinetic.add(&ixy.expr.neg(), cx.direction(&pitch));
        }
    }
    for (a, axle) in model.axles.iter().enumerate() {
        kinetic.add(
            &axle.mass.expr,
            cx.direction(&kin.coordinate(CoordinateId::Axle(a))),
        );
        if let Some(beam) = &axle.beam {
            kinetic.add(
                &beam.roll_inertia.expr,
                cx.direction(&kin.coordinate(CoordinateId::AxleRoll(a))),
            );
        }
        if model.bodies[axle.body].has(Motion::ForeAft) {
            kinetic.add(
                &axle.mass.expr,
                cx.direction(&kin.coordinate(CoordinateId::Body(axle.body, Motion::ForeAft))),
            );
        }
    }
    let mut terms = EnergyTerms {
        potential: QuadraticForm::new(n + nr),
        dissipation: QuadraticForm::new(n + nr),
    };
    kinds::add_energies(cx, &mut terms);
    Energies {
        kinetic,
        potential: terms.potential,
        dissipation: terms.dissipation,
    }
}

/// Symbol for a generalised displacement.
pub fn q_symbol(name: &str) -> Symbol {
    Symbol::new(&format!("q[{name}]"))
}
/// Symbol for a generalised velocity.
pub fn v_symbol(name: &str) -> Symbol {
    Symbol::new(&format!("v[{name}]"))
}
/// Symbol for a road displacement.
pub fn r_symbol(name: &str) -> Symbol {
    Symbol::new(&format!("r[{name}]"))
}
/// Symbol for a road rate.
pub fn rv_symbol(name: &str) -> Symbol {
    Symbol::new(&format!("rv[{name}]"))
}

/// The mass matrix under `fore_aft: momentum`, from the `free` formulation: with the lead
/// body's fore-aft coordinate `x` kept, every fore-aft velocity is `ẋ + (its part in q̇)` (the
/// pins tie each body's fore-aft motion to the lead's, with coefficient 1), so the total
/// fore-aft momentum is `∂T/∂ẋ = c ẋ + bᵀq̇` with `c = M_xx` (the total mass that moves fore
/// and aft) and `b = M_qx`. Zero momentum is `ẋ = −bᵀq̇ / c`, and substituting it in
/// `T = ½ [q̇ ẋ] M_free [q̇ ẋ]ᵀ` gives the Schur complement
///
/// `M = M_qq − b bᵀ / c`,
///
/// exactly `Jᵀ M_full J` of the momentum elimination (`tests/derivation.rs` holds them equal as
/// rational functions). Its cost grows with the free formulation's (polynomial entries), not
/// with the products of the eliminated coordinates' rational rows, whose common denominator
/// is `c`: the road-train chains derive in seconds instead of minutes (`benches/derive_scaling`).
///
/// `None` — the elimination's own Hessian is used — for another fore-aft treatment, or when
/// the free formulation does not have exactly one kept fore-aft coordinate with coefficient 1
/// in every body's fore-aft motion, or its coordinates are not the momentum formulation's
/// plus that one (bodies not all joined fore and aft).
fn momentum_mass(model: &Model, coordinates: &[Coordinate], nr: usize) -> Option<SymMatrix> {
    if model.fore_aft != ForeAft::Momentum {
        return None;
    }
    let mut free = model.clone();
    free.fore_aft = ForeAft::Free;
    // A model that declares its coordinates keeps the first body's fore-aft one too.
    if let Some(declared) = free.coordinates.as_mut() {
        let lead = model.bodies.iter().position(|b| b.has(Motion::ForeAft))?;
        declared.push(Located {
            value: CoordinateId::Body(lead, Motion::ForeAft),
            pos: model.fore_aft_pos,
            path: "fore_aft".into(),
        });
    }
    let fkin = Kinematics::new(&free);
    let solution = constraints::solve(&free, &fkin, &mut Vec::new())?;
    let kept: Vec<usize> = solution
        .independent
        .iter()
        .enumerate()
        .filter(|(_, id)| matches!(id, CoordinateId::Body(_, Motion::ForeAft)))
        .map(|(i, _)| i)
        .collect();
    let &[x] = kept.as_slice() else {
        return None;
    };
    let nf = solution.independent.len();
    // The momentum formulation's coordinates, in its order, as indices of the free one's.
    let names: Vec<String> = solution
        .independent
        .iter()
        .map(|&id| free.coordinate_name(id))
        .collect();
    let index: Vec<usize> = coordinates
        .iter()
        .map(|c| names.iter().position(|n| *n == c.name))
        .collect::<Option<_>>()?;
    if index.len() + 1 != nf || index.contains(&x) {
        return None;
    }
    // Every fore-aft motion moves with the kept coordinate one to one.
    for (i, b) in free.bodies.iter().enumerate() {
        if b.has(Motion::ForeAft) {
            let row = solution.reduce(&fkin.coordinate(CoordinateId::Body(i, Motion::ForeAft)));
            if !row[x].is_one() {
                return None;
            }
        }
    }
    let reduce = |l: &Lin| -> Vec<Expr> { solution.reduce(l) };
    let cx = DeriveCx {
        model: &free,
        kin: &fkin,
        reduce: &reduce,
        n: nf,
        joint_forces: &[],
    };
    let m = energies(&cx, nr).kinetic.hessian(0..nf, 0..nf, 1);
    let c = m.get(x, x);
    if c.is_zero() {
        return None;
    }
    let n = index.len();
    // b_u / c, once per coordinate.
    let scaled: Vec<Expr> = index
        .iter()
        .map(|&u| m.get(u, x).div(c).ok())
        .collect::<Option<_>>()?;
    let mut out = SymMatrix::zeros(n, n);
    for (a, &u) in index.iter().enumerate() {
        for (b, &v) in index.iter().enumerate().skip(a) {
            let e = m.get(u, v) - &(&scaled[a] * m.get(v, x));
            out.set(a, b, e.clone());
            if a != b {
                out.set(b, a, e);
            }
        }
    }
    Some(out)
}

/// Derives the equations of motion. Problems that only the derivation can see (constraints
/// that remove nothing, coordinates that are not independent, mechanisms) are located
/// diagnostics like the loader's.
pub fn derive(model: &Model) -> Result<Derivation, Diagnostics> {
    let mut diags = Vec::new();
    let kin = Kinematics::new(model);
    let Some(solution) = constraints::solve(model, &kin, &mut diags) else {
        return Err(finish(diags));
    };
    let n = solution.independent.len();
    let coordinates: Vec<Coordinate> = solution
        .independent
        .iter()
        .map(|&id| Coordinate {
            name: model.coordinate_name(id),
            id,
            unit: match id {
                CoordinateId::Body(_, m) => m.unit(),
                CoordinateId::Axle(_) => "m",
                CoordinateId::AxleRoll(_) => "rad",
            },
            free: matches!(id, CoordinateId::Body(_, Motion::ForeAft)) && model.fore_aft == ForeAft::Free,
        })
        .collect();
    let q: Vec<Symbol> = coordinates.iter().map(|c| q_symbol(&c.name)).collect();
    let inputs: Vec<RoadInput> = model
        .wheels()
        .into_iter()
        .map(|(i, w)| {
            let a = &model.axles[i];
            RoadInput {
                name: a.wheels[w].contact.clone(),
                axle: i,
                lateral: a.wheels[w].y.clone(),
                station: a.x.expr.clone(),
            }
        })
        .collect();

    // Reduce a full-coordinate linear form to coefficients of the independent coordinates.
    let reduce = |l: &Lin| -> Vec<Expr> { solution.reduce(l) };
    let as_expr = |coeffs: &[Expr], syms: &[Symbol]| -> Expr {
        coeffs
            .iter()
            .zip(syms)
            .filter(|(c, _)| !c.is_zero())
            .fold(Expr::zero(), |acc, (c, s)| acc + c * &Expr::symbol(s))
    };

    // Energies as structured quadratic forms (see `energy`): T over q̇, V over (q, r), D over
    // (q̇, ṙ); variable index i < n is a coordinate, n + j is road input j.
    let nr = inputs.len();
    let reduced = DeriveCx {
        model,
        kin: &kin,
        reduce: &reduce,
        n,
        joint_forces: &[],
    };
    let Energies {
        kinetic,
        potential,
        dissipation,
    } = energies(&reduced, nr);
    let contacts: Vec<Contact> = model
        .wheels()
        .into_iter()
        .map(|(a, w)| {
            let axle = &model.axles[a];
            Contact {
                name: axle.wheels[w].contact.clone(),
                tire_stiffness: axle.tire.stiffness.expr.clone(),
                axle_displacement: reduce(&kin.wheel_vertical(a, w)),
            }
        })
        .collect();

    // Lagrange's equations: the second derivatives of the energies (the mass matrix under
    // `fore_aft: momentum` by the free formulation's Schur complement, where it applies).
    let mass = momentum_mass(model, &coordinates, nr).unwrap_or_else(|| kinetic.hessian(0..n, 0..n, 1));
    let damping = dissipation.hessian(0..n, 0..n, 1);
    let stiffness = potential.hessian(0..n, 0..n, 1);
    let input_stiffness = potential.hessian(0..n, n..n + nr, -1);
    let input_damping = dissipation.hessian(0..n, n..n + nr, -1);

    // Gravity: f_g = −∂(g Σ m z)/∂q.
    let g = Expr::symbol(&Symbol::new("g"));
    let mut vg = Expr::zero();
    let mut total_mass = Expr::zero();
    for (i, b) in model.bodies.iter().enumerate() {
        total_mass += b.mass.expr.clone();
        if b.has(Motion::Bounce) {
            let z = as_expr(
                &reduce(&kin.coordinate(CoordinateId::Body(i, Motion::Bounce))),
                &q,
            );
            vg += &b.mass.expr * &z;
        }
    }
    for (a, axle) in model.axles.iter().enumerate() {
        total_mass += axle.mass.expr.clone();
        let z = as_expr(&reduce(&kin.coordinate(CoordinateId::Axle(a))), &q);
        vg += &axle.mass.expr * &z;
    }
    let vg = &g * &vg;
    let gravity_force: Vec<Expr> = q.iter().map(|s| vg.diff(s).neg()).collect();

    let full = model.all_coordinates();
    let jac = jacobian(model, &kin, &solution);
    let joint_forces = reactions::joint_forces(model, &kin, &solution, &jac, nr);
    let with_forces = DeriveCx {
        joint_forces: &joint_forces,
        ..reduced
    };
    let outputs: Vec<OutputMap> = model
        .outputs
        .iter()
        .map(|o| kinds::output_map(&with_forces, &o.name, &o.kind))
        .collect();
    // An output that reads nothing is zero by structure: every analysis would report 0 for it.
    for (o, map) in model.outputs.iter().zip(&outputs) {
        if map.is_zero() {
            diags.push(Diagnostic {
                severity: Severity::Error,
                file: model.file.clone(),
                pos: o.pos,
                path: format!("outputs.{}", o.name),
                message: format!(
                    "output '{}' is zero by structure: none of the model's coordinates or road inputs moves it ({})",
                    o.name,
                    o.kind.zero_reason()
                ),
                hint: Some(
                    "give the body the motion the output measures (e.g. pitch or fore_aft for a fore-aft acceleration), or remove the output".into(),
                ),
                notes: Vec::new(),
            });
        }
    }
    if diags.iter().any(|d| d.severity == Severity::Error) {
        return Err(finish(diags));
    }

    let nonlinear = kinds::nonlinear_elements(&reduced);

    let eliminated = solution
        .dependent
        .iter()
        .map(|&id| Eliminated {
            name: model.coordinate_name(id),
            coefficients: reduce(&kin.coordinate(id)),
        })
        .collect();

    let derivation = Derivation {
        model: model.clone(),
        coordinates,
        inputs,
        mass,
        damping,
        stiffness,
        input_stiffness,
        input_damping,
        outputs,
        gravity_force,
        contacts,
        total_weight: &g * &total_mass,
        eliminated,
        constraint_jacobian: jac,
        full_coordinates: full.iter().map(|&id| model.coordinate_name(id)).collect(),
        kinetic,
        potential,
        dissipation,
        joint_forces,
        nonlinear,
    };
    // `check` at the file's values: the one validation every interface runs at its values.
    diags.extend(derivation.validate(&model.default_parameters(), &crate::validate::file_values));
    if diags.iter().any(|d| d.severity == Severity::Error) {
        return Err(finish(diags));
    }
    Ok(derivation)
}

/// `J`: every full coordinate over the independent ones.
fn jacobian(model: &Model, kin: &Kinematics, solution: &constraints::Solution) -> SymMatrix {
    let full = model.all_coordinates();
    let mut jac = SymMatrix::zeros(full.len(), solution.independent.len());
    for (row, id) in full.iter().enumerate() {
        for (col, e) in solution.reduce(&kin.coordinate(*id)).into_iter().enumerate() {
            jac.set(row, col, e);
        }
    }
    jac
}

fn finish(items: Vec<Diagnostic>) -> Diagnostics {
    let mut d = Diagnostics { items };
    d.sort();
    d
}

#[cfg(test)]
pub(crate) mod momentum_tests {
    use super::*;
    use crate::bench_models::chain_yaml;
    use crate::spec::{load, load_file};

    /// Every model of the repository's `models/` and `tests/models/`, with its path.
    pub(crate) fn bundled_and_test_models() -> Vec<(String, Model)> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut models = Vec::new();
        for dir in ["models", "tests/models"] {
            for e in std::fs::read_dir(root.join(dir)).expect("the folder") {
                let p = e.expect("an entry").path();
                if p.extension().is_some_and(|x| x == "yaml") {
                    models.push((p.display().to_string(), load_file(&p).expect("loads")));
                }
            }
        }
        models
    }

    /// The Schur complement of the free formulation equals, as rational functions, the Hessian
    /// of the momentum elimination's own kinetic energy (`Jᵀ M_full J`, the former path) on
    /// every bundled and test model with fore-aft motion and on pinned chains of 2–5 bodies;
    /// it is the path taken for each of them (not the fallback).
    #[test]
    fn the_momentum_mass_matrix_equals_the_eliminations_hessian() {
        let mut models: Vec<(String, Model)> = bundled_and_test_models()
            .into_iter()
            .filter(|(_, m)| {
                m.fore_aft == ForeAft::Momentum && m.bodies.iter().any(|b| b.has(Motion::ForeAft))
            })
            .collect();
        assert!(models.len() >= 4, "bundled momentum models: {}", models.len());
        for k in 2..=5 {
            models.push((
                format!("chain {k}"),
                load(&chain_yaml(k, "momentum"), "chain.yaml").expect("loads"),
            ));
        }
        for (name, m) in &models {
            let d = derive(m).expect("derives");
            let n = d.coordinates.len();
            let nr = d.inputs.len();
            let schur = momentum_mass(m, &d.coordinates, nr)
                .unwrap_or_else(|| panic!("{name}: the fallback was taken"));
            let eliminated = d.kinetic.hessian(0..n, 0..n, 1);
            for i in 0..n {
                for j in 0..n {
                    assert!(
                        (schur.get(i, j) - eliminated.get(i, j)).is_zero(),
                        "{name}: M[{i},{j}] = {} by the Schur complement, {} by the elimination",
                        schur.get(i, j),
                        eliminated.get(i, j)
                    );
                    assert_eq!(d.mass.get(i, j), schur.get(i, j), "{name}: the derivation's M");
                }
            }
        }
        // Under `locked` (and `free`) there is no momentum to eliminate.
        let locked = load(&chain_yaml(3, "locked"), "chain.yaml").expect("loads");
        let d = derive(&locked).expect("derives");
        assert!(momentum_mass(&locked, &d.coordinates, d.inputs.len()).is_none());
    }
}
