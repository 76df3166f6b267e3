//! Small-motion kinematics of points in the full coordinates.

use crate::spec::{Anchor, CoordinateId, Field, Model, Motion, PointRef};
use crate::symbolic::Expr;

/// A linear form over the full coordinates: `Σ cᵢ q_full,i`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Lin(pub Vec<Expr>);

impl Lin {
    pub fn sub(&self, o: &Lin) -> Lin {
        Lin(self.0.iter().zip(&o.0).map(|(a, b)| a - b).collect())
    }
}

/// Positions of the full coordinates, and the displacement of any point as a [`Lin`].
pub(crate) struct Kinematics<'m> {
    model: &'m Model,
    full: Vec<CoordinateId>,
}

impl<'m> Kinematics<'m> {
    pub fn new(model: &'m Model) -> Kinematics<'m> {
        Kinematics {
            model,
            full: model.all_coordinates(),
        }
    }

    pub fn full(&self) -> &[CoordinateId] {
        &self.full
    }

    fn zero(&self) -> Lin {
        Lin(vec![Expr::zero(); self.full.len()])
    }

    fn add_term(&self, l: &mut Lin, id: CoordinateId, c: Expr) {
        if let Some(i) = self.full.iter().position(|f| *f == id) {
            l.0[i] = &l.0[i] + &c;
        }
    }

    /// The displacement `q_full[id]` itself. For a body motion the body does not have, zero.
    pub fn coordinate(&self, id: CoordinateId) -> Lin {
        let mut l = self.zero();
        self.add_term(&mut l, id, Expr::one());
        l
    }

    /// Vertical displacement of a body point at station `x`, lateral position `y`:
    /// `z + (x − x_g) θ + (y − y_g) φ`.
    pub fn body_vertical(&self, body: usize, x: &Expr, y: &Expr) -> Lin {
        let b = &self.model.bodies[body];
        let mut l = self.zero();
        if b.has(Motion::Bounce) {
            self.add_term(&mut l, CoordinateId::Body(body, Motion::Bounce), Expr::one());
        }
        if b.has(Motion::Pitch) {
            self.add_term(&mut l, CoordinateId::Body(body, Motion::Pitch), x - &b.cg_x.expr);
        }
        if b.has(Motion::Roll) {
            self.add_term(&mut l, CoordinateId::Body(body, Motion::Roll), y - &b.cg_y.expr);
        }
        l
    }

    /// Vertical displacement of an axle's point at lateral position `y`: `z_a + (y − y_a) φ_a`
    /// (a single-wheel axle does not roll: `z_a`).
    pub fn axle_vertical(&self, axle: usize, y: &Expr) -> Lin {
        let a = &self.model.axles[axle];
        let mut l = self.coordinate(CoordinateId::Axle(axle));
        if a.rolls() {
            self.add_term(&mut l, CoordinateId::AxleRoll(axle), y - &a.y.expr);
        }
        l
    }

    /// Vertical displacement of wheel `w`'s contact on axle `a` (its tire's upper end).
    pub fn wheel_vertical(&self, a: usize, w: usize) -> Lin {
        self.axle_vertical(a, &self.model.axles[a].wheels[w].y)
    }

    /// Fore-aft displacement of a body point at height `z`: `x − (z − z_g) θ`.
    pub fn body_fore_aft(&self, body: usize, z: &Expr) -> Lin {
        let b = &self.model.bodies[body];
        let mut l = self.zero();
        if b.has(Motion::ForeAft) {
            self.add_term(&mut l, CoordinateId::Body(body, Motion::ForeAft), Expr::one());
        }
        if b.has(Motion::Pitch) {
            self.add_term(
                &mut l,
                CoordinateId::Body(body, Motion::Pitch),
                (z - &b.cg_z.expr).neg(),
            );
        }
        l
    }

    /// Vertical displacement of a spring or damper end.
    pub fn anchor(&self, a: &Anchor) -> Lin {
        match a {
            Anchor::Body { body, x, y } => self.body_vertical(*body, &x.expr, &y.expr),
            Anchor::Axle(i) => self.coordinate(CoordinateId::Axle(*i)),
            Anchor::AxlePoint { axle, y } => self.axle_vertical(*axle, &y.expr),
            Anchor::Ground => self.zero(),
        }
    }

    /// A point's body and its `(x, y, z)`.
    fn point(&self, p: &PointRef) -> (usize, [&'m Field; 3]) {
        match p {
            PointRef::Named(i) => {
                let pt = &self.model.points[*i];
                (pt.body, [&pt.x, &pt.y, &pt.z])
            }
            PointRef::BodyCg(b) => {
                let body = &self.model.bodies[*b];
                (*b, [&body.cg_x, &body.cg_y, &body.cg_z])
            }
        }
    }

    /// Vertical displacement of an output point.
    pub fn point_vertical(&self, p: &PointRef) -> Lin {
        let (b, [x, y, _]) = self.point(p);
        self.body_vertical(b, &x.expr, &y.expr)
    }

    /// Fore-aft displacement of an output point.
    pub fn point_fore_aft(&self, p: &PointRef) -> Lin {
        let (b, [_, _, z]) = self.point(p);
        self.body_fore_aft(b, &z.expr)
    }
}
