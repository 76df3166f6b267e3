//! Springs and dampers: two-terminal elements with a vertical line of action between two
//! anchors (a body point, an axle, the ground), declared under `springs:` and `dampers:` or as
//! an axle's `suspension:` (then named after the axle, from the parent body at the axle's
//! station to the axle).
//!
//! Deflection `Δ = z_from − z_to` (extension positive): a spring adds `½ k Δ²` to V, a damper
//! `½ c Δ̇²` to D.

use super::{DeriveCx, OutputKind, OutputQuantity};
use crate::derive::kinematics::Lin;
use crate::derive::{EnergyTerms, OutputMap};
use crate::reader::join;
use crate::spec::Field;
use crate::spec::load::{Cx, OutputFields, Params, Refs, field, required_field, resolve_body};
use crate::suggest::did_you_mean;
use crate::units::Dimension;
use crate::yaml::{Key, Node, Value};

/// One end of a spring or damper.
#[derive(Debug, Clone, PartialEq)]
pub enum Anchor {
    /// A point on a body at station `x` (vehicle frame).
    Body {
        /// Body index.
        body: usize,
        /// Station.
        x: Field,
    },
    /// An axle's mass centre.
    Axle(usize),
    /// The ground (fixed).
    Ground,
}

/// A spring or damper with a vertical line of action.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Name.
    pub name: String,
    /// Upper end (deflection is `z_from − z_to`).
    pub from: Anchor,
    /// Lower end.
    pub to: Anchor,
    /// Stiffness (N/m) for springs, damping (N·s/m) for dampers.
    pub coefficient: Field,
    /// Where declared.
    pub pos: crate::yaml::Pos,
}

/// A spring or a damper, by index into [`crate::spec::Model::springs`] or
/// [`crate::spec::Model::dampers`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Link {
    /// A spring.
    Spring(usize),
    /// A damper.
    Damper(usize),
}

/// Which section an element list is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Section {
    Springs,
    Dampers,
}

impl Section {
    fn key(self) -> &'static str {
        match self {
            Section::Springs => "springs",
            Section::Dampers => "dampers",
        }
    }
    fn what(self) -> &'static str {
        match self {
            Section::Springs => "spring",
            Section::Dampers => "damper",
        }
    }
    fn coefficient(self) -> (&'static str, Dimension) {
        match self {
            Section::Springs => ("stiffness", Dimension::STIFFNESS),
            Section::Dampers => ("damping", Dimension::DAMPING),
        }
    }
}

/// An axle's `suspension: {stiffness?, damping?}`: a spring and a damper named after the axle,
/// from the parent body at the axle's station to the axle (`index`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn read_axle_suspension(
    cx: &mut Cx,
    node: &Node,
    key: &Key,
    path: &str,
    params: &Params,
    body: Option<usize>,
    x: Option<&Field>,
    index: usize,
    springs: &mut Vec<Element>,
    dampers: &mut Vec<Element>,
) {
    cx.poisoned_springs.insert(key.name.clone());
    let spath = join(path, "suspension");
    let (Some(sf), Some(body), Some(x)) = (cx.mapping(node, &spath, &["stiffness", "damping"], &[]), body, x)
    else {
        return;
    };
    for (section, out) in [
        (Section::Springs, &mut *springs),
        (Section::Dampers, &mut *dampers),
    ] {
        let (k, dim) = section.coefficient();
        if let Some(c) = sf
            .get(k)
            .and_then(|n| field(cx, n, &join(&spath, k), dim, params))
        {
            if section == Section::Springs {
                cx.poisoned_springs.remove(&key.name);
            }
            out.push(Element {
                name: key.name.clone(),
                from: Anchor::Body { body, x: x.clone() },
                to: Anchor::Axle(index),
                coefficient: c,
                pos: key.pos,
            });
        }
    }
}

/// The `springs:` or `dampers:` section, appended to `out` (which holds the axles' suspension
/// elements of the same section already).
pub(crate) fn read_section(
    cx: &mut Cx,
    node: &Node,
    section: Section,
    params: &Params,
    refs: &Refs,
    out: &mut Vec<Element>,
) {
    let (coefficient_key, dim) = section.coefficient();
    for (key, value) in cx.named(node, section.key(), section.what()) {
        let path = join(section.key(), &key.name);
        if section == Section::Springs {
            cx.poisoned_springs.insert(key.name.clone());
        }
        if let Some(existing) = out.iter().find(|e| e.name == key.name) {
            let line = existing.pos.line;
            cx.error(
                key.pos,
                &path,
                format!(
                    "'{}' is already defined (line {line}; axle suspensions are named after their axle)",
                    key.name
                ),
                None,
            );
            continue;
        }
        let Some(f) = cx.mapping(
            value,
            &path,
            &["from", "to", coefficient_key, "description"],
            &["from", "to", coefficient_key],
        ) else {
            continue;
        };
        let from = f
            .get("from")
            .and_then(|n| read_anchor(cx, n, &join(&path, "from"), params, refs));
        let to = f
            .get("to")
            .and_then(|n| read_anchor(cx, n, &join(&path, "to"), params, refs));
        let coefficient = required_field(cx, &f, coefficient_key, &path, dim, params);
        if let (Some(from), Some(to)) = (&from, &to)
            && (from == to || matches!((from, to), (Anchor::Ground, Anchor::Ground)))
        {
            cx.error(
                key.pos,
                &path,
                format!("'{}' connects a point to itself", key.name),
                None,
            );
            continue;
        }
        if let (Some(from), Some(to), Some(coefficient)) = (from, to, coefficient) {
            if section == Section::Springs {
                cx.poisoned_springs.remove(&key.name);
            }
            out.push(Element {
                name: key.name.clone(),
                from,
                to,
                coefficient,
                pos: key.pos,
            });
        }
    }
}

fn read_anchor(cx: &mut Cx, node: &Node, path: &str, params: &Params, refs: &Refs) -> Option<Anchor> {
    match &node.value {
        Value::Str(name) => {
            if name == "ground" {
                return Some(Anchor::Ground);
            }
            if let Some(a) = refs.axles.iter().position(|a| a == name) {
                return Some(Anchor::Axle(a));
            }
            if let Some(p) = refs.points.iter().find(|p| p.name == *name) {
                return Some(Anchor::Body {
                    body: p.body,
                    x: p.x.clone(),
                });
            }
            if cx.poisoned.contains(name) {
                return None;
            }
            if refs.bodies.contains(name) {
                cx.error(
                    node.pos,
                    path,
                    format!("'{name}' is a body: say where on it"),
                    Some(format!("write {{body: {name}, x: ...}} or name a point")),
                );
                return None;
            }
            let candidates: Vec<&str> = std::iter::once("ground")
                .chain(refs.axles.iter().map(String::as_str))
                .chain(refs.points.iter().map(|p| p.name.as_str()))
                .collect();
            let hint = did_you_mean(name, candidates.iter().copied()).map(|s| format!("did you mean '{s}'?"));
            cx.error(
                node.pos,
                path,
                format!("unknown anchor '{name}'"),
                hint.or(Some(
                    "an end is `ground`, an axle, a point, or {body: NAME, x: ...}".into(),
                )),
            );
            None
        }
        Value::Map(_) => {
            let f = cx.mapping(node, path, &["body", "x"], &["body", "x"])?;
            let body = f
                .get("body")
                .and_then(|n| resolve_body(cx, n, &join(path, "body"), refs.bodies));
            let x = required_field(cx, &f, "x", path, Dimension::LENGTH, params);
            Some(Anchor::Body { body: body?, x: x? })
        }
        other => {
            cx.error(
                node.pos,
                path,
                format!("expected an anchor, found {}", other.kind_name()),
                Some("`ground`, an axle name, a point name, or {body: NAME, x: ...}".into()),
            );
            None
        }
    }
}

/// The deflection `z_from − z_to` in the full coordinates.
pub(crate) fn deflection(cx: &DeriveCx, e: &Element) -> Lin {
    cx.kin.anchor(&e.from).sub(&cx.kin.anchor(&e.to))
}

/// `½ k Δ²` in V for every spring, `½ c Δ̇²` in D for every damper.
pub(crate) fn add_energies(cx: &DeriveCx, e: &mut EnergyTerms) {
    for s in &cx.model.springs {
        e.potential
            .add(&s.coefficient.expr, cx.direction(&deflection(cx, s)));
    }
    for d in &cx.model.dampers {
        e.dissipation
            .add(&d.coefficient.expr, cx.direction(&deflection(cx, d)));
    }
}

/// `suspension_deflection`: `spring: NAME`; `suspension_velocity`: `spring: NAME` or
/// `damper: NAME`.
pub(crate) fn read_output(q: OutputQuantity, fx: &mut OutputFields) -> Option<OutputKind> {
    match q {
        OutputQuantity::SuspensionDeflection => fx.spring("spring").map(OutputKind::SuspensionDeflection),
        OutputQuantity::SuspensionVelocity => match (fx.has("spring"), fx.has("damper")) {
            (true, true) => {
                fx.error(
                    "damper",
                    "give `spring` or `damper`, not both",
                    "keep the one you mean",
                );
                None
            }
            (false, true) => fx
                .damper("damper")
                .map(|d| OutputKind::SuspensionVelocity(Link::Damper(d))),
            _ => fx
                .spring("spring")
                .map(|s| OutputKind::SuspensionVelocity(Link::Spring(s))),
        },
        _ => None,
    }
}

/// The deflection (q) or deflection-rate (q̇) row.
pub(crate) fn output_map(cx: &DeriveCx, kind: &OutputKind, map: &mut OutputMap) {
    let m = cx.model;
    match kind {
        OutputKind::SuspensionDeflection(s) => {
            map.displacement = (cx.reduce)(&deflection(cx, &m.springs[*s]))
        }
        OutputKind::SuspensionVelocity(link) => {
            let e = match link {
                Link::Spring(s) => &m.springs[*s],
                Link::Damper(d) => &m.dampers[*d],
            };
            map.velocity = (cx.reduce)(&deflection(cx, e));
        }
        _ => {}
    }
}
