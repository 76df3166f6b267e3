//! Joints between two bodies at a point: a **pin** (a fifth wheel: both displacement
//! components of the joint point coincide) or a vertical **guide** (only the fore-aft
//! displacements coincide; vertical sliding is free). Where both bodies roll, the joint says
//! how (`roll: coupled`: the two roll angles are equal, a fifth wheel's plate carrying the roll
//! moment; `roll: free`: the second body rolls about the joint's longitudinal axis, as about a
//! kingpin).
//!
//! Each joint contributes rows to the constraint equations `A q_full = 0`
//! ([`crate::derive`] eliminates them exactly): `u_first(P) − u_second(P) = 0` for each
//! component `u` it constrains. Without fore-aft motion on both bodies a pin transmits only the
//! vertical component (the horizontal coincidence would wrongly tie the two pitch angles).

use super::{DeriveCx, OutputKind, OutputQuantity};
use crate::derive::OutputMap;
use crate::derive::kinematics::{Kinematics, Lin};
use crate::reader::join;
use crate::spec::CoordinateId;
use crate::spec::load::OutputFields;
use crate::spec::load::{Cx, Params, read_xyz, resolve_body};
use crate::spec::{Body, Field, Model, Motion};
use crate::yaml::{Node, Pos, Value};

/// Kind of joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Both displacement components of the joint point coincide (a fifth wheel).
    Pin,
    /// Only the fore-aft displacements coincide: vertical sliding is free (a cab or seat on a
    /// vertical guide, or longitudinal links).
    Guide,
}

/// How a joint between bodies that roll treats their roll.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointRoll {
    /// The two bodies' roll angles are equal (a roll-stiff fifth wheel).
    Coupled,
    /// The second body rolls freely about the joint's longitudinal axis (a kingpin).
    Free,
}

/// A component of a joint's displacement (and of the force or moment it transmits).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum JointComponent {
    /// Along `z`, up positive.
    Vertical,
    /// Along `x`, forward positive.
    ForeAft,
    /// The roll moment of a roll-coupled joint (`roll: coupled`): about `x`, positive raising
    /// the second body's left side (N·m).
    RollMoment,
}

impl JointComponent {
    /// The name in YAML and reports.
    pub fn name(self) -> &'static str {
        match self {
            JointComponent::Vertical => "vertical",
            JointComponent::ForeAft => "fore_aft",
            JointComponent::RollMoment => "roll_moment",
        }
    }

    /// The SI unit of what the joint transmits in this component.
    pub fn unit(self) -> &'static str {
        match self {
            JointComponent::Vertical | JointComponent::ForeAft => "N",
            JointComponent::RollMoment => "N*m",
        }
    }
}

/// A joint between two bodies at a point.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: JointKind,
    /// The two bodies (indices): the first is the parent.
    pub bodies: [usize; 2],
    /// Joint point, vehicle frame.
    pub x: Field,
    /// Joint point height, vehicle frame.
    pub z: Field,
    /// Joint point lateral position, vehicle frame (left positive).
    pub y: Field,
    /// How the joint treats roll (`None`: neither body rolls, or one only).
    pub roll: Option<JointRoll>,
    /// Where declared.
    pub pos: Pos,
}

impl Joint {
    /// Whether the joint transmits a roll moment (`roll: coupled` between bodies that roll).
    pub fn couples_roll(&self) -> bool {
        self.roll == Some(JointRoll::Coupled)
    }

    /// The translational components this joint constrains in `model`, in row order (a
    /// roll-coupled joint's roll moment besides: [`Joint::couples_roll`]).
    pub fn components(&self, model: &Model) -> Vec<JointComponent> {
        let [a, b] = self.bodies;
        let both_fore_aft = model.bodies[a].has(Motion::ForeAft) && model.bodies[b].has(Motion::ForeAft);
        let mut c = Vec::new();
        if self.kind == JointKind::Pin {
            c.push(JointComponent::Vertical);
        }
        if both_fore_aft {
            c.push(JointComponent::ForeAft);
        }
        c
    }
}

/// One constraint row of a joint: `u_first(P) − u_second(P)` over the full coordinates.
pub(crate) struct JointRow {
    /// Joint index.
    pub joint: usize,
    /// The component.
    pub component: JointComponent,
    /// The row.
    pub lin: Lin,
}

/// Every joint's constraint rows, in joint order.
pub(crate) fn constraint_rows(model: &Model, kin: &Kinematics) -> Vec<JointRow> {
    let mut rows = Vec::new();
    for (j, joint) in model.joints.iter().enumerate() {
        let [a, b] = joint.bodies;
        for component in joint.components(model) {
            let lin = match component {
                JointComponent::Vertical => kin
                    .body_vertical(a, &joint.x.expr, &joint.y.expr)
                    .sub(&kin.body_vertical(b, &joint.x.expr, &joint.y.expr)),
                JointComponent::ForeAft => kin
                    .body_fore_aft(a, &joint.z.expr)
                    .sub(&kin.body_fore_aft(b, &joint.z.expr)),
                // Not among `components`: the roll row is `roll_rows`'.
                JointComponent::RollMoment => continue,
            };
            rows.push(JointRow {
                joint: j,
                component,
                lin,
            });
        }
    }
    rows
}

/// Every roll-coupled joint's row `φ_first − φ_second` (the two roll angles are equal), in
/// joint order; its multiplier is the roll moment (after every joint's translational rows in
/// the constraint order, [`constraint_rows`]).
pub(crate) fn roll_rows(model: &Model, kin: &Kinematics) -> Vec<JointRow> {
    model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.couples_roll())
        .map(|(j, joint)| {
            let [a, b] = joint.bodies;
            let roll = |body| kin.coordinate(CoordinateId::Body(body, Motion::Roll));
            JointRow {
                joint: j,
                component: JointComponent::RollMoment,
                lin: roll(a).sub(&roll(b)),
            }
        })
        .collect()
}

/// The `joints:` section.
pub(crate) fn read_section(
    cx: &mut Cx,
    node: &Node,
    params: &Params,
    body_names: &[String],
    bodies: &[Body],
) -> Vec<Joint> {
    let mut out = Vec::new();
    for (key, value) in cx.named(node, "joints", "joint") {
        let path = join("joints", &key.name);
        let Some(f) = cx.mapping(
            value,
            &path,
            &["type", "bodies", "at", "roll", "description"],
            &["type", "bodies", "at"],
        ) else {
            continue;
        };
        let kind = f.get("type").and_then(|n| {
            cx.choose(
                n,
                &join(&path, "type"),
                "joint type",
                &[("pin", JointKind::Pin), ("guide", JointKind::Guide)],
            )
        });
        let pair = f.get("bodies").and_then(|n| {
            let bpath = join(&path, "bodies");
            let Value::Seq(items) = &n.value else {
                cx.error(
                    n.pos,
                    &bpath,
                    format!("expected a list of two bodies, found {}", n.value.kind_name()),
                    Some("e.g. bodies: [tractor, trailer]".into()),
                );
                return None;
            };
            if items.len() != 2 {
                cx.error(
                    n.pos,
                    &bpath,
                    format!("a joint connects exactly two bodies, found {}", items.len()),
                    None,
                );
                return None;
            }
            let a = resolve_body(cx, &items[0], &format!("{bpath}[0]"), body_names);
            let b = resolve_body(cx, &items[1], &format!("{bpath}[1]"), body_names);
            let (a, b) = (a?, b?);
            if a == b {
                cx.error(
                    n.pos,
                    &bpath,
                    format!("joint '{}' references body '{}' twice", key.name, body_names[a]),
                    Some("a joint connects two different bodies".into()),
                );
                return None;
            }
            Some([a, b])
        });
        let [x, y, z] = match f.get("at") {
            Some(n) => read_xyz(cx, n, &join(&path, "at"), params),
            None => [None, None, None],
        };
        let roll = f.get("roll").and_then(|n| {
            cx.choose(
                n,
                &join(&path, "roll"),
                "joint roll",
                &[("coupled", JointRoll::Coupled), ("free", JointRoll::Free)],
            )
        });
        if let (Some(kind), Some([a, b])) = (kind, pair) {
            let need_fore_aft = |body: &Body| !body.has(Motion::ForeAft);
            if kind == JointKind::Guide && (need_fore_aft(&bodies[a]) || need_fore_aft(&bodies[b])) {
                cx.error(
                    key.pos,
                    &path,
                    format!(
                        "guide joint '{}' couples fore-aft motion, but a body lacks the fore_aft motion",
                        key.name
                    ),
                    Some("add fore_aft to both bodies' motions".into()),
                );
            }
            if kind == JointKind::Pin && need_fore_aft(&bodies[a]) != need_fore_aft(&bodies[b]) {
                cx.error(
                    key.pos,
                    &path,
                    format!(
                        "pin joint '{}' connects a body with fore_aft motion to one without",
                        key.name
                    ),
                    Some("give both bodies fore_aft, or neither".into()),
                );
            }
            let both_roll = bodies[a].has(Motion::Roll) && bodies[b].has(Motion::Roll);
            match (f.get("roll"), both_roll) {
                (None, true) => cx.error(
                    key.pos,
                    &path,
                    format!(
                        "both bodies of joint '{}' roll: say how the joint treats roll",
                        key.name
                    ),
                    Some(
                        "`roll: coupled` (equal roll angles: a fifth wheel's plate carries the roll moment) \
                         or `roll: free` (the second body rolls about the joint, as about a kingpin)"
                            .into(),
                    ),
                ),
                (Some(n), false) => cx.error(
                    n.pos,
                    &join(&path, "roll"),
                    format!("joint '{}' does not join two bodies that roll", key.name),
                    Some("give both bodies the roll motion, or remove `roll`".into()),
                ),
                _ => {}
            }
            if let (Some(x), Some(y), Some(z)) = (x, y, z) {
                out.push(Joint {
                    name: key.name.clone(),
                    kind,
                    bodies: [a, b],
                    x,
                    z,
                    y,
                    roll: if both_roll { roll } else { None },
                    pos: key.pos,
                });
            }
        }
    }
    out
}

/// `articulation_angle`: `joint: NAME` (at least one of its bodies pitches);
/// `joint_force`: `joint: NAME, component: vertical | fore_aft | roll_moment` (a component the
/// joint constrains in this model; `roll_moment` of a roll-coupled joint).
pub(crate) fn read_output(q: OutputQuantity, fx: &mut OutputFields) -> Option<OutputKind> {
    match q {
        OutputQuantity::ArticulationAngle => {
            let j = fx.joint("joint")?;
            let [a, b] = fx.joint_data(j).bodies;
            if !fx.body_has(a, Motion::Pitch) && !fx.body_has(b, Motion::Pitch) {
                fx.error(
                    "joint",
                    "neither body of this joint pitches, so the articulation angle is zero",
                    "give one of the bodies the pitch motion",
                );
                return None;
            }
            Some(OutputKind::ArticulationAngle(j))
        }
        OutputQuantity::JointForce => {
            let j = fx.joint("joint");
            let c = fx.choose(
                "component",
                "joint force component",
                &[
                    ("vertical", JointComponent::Vertical),
                    ("fore_aft", JointComponent::ForeAft),
                    ("roll_moment", JointComponent::RollMoment),
                ],
            );
            let (j, c) = (j?, c?);
            let joint = fx.joint_data(j);
            let [a, b] = joint.bodies;
            let both_fore_aft = fx.body_has(a, Motion::ForeAft) && fx.body_has(b, Motion::ForeAft);
            let constrained = match c {
                JointComponent::Vertical => joint.kind == JointKind::Pin,
                JointComponent::ForeAft => both_fore_aft,
                JointComponent::RollMoment => joint.couples_roll(),
            };
            if !constrained {
                let (msg, hint) = match c {
                    JointComponent::Vertical => (
                        "a guide joint slides freely in the vertical, so it transmits no vertical force",
                        "use `component: fore_aft`, or make the joint a pin",
                    ),
                    JointComponent::ForeAft => (
                        "this joint's bodies have no fore_aft motion, so the model has no fore-aft force at it",
                        "give both bodies the fore_aft motion to model it",
                    ),
                    JointComponent::RollMoment => (
                        "this joint does not couple roll (`roll: coupled` between two bodies that roll), so it transmits no roll moment",
                        "give both bodies the roll motion and the joint `roll: coupled`, or use `component: vertical`",
                    ),
                };
                fx.error("component", msg, hint);
                return None;
            }
            Some(OutputKind::JointForce(j, c))
        }
        _ => None,
    }
}

/// The articulation row (q), or the joint's reaction ([`crate::derive::JointForce`]).
pub(crate) fn output_map(cx: &DeriveCx, kind: &OutputKind, map: &mut OutputMap) {
    match kind {
        OutputKind::ArticulationAngle(j) => {
            let [a, b] = cx.model.joints[*j].bodies;
            let pitch = |body| cx.kin.coordinate(CoordinateId::Body(body, Motion::Pitch));
            map.displacement = (cx.reduce)(&pitch(b).sub(&pitch(a)));
        }
        OutputKind::JointForce(j, c) => {
            if let Some(f) = cx
                .joint_forces
                .iter()
                .find(|f| f.joint == *j && f.component == *c)
            {
                let (name, kind) = (map.name.clone(), map.kind);
                *map = f.dynamic.clone();
                (map.name, map.kind, map.unit) = (name, kind, c.unit());
            }
        }
        _ => {}
    }
}
