//! Bad models and the exact diagnostics a user gets for them.
//!
//! Each test breaks one thing in a small valid model and asserts the complete rendering of the
//! diagnostics (message, `--> file:line:column`, `= at:` key path, `= hint:`, and the count
//! line), so that a wrong column or a lost hint fails the test. Positions were counted by hand
//! from the YAML shown (columns are 1-based characters; a quoted expression's inner column
//! counts the opening quote).
//!
//! Tests marked `` state the behaviour a user should get and that the
//! loader does not give yet; run them with `cargo test --test bad_models -- --ignored`.

use ridegen_model_spec::derive::derive;
use ridegen_model_spec::spec::{LoadError, SetError, load, load_file};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// A valid quarter car. Line numbers (used by the expected diagnostics below):
///
/// ```text
///  1 model: demo
///  2 parameters:
///  3   m_b: ...
///  4   k_s: ...
///  5   k_t: ...
///  6   m_w: ...
///  7 bodies:
///  8   body: ...
///  9 axles:
/// 10   wheel: ...
/// ```
const QUARTER: &str = "model: demo
parameters:
  m_b: {value: 300, unit: kg, source: test}
  k_s: {value: 20, unit: kN/m, source: test}
  k_t: {value: 200, unit: kN/m, source: test}
  m_w: {value: 40, unit: kg, source: test}
bodies:
  body: {mass: m_b, motions: [bounce]}
axles:
  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}
";

/// A valid tractor (bounce, pitch, fore-aft) and trailer pinned at a fifth wheel, with the
/// coordinates declared on line 23.
///
/// ```text
/// 14 bodies:
/// 15   tractor: ...
/// 16   trailer: ...
/// 17 joints:
/// 18   fifth_wheel: ...
/// 19 axles:
/// 20   front: ...
/// 21   rear: ...
/// 22   tandem: ...
/// 23 coordinates: [...]
/// ```
const ARTIC: &str = "model: demo
parameters:
  m_t: {value: 3000, unit: kg, source: test}
  I_t: {value: 9000, unit: kg*m^2, source: test}
  m_s: {value: 20000, unit: kg, source: test}
  I_s: {value: 300000, unit: kg*m^2, source: test}
  m_a: {value: 500, unit: kg, source: test}
  k: {value: 1000, unit: kN/m, source: test}
  k_t: {value: 4000, unit: kN/m, source: test}
  b: {value: 1.5, unit: m, source: test}
  p: {value: 2, unit: m, source: test}
  s: {value: 6, unit: m, source: test}
  h: {value: 1, unit: m, source: test}
bodies:
  tractor: {mass: m_t, pitch_inertia: I_t, motions: [bounce, pitch, fore_aft]}
  trailer: {mass: m_s, pitch_inertia: I_s, cg: {x: -s, z: h}, motions: [bounce, pitch, fore_aft]}
joints:
  fifth_wheel: {type: pin, bodies: [tractor, trailer], at: {x: -p, z: h}}
axles:
  front: {body: tractor, x: b, mass: m_a, suspension: {stiffness: k}, tire: {stiffness: k_t}}
  rear: {body: tractor, x: -b, mass: m_a, suspension: {stiffness: k}, tire: {stiffness: k_t}}
  tandem: {body: trailer, x: \"-(s + b)\", mass: m_a, suspension: {stiffness: k}, tire: {stiffness: k_t}}
coordinates: [tractor.bounce, tractor.pitch, trailer.pitch, front.bounce, rear.bounce, tandem.bounce]
";

/// Replaces line `n` (1-based), which must currently read `old`, by `new` (which may be
/// several lines).
fn edit(base: &str, n: usize, old: &str, new: &str) -> String {
    let mut lines: Vec<&str> = base.lines().collect();
    assert_eq!(lines[n - 1], old, "line {n} of the base model");
    lines[n - 1] = new;
    lines.join("\n") + "\n"
}

/// The diagnostics of loading, or else of deriving; panics if the model is fine.
fn problems(yaml: &str) -> String {
    match load(yaml, "demo.yaml") {
        Err(LoadError::Invalid(d)) => d.to_string(),
        Err(e) => panic!("unexpected I/O error {e}"),
        Ok(model) => match derive(&model) {
            Err(d) => d.to_string(),
            Ok(_) => panic!("the model loads and derives, but it should not:\n{yaml}"),
        },
    }
}

#[track_caller]
fn assert_problems(yaml: &str, expected: &str) {
    let got = problems(yaml);
    assert!(
        got == expected,
        "diagnostics differ\n--- got:\n{got}\n--- expected:\n{expected}\n--- model:\n{yaml}"
    );
}

fn bundled(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name))
        .expect("bundled model")
}

/// 1-based (line, column) of the unique occurrence of `needle` in `text` (columns in
/// characters), for models whose line numbers may change as the bundled files are edited.
fn locate(text: &str, needle: &str) -> (usize, usize) {
    assert_eq!(text.matches(needle).count(), 1, "'{needle}' must occur once");
    let at = text.find(needle).unwrap();
    let line = text[..at].matches('\n').count() + 1;
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    (line, text[line_start..at].chars().count() + 1)
}

#[test]
fn the_base_models_are_valid() {
    for (name, yaml) in [("QUARTER", QUARTER), ("ARTIC", ARTIC)] {
        let model = load(yaml, "demo.yaml").unwrap_or_else(|e| panic!("{name}:\n{e}"));
        derive(&model).unwrap_or_else(|e| panic!("{name}:\n{e}"));
    }
}

// ---------------------------------------------------------------------------------------------
// YAML and schema
// ---------------------------------------------------------------------------------------------

const BAD_FLOW_MAPPING: &str = "  m_w: {value: 40, unit: kg, source: test";

#[test]
fn yaml_syntax_error_is_located() {
    // The flow mapping on line 6 is not closed; the parser notices at the ':' of `bodies:`.
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        BAD_FLOW_MAPPING,
    );
    let got = problems(&yaml);
    let lines: Vec<&str> = got.lines().collect();
    assert_eq!(lines.len(), 3, "{got}");
    assert!(lines[0].starts_with("error: invalid YAML: "), "{got}");
    assert!(
        lines[0].ends_with("while parsing a flow mapping, did not find expected ',' or '}'"),
        "{got}"
    );
    assert_eq!(lines[1], "  --> demo.yaml:7:7");
    assert_eq!(lines[2], "1 error in demo.yaml");
}

#[test]
fn yaml_syntax_error_message_does_not_repeat_the_location() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        BAD_FLOW_MAPPING,
    );
    assert_problems(
        &yaml,
        "error: invalid YAML: while parsing a flow mapping, did not find expected ',' or '}'
  --> demo.yaml:7:7
1 error in demo.yaml",
    );
}

#[test]
fn unknown_top_level_key_suggests_the_right_one() {
    let yaml = format!("{QUARTER}descripton: a quarter car\n");
    assert_problems(
        &yaml,
        "error: unknown key 'descripton'
  --> demo.yaml:11:1
   = at: descripton
   = hint: did you mean 'description'?
1 error in demo.yaml",
    );
}

#[test]
fn unknown_key_without_a_close_match_lists_the_allowed_keys() {
    let yaml = edit(
        QUARTER,
        8,
        "  body: {mass: m_b, motions: [bounce]}",
        "  body: {mass: m_b, motions: [bounce], colour: red}",
    );
    assert_problems(
        &yaml,
        "error: unknown key 'colour'
  --> demo.yaml:8:40
   = at: bodies.body.colour
   = hint: allowed keys: mass, pitch_inertia, roll_inertia, inertia_xy, cg, motions, description
1 error in demo.yaml",
    );
}

#[test]
fn duplicate_key_names_both_lines() {
    let yaml = edit(
        QUARTER,
        8,
        "  body: {mass: m_b, motions: [bounce]}",
        "  body:\n    mass: m_b\n    motions: [bounce]\n    mass: m_w",
    );
    assert_problems(
        &yaml,
        "error: duplicate key 'mass' (first given on line 9)
  --> demo.yaml:11:5
   = at: bodies.body.mass
   = hint: remove one of the two
1 error in demo.yaml",
    );
}

#[test]
fn duplicate_parameter() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: 40, unit: kg, source: test}\n  k_s: {value: 21, unit: kN/m, source: test}",
    );
    assert_problems(
        &yaml,
        "error: duplicate parameter 'k_s' (first declared on line 4)
  --> demo.yaml:7:3
   = at: parameters.k_s
   = hint: parameter names must be unique
1 error in demo.yaml",
    );
}

#[test]
fn missing_required_key() {
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: 0, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
    );
    assert_problems(
        &yaml,
        "error: missing required key 'mass'
  --> demo.yaml:10:10
   = at: axles.wheel
1 error in demo.yaml",
    );
}

#[test]
fn a_body_with_an_error_is_still_a_known_name() {
    let yaml = edit(
        QUARTER,
        8,
        "  body: {mass: m_b, motions: [bounce]}",
        "  body: {motions: [bounce]}",
    );
    assert_problems(
        &yaml,
        "error: missing required key 'mass'
  --> demo.yaml:8:9
   = at: bodies.body
1 error in demo.yaml",
    );
}

#[test]
fn list_where_a_mapping_is_expected() {
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: [k_t]}",
    );
    assert_problems(
        &yaml,
        "error: expected a mapping, found a list
  --> demo.yaml:10:76
   = at: axles.wheel.tire
   = hint: write e.g. `stiffness: ...` on the next lines
1 error in demo.yaml",
    );
}

#[test]
fn list_where_a_mapping_of_names_is_expected() {
    let yaml = format!("{QUARTER}points: [seat]\n");
    assert_problems(
        &yaml,
        "error: expected a mapping of point names, found a list
  --> demo.yaml:11:9
   = at: points
1 error in demo.yaml",
    );
}

#[test]
fn unknown_motion_suggests_the_right_one() {
    let yaml = edit(
        QUARTER,
        8,
        "  body: {mass: m_b, motions: [bounce]}",
        "  body: {mass: m_b, motions: [bonce]}",
    );
    assert_problems(
        &yaml,
        "error: unknown motion 'bonce'
  --> demo.yaml:8:31
   = at: bodies.body.motions[0]
   = hint: did you mean 'bounce'?
1 error in demo.yaml",
    );
}

#[test]
fn unknown_fore_aft_treatment() {
    let yaml = format!("{QUARTER}fore_aft: momentm\n");
    assert_problems(
        &yaml,
        "error: unknown fore-aft treatment 'momentm'
  --> demo.yaml:11:11
   = at: fore_aft
   = hint: did you mean 'momentum'?
1 error in demo.yaml",
    );
}

#[test]
fn pitching_body_without_inertia() {
    // `motions` defaults to [bounce, pitch].
    let yaml = edit(
        QUARTER,
        8,
        "  body: {mass: m_b, motions: [bounce]}",
        "  body: {mass: m_b}",
    );
    assert_problems(
        &yaml,
        "error: body 'body' pitches but has no `pitch_inertia`
  --> demo.yaml:8:9
   = at: bodies.body
1 error in demo.yaml",
    );
}

#[test]
fn bodies_axles_and_points_share_one_namespace() {
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  body: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
    );
    assert_problems(
        &yaml,
        "error: the name 'body' is already used by a body (line 8)
  --> demo.yaml:10:3
   = at: axles.body
   = hint: bodies, axles and points share one namespace; rename one
1 error in demo.yaml",
    );
}

#[test]
fn a_name_clash_is_reported_at_the_later_declaration() {
    let yaml = format!("{QUARTER}points:\n  wheel: {{body: body, x: 0}}\n");
    assert_problems(
        &yaml,
        "error: the name 'wheel' is already used by an axle (line 10)
  --> demo.yaml:12:3
   = at: points.wheel
   = hint: bodies, axles and points share one namespace; rename one
1 error in demo.yaml",
    );
}

// ---------------------------------------------------------------------------------------------
// References
// ---------------------------------------------------------------------------------------------

#[test]
fn unknown_body_in_an_axle_suggests_the_right_one() {
    // Without a `coordinates` list, so nothing else refers to the broken axle.
    let yaml = edit(
        ARTIC,
        22,
        "  tandem: {body: trailer, x: \"-(s + b)\", mass: m_a, suspension: {stiffness: k}, tire: {stiffness: k_t}}",
        "  tandem: {body: trailr, x: \"-(s + b)\", mass: m_a, suspension: {stiffness: k}, tire: {stiffness: k_t}}",
    );
    let yaml = edit(
        &yaml,
        23,
        "coordinates: [tractor.bounce, tractor.pitch, trailer.pitch, front.bounce, rear.bounce, tandem.bounce]",
        "",
    );
    assert_problems(
        &yaml,
        "error: unknown body 'trailr'
  --> demo.yaml:22:18
   = at: axles.tandem.body
   = hint: did you mean 'trailer'?
1 error in demo.yaml",
    );
}

#[test]
fn unknown_body_in_the_tractor_semitrailer_is_one_error() {
    let text = bundled("tractor_semitrailer.yaml");
    let start = text.find("  axle_4:\n").expect("axle_4");
    let at = start + text[start..].find("body: trailer").expect("axle_4's body");
    let yaml = format!(
        "{}body: trailr{}",
        &text[..at],
        &text[at + "body: trailer".len()..]
    );
    let (line, column) = locate(&yaml, "trailr");
    assert_problems(
        &yaml,
        &format!(
            "error: unknown body 'trailr'
  --> demo.yaml:{line}:{}
   = at: axles.axle_4.body
   = hint: did you mean 'trailer'?
1 error in demo.yaml",
            column
        ),
    );
}

const SEAT: &str = "points:\n  seat: {body: body, x: 0}\n";

#[test]
fn unknown_anchor_suggests_the_right_one() {
    let yaml = format!("{QUARTER}{SEAT}springs:\n  seat_mount: {{from: seat, to: wheal, stiffness: k_s}}\n");
    assert_problems(
        &yaml,
        "error: unknown anchor 'wheal'
  --> demo.yaml:14:32
   = at: springs.seat_mount.to
   = hint: did you mean 'wheel'?
1 error in demo.yaml",
    );
}

#[test]
fn a_body_as_an_anchor_needs_a_station() {
    let yaml = format!("{QUARTER}springs:\n  bump_stop: {{from: body, to: wheel, stiffness: k_s}}\n");
    assert_problems(
        &yaml,
        "error: 'body' is a body: say where on it
  --> demo.yaml:12:21
   = at: springs.bump_stop.from
   = hint: write {body: body, x: ...} or name a point
1 error in demo.yaml",
    );
}

#[test]
fn unknown_point_in_an_output_suggests_the_right_one() {
    let yaml = format!("{QUARTER}{SEAT}outputs:\n  seat_acc: {{kind: vertical_acceleration, point: sat}}\n");
    assert_problems(
        &yaml,
        "error: unknown point 'sat'
  --> demo.yaml:14:50
   = at: outputs.seat_acc.point
   = hint: did you mean 'seat'?
1 error in demo.yaml",
    );
}

#[test]
fn transposed_letters_get_a_suggestion() {
    let yaml = format!("{QUARTER}{SEAT}outputs:\n  seat_acc: {{kind: vertical_acceleration, point: saet}}\n");
    assert_problems(
        &yaml,
        "error: unknown point 'saet'
  --> demo.yaml:14:50
   = at: outputs.seat_acc.point
   = hint: did you mean 'seat'?
1 error in demo.yaml",
    );
}

#[test]
fn unknown_output_kind_lists_the_kinds() {
    let yaml = format!("{QUARTER}outputs:\n  jerk: {{kind: vertical_jerk, point: body}}\n");
    assert_problems(
        &yaml,
        "error: unknown output kind 'vertical_jerk'
  --> demo.yaml:12:16
   = at: outputs.jerk.kind
   = hint: one of: vertical_acceleration, fore_aft_acceleration, vertical_displacement, suspension_deflection, dynamic_tire_force, pitch_acceleration, relative_displacement, suspension_velocity, articulation_angle, joint_force, roll_acceleration
1 error in demo.yaml",
    );
}

#[test]
fn unknown_spring_in_an_output() {
    let yaml = format!("{QUARTER}outputs:\n  travel: {{kind: suspension_deflection, spring: wheels}}\n");
    assert_problems(
        &yaml,
        "error: unknown spring 'wheels'
  --> demo.yaml:12:49
   = at: outputs.travel.spring
   = hint: did you mean 'wheel'?
1 error in demo.yaml",
    );
}

#[test]
fn unknown_joint_type() {
    let yaml = edit(
        ARTIC,
        18,
        "  fifth_wheel: {type: pin, bodies: [tractor, trailer], at: {x: -p, z: h}}",
        "  fifth_wheel: {type: hinge, bodies: [tractor, trailer], at: {x: -p, z: h}}",
    );
    assert_problems(
        &yaml,
        "error: unknown joint type 'hinge'
  --> demo.yaml:18:23
   = at: joints.fifth_wheel.type
   = hint: one of: pin, guide
1 error in demo.yaml",
    );
}

// ---------------------------------------------------------------------------------------------
// Units, dimensions and expressions
// ---------------------------------------------------------------------------------------------

#[test]
fn unknown_unit_suggests_the_right_one() {
    // An extra (unused) parameter, so that the only problem is its unit.
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: 40, unit: kg, source: test}\n  k_b: {value: 90, unit: kn/m, source: test}",
    );
    assert_problems(
        &yaml,
        "error: unknown unit 'kn' in 'kn/m'
  --> demo.yaml:7:26
   = at: parameters.k_b.unit
   = hint: did you mean 'kN'?
1 error in demo.yaml",
    );
}

#[test]
fn a_parameter_with_a_bad_unit_is_reported_once() {
    let yaml = edit(
        QUARTER,
        4,
        "  k_s: {value: 20, unit: kN/m, source: test}",
        "  k_s: {value: 20, unit: kn/m, source: test}",
    );
    assert_problems(
        &yaml,
        "error: unknown unit 'kn' in 'kn/m'
  --> demo.yaml:4:26
   = at: parameters.k_s.unit
   = hint: did you mean 'kN'?
1 error in demo.yaml",
    );
}

#[test]
fn a_unit_with_the_value_is_refused_with_a_hint() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: 40, unit: kg, source: test}\n  m_x: {value: 40 kg, unit: kg, source: test}",
    );
    assert_problems(
        &yaml,
        "error: expected a finite number, found a string
  --> demo.yaml:7:16
   = at: parameters.m_x.value
   = hint: write the number alone and the unit under `unit:`
1 error in demo.yaml",
    );
}

#[test]
fn stiffness_field_given_a_mass() {
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: m_b}, tire: {stiffness: k_t}}",
    );
    assert_problems(
        &yaml,
        "error: expected a stiffness (kg*s^-2), but parameter 'm_b' is a mass (kg)
  --> demo.yaml:10:64
   = at: axles.wheel.suspension.stiffness
   = hint: check the unit of 'm_b' where it is declared (this field is in N/m)
   = note: 'm_b' is declared here in kg: a mass (kg)
     --> demo.yaml:3:3
1 error in demo.yaml",
    );
}

#[test]
fn adding_a_length_and_a_mass() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: 40, unit: kg, source: test}\n  b_1: {value: 1.2, unit: m, source: test}",
    );
    let yaml = edit(
        &yaml,
        11,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: \"b_1 + m_w\", mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
    );
    assert_problems(
        &yaml,
        "error: cannot add a length (m) and a mass (kg)
  --> demo.yaml:11:27
   = at: axles.wheel.x
1 error in demo.yaml",
    );
}

#[test]
fn bare_number_in_a_dimensioned_field() {
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: 0.5, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
    );
    assert_problems(
        &yaml,
        "error: a bare number (0.5) has no unit; this field needs a length (m)
  --> demo.yaml:10:26
   = at: axles.wheel.x
   = hint: declare a parameter with `value`, `unit` and `source`, and use its name here
1 error in demo.yaml",
    );
}

#[test]
fn expression_parse_error_points_inside_the_quoted_string() {
    // `"2*(k_s + )"` starts at column 64; the ')' the parser trips on is at 64 + 1 + 9 = 74.
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: \"2*(k_s + )\"}, tire: {stiffness: k_t}}",
    );
    assert_problems(
        &yaml,
        "error: cannot parse expression: expected an operand after '+', found ')'
  --> demo.yaml:10:74
   = at: axles.wheel.suspension.stiffness
1 error in demo.yaml",
    );
}

#[test]
fn expression_parse_error_in_a_block_mapping() {
    // A single-quoted expression on its own line: `'b_1 * * 2'` starts at column 8, the second
    // '*' is at 8 + 1 + 6 = 15.
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel:\n    body: body\n    x: 'm_w * * 2'\n    mass: m_w\n    tire: {stiffness: k_t}",
    );
    assert_problems(
        &yaml,
        "error: cannot parse expression: expected an operand after '*', found '*'
  --> demo.yaml:12:15
   = at: axles.wheel.x
1 error in demo.yaml",
    );
}

#[test]
fn unknown_parameter_suggests_the_right_one() {
    // `"2*k_S"` starts at column 64; `k_S` at 64 + 1 + 2 = 67.
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: \"2*k_S\"}, tire: {stiffness: k_t}}",
    );
    assert_problems(
        &yaml,
        "error: unknown parameter 'k_S'
  --> demo.yaml:10:67
   = at: axles.wheel.suspension.stiffness
   = hint: did you mean 'k_s'?
1 error in demo.yaml",
    );
}

#[test]
fn suggestion_for_an_unknown_symbol_is_deterministic() {
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_z}, tire: {stiffness: k_t}}",
    );
    // k_z is one edit from both k_s and k_t; k_s is declared first.
    let expected = "error: unknown parameter 'k_z'
  --> demo.yaml:10:64
   = at: axles.wheel.suspension.stiffness
   = hint: did you mean 'k_s'?
1 error in demo.yaml";
    for _ in 0..32 {
        assert_problems(&yaml, expected);
    }
}

#[test]
fn cycle_among_derived_parameters() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: 40, unit: kg, source: test}
  m_x: {expr: \"m_y + m_w\", unit: kg, description: unused}
  m_y: {expr: \"m_x - m_w\", unit: kg, description: unused}",
    );
    assert_problems(
        &yaml,
        "error: derived parameters form a cycle: m_x → m_y → m_x
  --> demo.yaml:7:15
   = at: parameters.m_x.expr
   = hint: one of them must be given a `value`
1 error in demo.yaml",
    );
}

#[test]
fn a_used_cycle_is_reported_once() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: 40, unit: kg, source: test}
  m_x: {expr: \"m_y + m_w\", unit: kg}
  m_y: {expr: \"m_x - m_w\", unit: kg}",
    );
    let yaml = edit(
        &yaml,
        10,
        "  body: {mass: m_b, motions: [bounce]}",
        "  body: {mass: m_x, motions: [bounce]}",
    );
    assert_problems(
        &yaml,
        "error: derived parameters form a cycle: m_x → m_y → m_x
  --> demo.yaml:7:15
   = at: parameters.m_x.expr
   = hint: one of them must be given a `value`
1 error in demo.yaml",
    );
}

// ---------------------------------------------------------------------------------------------
// Parameter provenance
// ---------------------------------------------------------------------------------------------

#[test]
fn parameter_without_source_or_assumption() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: 40, unit: kg}",
    );
    assert_problems(
        &yaml,
        "error: parameter 'm_w' has neither a source nor `assumed: true`
  --> demo.yaml:6:3
   = at: parameters.m_w
   = hint: say where the value comes from (`source: \"Table 3\"`) or mark it `assumed: true` with a `note` saying why
1 error in demo.yaml",
    );
}

#[test]
fn assumed_parameter_without_note() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: 40, unit: kg, assumed: true}",
    );
    assert_problems(
        &yaml,
        "error: assumed parameter 'm_w' needs a `note` saying why the value was chosen
  --> demo.yaml:6:3
   = at: parameters.m_w
1 error in demo.yaml",
    );
}

#[test]
fn gravity_must_be_an_acceleration() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: 40, unit: kg, source: test}\n  g: {value: 9.81, unit: m/s, source: test}",
    );
    assert_problems(
        &yaml,
        "error: 'g' is gravity and must be an acceleration, but it is a velocity (m*s^-1)
  --> demo.yaml:7:3
   = at: parameters.g
   = hint: use unit m/s^2
1 error in demo.yaml",
    );
}

// ---------------------------------------------------------------------------------------------
// Physical checks
// ---------------------------------------------------------------------------------------------

#[test]
fn non_positive_mass() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: -40, unit: kg, source: test}",
    );
    assert_problems(
        &yaml,
        "error: mass must be positive, but 'm_w' is -40
  --> demo.yaml:10:35
   = at: axles.wheel.mass
   = hint: no sign convention of the format (docs/model-format.md) makes a mass negative or zero; check the value of 'm_w' where it is declared
   = note: 'm_w' is declared here
     --> demo.yaml:6:3
1 error in demo.yaml",
    );
}

#[test]
fn non_positive_stiffness() {
    let yaml = edit(
        QUARTER,
        4,
        "  k_s: {value: 20, unit: kN/m, source: test}",
        "  k_s: {value: 0, unit: kN/m, source: test}",
    );
    assert_problems(
        &yaml,
        "error: stiffness must be positive, but 'k_s' is 0
  --> demo.yaml:10:64
   = at: axles.wheel.suspension.stiffness
   = hint: no sign convention of the format (docs/model-format.md) makes a stiffness negative or zero; check the value of 'k_s' where it is declared
   = note: 'k_s' is declared here
     --> demo.yaml:4:3
1 error in demo.yaml",
    );
}

#[test]
fn non_positive_damping() {
    let yaml = edit(
        QUARTER,
        6,
        "  m_w: {value: 40, unit: kg, source: test}",
        "  m_w: {value: 40, unit: kg, source: test}\n  c_s: {value: -1, unit: kN*s/m, source: test}",
    );
    let yaml = edit(
        &yaml,
        11,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s, damping: c_s}, tire: {stiffness: k_t}}",
    );
    assert_problems(
        &yaml,
        "error: damping must be positive, but 'c_s' is -1000
  --> demo.yaml:11:78
   = at: axles.wheel.suspension.damping
   = hint: no sign convention of the format (docs/model-format.md) makes a damping negative or zero; check the value of 'c_s' where it is declared
   = note: 'c_s' is declared here
     --> demo.yaml:7:3
1 error in demo.yaml",
    );
}

#[test]
fn joint_referencing_one_body_twice() {
    let yaml = edit(
        ARTIC,
        18,
        "  fifth_wheel: {type: pin, bodies: [tractor, trailer], at: {x: -p, z: h}}",
        "  fifth_wheel: {type: pin, bodies: [trailer, trailer], at: {x: -p, z: h}}",
    );
    assert_problems(
        &yaml,
        "error: joint 'fifth_wheel' references body 'trailer' twice
  --> demo.yaml:18:36
   = at: joints.fifth_wheel.bodies
   = hint: a joint connects two different bodies
1 error in demo.yaml",
    );
}

#[test]
fn guide_that_removes_nothing() {
    // The pin already makes the fore-aft motion of this point coincide on both bodies.
    let yaml = edit(
        ARTIC,
        18,
        "  fifth_wheel: {type: pin, bodies: [tractor, trailer], at: {x: -p, z: h}}",
        "  fifth_wheel: {type: pin, bodies: [tractor, trailer], at: {x: -p, z: h}}
  drawbar: {type: guide, bodies: [tractor, trailer], at: {x: -p, z: h}}",
    );
    assert_problems(
        &yaml,
        "error: the fore-aft component of joint 'drawbar' removes nothing: it follows from the other constraints or involves no motion
  --> demo.yaml:19:3
   = at: joints.drawbar
   = hint: remove the joint, or give the bodies the motions it constrains
1 error in demo.yaml",
    );
}

#[test]
fn duplicated_pin_removes_nothing() {
    let yaml = edit(
        ARTIC,
        18,
        "  fifth_wheel: {type: pin, bodies: [tractor, trailer], at: {x: -p, z: h}}",
        "  fifth_wheel: {type: pin, bodies: [tractor, trailer], at: {x: -p, z: h}}
  kingpin: {type: pin, bodies: [trailer, tractor], at: {x: -p, z: h}}",
    );
    assert_problems(
        &yaml,
        "error: the vertical component of joint 'kingpin' removes nothing: it follows from the other constraints or involves no motion
  --> demo.yaml:19:3
   = at: joints.kingpin
   = hint: remove the joint, or give the bodies the motions it constrains
error: the fore-aft component of joint 'kingpin' removes nothing: it follows from the other constraints or involves no motion
  --> demo.yaml:19:3
   = at: joints.kingpin
   = hint: remove the joint, or give the bodies the motions it constrains
2 errors in demo.yaml",
    );
}

const ARTIC_COORDINATES: &str =
    "coordinates: [tractor.bounce, tractor.pitch, trailer.pitch, front.bounce, rear.bounce, tandem.bounce]";

#[test]
fn declared_coordinates_tied_by_a_constraint() {
    let yaml = edit(
        ARTIC,
        23,
        ARTIC_COORDINATES,
        "coordinates: [tractor.bounce, tractor.pitch, trailer.bounce, trailer.pitch, front.bounce, rear.bounce, tandem.bounce]",
    );
    assert_problems(
        &yaml,
        "error: the vertical component of joint 'fifth_wheel' ties declared coordinates together (tractor.bounce, tractor.pitch, trailer.bounce, trailer.pitch), so they are not independent
  --> demo.yaml:18:3
   = at: joints.fifth_wheel
   = hint: remove one of tractor.bounce, tractor.pitch, trailer.bounce, trailer.pitch from `coordinates`
1 error in demo.yaml",
    );
}

#[test]
fn coordinate_neither_declared_nor_constrained() {
    let yaml = edit(
        ARTIC,
        23,
        ARTIC_COORDINATES,
        "coordinates: [tractor.bounce, tractor.pitch, trailer.pitch, rear.bounce, tandem.bounce]",
    );
    assert_problems(
        &yaml,
        "error: front.bounce is neither a declared coordinate nor fixed by a constraint
  --> demo.yaml:23:15
   = at: coordinates
   = hint: add front.bounce to `coordinates`
1 error in demo.yaml",
    );
}

#[test]
fn the_coordinate_left_out_is_the_one_reported() {
    let yaml = edit(
        ARTIC,
        23,
        ARTIC_COORDINATES,
        "coordinates: [tractor.pitch, trailer.pitch, front.bounce, rear.bounce, tandem.bounce]",
    );
    assert_problems(
        &yaml,
        "error: tractor.bounce is neither a declared coordinate nor fixed by a constraint
  --> demo.yaml:23:15
   = at: coordinates
   = hint: add tractor.bounce to `coordinates`
1 error in demo.yaml",
    );
}

#[test]
fn unknown_coordinate_suggests_the_right_one() {
    let yaml = edit(
        ARTIC,
        23,
        ARTIC_COORDINATES,
        "coordinates: [tractor.bounce, tractor.pitch, trailer.pich, front.bounce, rear.bounce, tandem.bounce]",
    );
    assert_problems(
        &yaml,
        "error: unknown coordinate 'trailer.pich'
  --> demo.yaml:23:46
   = at: coordinates[2]
   = hint: did you mean 'trailer.pitch'?
1 error in demo.yaml",
    );
}

#[test]
fn coordinate_listed_twice() {
    let yaml = edit(
        ARTIC,
        23,
        ARTIC_COORDINATES,
        "coordinates: [tractor.bounce, tractor.pitch, trailer.pitch, front.bounce, rear.bounce, tandem.bounce, front.bounce]",
    );
    assert_problems(
        &yaml,
        "error: coordinate 'front.bounce' listed twice
  --> demo.yaml:23:103
   = at: coordinates[6]
1 error in demo.yaml",
    );
}

#[test]
fn mechanism_has_no_stiffness_to_ground() {
    // One spring at x = a holds the bounce; the beam can still pitch about the spring.
    let yaml = "model: demo
parameters:
  m: {value: 100, unit: kg, source: test}
  I: {value: 50, unit: kg*m^2, source: test}
  k: {value: 10, unit: kN/m, source: test}
  a: {value: 0.5, unit: m, source: test}
bodies:
  beam: {mass: m, pitch_inertia: I, motions: [bounce, pitch]}
springs:
  mount: {from: {body: beam, x: a}, to: ground, stiffness: k}
";
    assert_problems(
        yaml,
        "error: coordinate 'beam.pitch' has no stiffness to ground: it can move without deforming any spring or tire (a mechanism)
  --> demo.yaml:8:3
   = at: bodies.beam
   = hint: connect it with a spring (or tire) to the ground through the structure, or remove the motion
1 error in demo.yaml",
    );
}

// ---------------------------------------------------------------------------------------------
// --set (ParameterSet::apply)
// ---------------------------------------------------------------------------------------------

#[test]
fn set_unknown_parameter_suggests_the_right_one() {
    let model = load(&bundled("tractor_semitrailer.yaml"), "tractor_semitrailer.yaml").unwrap();
    let mut p = model.default_parameters();
    let e = p.apply("ms=17790").unwrap_err();
    assert_eq!(
        e,
        SetError::Unknown {
            name: "ms".into(),
            suggestion: Some("m_s".into())
        }
    );
    assert_eq!(e.to_string(), "unknown parameter 'ms' — did you mean 'm_s'?");
    let e = p.apply("wheelbase=4").unwrap_err();
    assert_eq!(e.to_string(), "unknown parameter 'wheelbase'");
    assert_eq!(
        p,
        model.default_parameters(),
        "a refused override changes nothing"
    );
}

#[test]
fn set_with_a_unit_of_the_wrong_dimension() {
    let model = load(&bundled("tractor_semitrailer.yaml"), "tractor_semitrailer.yaml").unwrap();
    let mut p = model.default_parameters();
    let e = p.apply("k_1=400 kg").unwrap_err();
    assert!(matches!(e, SetError::WrongDimension { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "unit 'kg' is a mass (kg) but parameter 'k_1' is a stiffness (kg*s^-2) (e.g. N/m)"
    );
    let e = p.apply("k_1=400 N/mn").unwrap_err();
    assert_eq!(e.to_string(), "parameter 'k_1': unknown unit 'mn' in 'N/mn'");
    let e = p.apply("k_1=fast").unwrap_err();
    assert_eq!(
        e.to_string(),
        "value 'fast' for parameter 'k_1' is not a finite number"
    );
    let e = p.apply("k_1").unwrap_err();
    assert_eq!(e.to_string(), "expected NAME=VALUE [UNIT], got 'k_1'");
    assert_eq!(
        p,
        model.default_parameters(),
        "a refused override changes nothing"
    );
    // And the accepted spellings convert to SI.
    p.apply("k_1=400N/mm").unwrap();
    assert_eq!(p.get("k_1"), Some(400_000.0));
    p.apply("m_s = 17.79 t").unwrap();
    assert!((p.get("m_s").unwrap() - 17_790.0).abs() < 1e-9);
}

#[test]
fn set_on_a_derived_parameter_says_it_is_derived() {
    let model = load(
        &bundled("tractor_suspended_cab.yaml"),
        "tractor_suspended_cab.yaml",
    )
    .unwrap();
    assert!(
        model.derived_parameters.iter().any(|(n, _)| n == "m_f"),
        "m_f is derived"
    );
    let e = model.default_parameters().apply("m_f=2000").unwrap_err();
    let message = e.to_string();
    assert!(
        message.contains("'m_f'") && message.contains("derived"),
        "{message}"
    );
    assert!(!message.contains("did you mean"), "{message}");
}

// ---------------------------------------------------------------------------------------------
// Everything at once
// ---------------------------------------------------------------------------------------------

#[test]
fn every_problem_in_a_file_is_reported_at_once() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_models/many_errors.yaml");
    let Err(LoadError::Invalid(d)) = load_file(&path) else {
        panic!("many_errors.yaml must be invalid");
    };
    assert_eq!(d.errors().count(), 6, "{d}");
    let file = path.display().to_string();
    let got = d.to_string();
    let expected = format!(
        "error: parameter 'c_s' has neither a source nor `assumed: true`
  --> {file}:9:3
   = at: parameters.c_s
   = hint: say where the value comes from (`source: \"Table 3\"`) or mark it `assumed: true` with a `note` saying why
error: assumed parameter 'c_t' needs a `note` saying why the value was chosen
  --> {file}:10:3
   = at: parameters.c_t
error: unknown motion 'bonce'
  --> {file}:12:31
   = at: bodies.body.motions[0]
   = hint: did you mean 'bounce'?
error: a bare number (0.1) has no unit; this field needs a length (m)
  --> {file}:15:8
   = at: axles.wheel.x
   = hint: declare a parameter with `value`, `unit` and `source`, and use its name here
error: unknown output kind 'vertical_jerk'
  --> {file}:21:16
   = at: outputs.jerk.kind
   = hint: one of: vertical_acceleration, fore_aft_acceleration, vertical_displacement, suspension_deflection, dynamic_tire_force, pitch_acceleration, relative_displacement, suspension_velocity, articulation_angle, joint_force, roll_acceleration
error: unknown key 'descripton'
  --> {file}:22:1
   = at: descripton
   = hint: did you mean 'description'?
6 errors in {file}"
    );
    assert!(got == expected, "--- got:\n{got}\n--- expected:\n{expected}");
}

// ---------------------------------------------------------------------------------------------
// Robustness: mutated models never panic
// ---------------------------------------------------------------------------------------------

/// Knuth's MMIX linear congruential generator; fixed seed, so the mutations are reproducible.
struct Lcg(u64);

impl Lcg {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 33) % n as u64) as usize
    }
}

fn mutate(text: &str, rng: &mut Lcg) -> (String, String) {
    match rng.below(3) {
        0 => {
            let lines: Vec<&str> = text.lines().collect();
            let i = rng.below(lines.len());
            let kept: Vec<&str> = lines
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, l)| *l)
                .collect();
            (format!("delete line {}", i + 1), kept.join("\n") + "\n")
        }
        1 => {
            let mut chars: Vec<char> = text.chars().collect();
            let (a, b) = (rng.below(chars.len()), rng.below(chars.len()));
            chars.swap(a, b);
            (
                format!("swap characters {a} and {b}"),
                chars.into_iter().collect(),
            )
        }
        _ => {
            let chars: Vec<char> = text.chars().collect();
            let n = rng.below(chars.len());
            (format!("truncate at character {n}"), chars[..n].iter().collect())
        }
    }
}

#[test]
fn mutated_models_never_panic() {
    let text = bundled("tractor_semitrailer.yaml");
    let mut rng = Lcg(0x0dd_ba11);
    let (mut invalid, mut not_derived, mut fine) = (0, 0, 0);
    for round in 0..200 {
        let (what, yaml) = mutate(&text, &mut rng);
        let loaded = catch_unwind(AssertUnwindSafe(|| load(&yaml, "fuzz.yaml")))
            .unwrap_or_else(|_| panic!("round {round} ({what}): load panicked"));
        match loaded {
            Err(LoadError::Invalid(d)) => {
                invalid += 1;
                assert!(d.has_errors(), "round {round} ({what}): Invalid without an error");
                for item in &d.items {
                    assert!(
                        item.pos.line >= 1 && item.pos.column >= 1,
                        "round {round} ({what}): unlocated diagnostic\n{item}"
                    );
                    assert!(!item.message.is_empty());
                }
            }
            Err(e) => panic!("round {round} ({what}): {e}"),
            Ok(model) => {
                let derived = catch_unwind(AssertUnwindSafe(|| derive(&model)))
                    .unwrap_or_else(|_| panic!("round {round} ({what}): derive panicked"));
                match derived {
                    Err(d) => {
                        not_derived += 1;
                        assert!(d.has_errors(), "round {round} ({what})");
                    }
                    Ok(_) => fine += 1,
                }
            }
        }
    }
    // The mutations must exercise both outcomes, or the test proves little.
    assert!(invalid >= 50, "only {invalid} of 200 mutations were invalid");
    assert!(fine >= 20, "only {fine} of 200 mutations still derived");
    eprintln!("mutations: {invalid} invalid, {not_derived} not derivable, {fine} fine");
}

// ---------------------------------------------------------------------------------------------
// Output kinds of the rotational, relative and joint-force family
// ---------------------------------------------------------------------------------------------

/// One output (line 25) appended to ARTIC under `outputs:` (line 24).
fn artic_with_output(line: &str) -> String {
    format!("{ARTIC}outputs:\n  {line}\n")
}

#[test]
fn joint_force_outputs_are_checked_where_written() {
    assert_problems(
        &artic_with_output("f: {kind: joint_force, joint: fifth_whel, component: vertical}"),
        "error: unknown joint 'fifth_whel'
  --> demo.yaml:25:33
   = at: outputs.f.joint
   = hint: did you mean 'fifth_wheel'?
1 error in demo.yaml",
    );
    assert_problems(
        &artic_with_output("f: {kind: joint_force, joint: fifth_wheel, component: lateral}"),
        "error: unknown joint force component 'lateral'
  --> demo.yaml:25:57
   = at: outputs.f.component
   = hint: one of: vertical, fore_aft, roll_moment
1 error in demo.yaml",
    );
    assert_problems(
        &artic_with_output("f: {kind: joint_force, joint: fifth_wheel}"),
        "error: a joint_force output needs `component`
  --> demo.yaml:25:6
   = at: outputs.f
   = hint: `component`: vertical or fore_aft or roll_moment
1 error in demo.yaml",
    );
    // A pitch-plane joint couples no roll, so it has no roll moment.
    assert_problems(
        &artic_with_output("f: {kind: joint_force, joint: fifth_wheel, component: roll_moment}"),
        "error: this joint does not couple roll (`roll: coupled` between two bodies that roll), so it transmits no roll moment
  --> demo.yaml:25:57
   = at: outputs.f.component
   = hint: give both bodies the roll motion and the joint `roll: coupled`, or use `component: vertical`
1 error in demo.yaml",
    );
    // Without fore-aft motion the model has no fore-aft force at the pin.
    let no_fore_aft = ARTIC.replace(", fore_aft]", "]");
    assert_problems(
        &format!(
            "{no_fore_aft}outputs:\n  f: {{kind: joint_force, joint: fifth_wheel, component: fore_aft}}\n"
        ),
        "error: this joint's bodies have no fore_aft motion, so the model has no fore-aft force at it
  --> demo.yaml:25:57
   = at: outputs.f.component
   = hint: give both bodies the fore_aft motion to model it
1 error in demo.yaml",
    );
}

#[test]
fn guide_joints_transmit_no_vertical_force() {
    let yaml = bundled("tractor_suspended_cab.yaml");
    let yaml = yaml.replacen(
        "\noutputs:",
        "\noutputs:\n  cab_lift: {kind: joint_force, joint: cab_guide, component: vertical}",
        1,
    );
    let (line, column) = locate(&yaml, "vertical}");
    assert_problems(
        &yaml.replace("tractor_suspended_cab.yaml", "demo.yaml"),
        &format!(
            "error: a guide joint slides freely in the vertical, so it transmits no vertical force
  --> demo.yaml:{line}:{column}
   = at: outputs.cab_lift.component
   = hint: use `component: fore_aft`, or make the joint a pin
1 error in demo.yaml"
        ),
    );
}

#[test]
fn rotational_and_relative_outputs_are_checked_where_written() {
    assert_problems(
        &artic_with_output("a: {kind: articulation_angle, joint: fifth_wheel, point: tractor}"),
        "error: an articulation_angle output takes `joint`, not `point`
  --> demo.yaml:25:60
   = at: outputs.a.point
1 error in demo.yaml",
    );
    assert_problems(
        &artic_with_output("r: {kind: relative_displacement, from: tractor, to: tractor}"),
        "error: a relative displacement of a point to itself is zero
  --> demo.yaml:25:55
   = at: outputs.r.to
   = hint: name two different points
1 error in demo.yaml",
    );
    assert_problems(
        &artic_with_output("v: {kind: suspension_velocity, spring: front, damper: front}"),
        "error: give `spring` or `damper`, not both
  --> demo.yaml:25:57
   = at: outputs.v.damper
   = hint: keep the one you mean
1 error in demo.yaml",
    );
    assert_problems(
        &artic_with_output("p: {kind: pitch_acceleration, body: tractr}"),
        "error: unknown body 'tractr'
  --> demo.yaml:25:39
   = at: outputs.p.body
   = hint: did you mean 'tractor'?
1 error in demo.yaml",
    );
    assert_problems(
        &format!("{QUARTER}outputs:\n  p: {{kind: pitch_acceleration, body: body}}\n"),
        "error: this body does not pitch, so its pitch acceleration is zero
  --> demo.yaml:12:39
   = at: outputs.p.body
   = hint: add pitch to the body's motions, or name a body that pitches
1 error in demo.yaml",
    );
}

/// An output that is zero by structure — a fore-aft acceleration on a body that only bounces —
/// is refused where it is declared, as a roll or pitch acceleration of a body without that
/// motion is (it would be reported as 0 in every analysis). On a body that pitches, the same
/// output is not zero (`x − (z_p − z_g) θ`) and is accepted.
#[test]
fn an_output_zero_by_structure_is_refused_at_its_key() {
    let model = format!("{QUARTER}outputs:\n  seat_x: {{kind: fore_aft_acceleration, point: body}}\n");
    let m = load(&model, "demo.yaml").expect("the output reads");
    let e = derive(&m).expect_err("a fore-aft output on a bounce-only body");
    assert_eq!(
        e.to_string(),
        "error: output 'seat_x' is zero by structure: none of the model's coordinates or road inputs moves it (nothing moves the point fore and aft: its body neither pitches nor moves fore and aft)
  --> demo.yaml:12:3
   = at: outputs.seat_x
   = hint: give the body the motion the output measures (e.g. pitch or fore_aft for a fore-aft acceleration), or remove the output
1 error in demo.yaml"
    );
    let pitching = format!(
        "{ARTIC}outputs:\n  seat_x: {{kind: fore_aft_acceleration, point: tractor}}\n  cab_x: {{kind: fore_aft_acceleration, point: trailer}}\n"
    );
    let d = derive(&load(&pitching, "demo.yaml").expect("loads")).expect("derives");
    assert!(d.outputs.iter().all(|o| !o.is_zero()));
}

#[test]
fn vibration_totals_are_checked_where_written() {
    let outputs = "outputs:\n  seat_z: {kind: vertical_acceleration, point: tractor}\n  seat_x: {kind: fore_aft_acceleration, point: tractor}\n  pitch: {kind: pitch_acceleration, body: tractor}\n";
    // Lines 24–27 are the outputs; the totals start on line 28.
    let with = |totals: &str| format!("{ARTIC}{outputs}vibration_totals:\n  {totals}\n");
    assert_problems(
        &with("seat: {axes: {z: seat_zz}}"),
        "error: unknown output 'seat_zz'
  --> demo.yaml:29:20
   = at: vibration_totals.seat.axes.z
   = hint: did you mean 'seat_z'?
1 error in demo.yaml",
    );
    assert_problems(
        &with("seat: {axes: {z: seat_x}}"),
        "error: the z axis takes a vertical_acceleration output; 'seat_x' is a fore_aft_acceleration
  --> demo.yaml:29:20
   = at: vibration_totals.seat.axes.z
1 error in demo.yaml",
    );
    assert_problems(
        &with("seat: {factors: health, axes: {z: seat_z, ry: pitch}}"),
        "error: the health factors have no ry axis (ISO 2631-1 7.2.3: translational axes only)
  --> demo.yaml:29:49
   = at: vibration_totals.seat.axes.ry
   = hint: use `factors: comfort`, or leave the rotational axis out
1 error in demo.yaml",
    );
    assert_problems(
        &with("seat: {axes: {y: seat_x}}"),
        "error: no output kind measures the y axis of a pitch-plane model
  --> demo.yaml:29:20
   = at: vibration_totals.seat.axes.y
   = hint: use x (fore_aft_acceleration), z (vertical_acceleration) or ry (pitch_acceleration)
1 error in demo.yaml",
    );
    assert_problems(
        &with("seat: {factors: confort, axes: {z: seat_z}}"),
        "error: unknown factor set 'confort'
  --> demo.yaml:29:19
   = at: vibration_totals.seat.factors
   = hint: did you mean 'comfort'?
1 error in demo.yaml",
    );
}

/// ridegen reads YAML 1.2: `y` is a name (an axis, later a coordinate), not the boolean true,
/// and a YAML 1.1 boolean spelling gets a hint.
#[test]
fn yaml_1_1_boolean_spellings_are_text() {
    let yaml = edit(
        QUARTER,
        3,
        "  m_b: {value: 300, unit: kg, source: test}",
        "  m_b: {value: 300, unit: kg, assumed: yes, note: test}",
    );
    assert_problems(
        &yaml,
        "error: parameter 'm_b' has neither a source nor `assumed: true`
  --> demo.yaml:3:3
   = at: parameters.m_b
   = hint: say where the value comes from (`source: \"Table 3\"`) or mark it `assumed: true` with a `note` saying why
error: expected true or false, found a string
  --> demo.yaml:3:40
   = at: parameters.m_b.assumed
   = hint: 'yes' is text in YAML 1.2: write true or false
2 errors in demo.yaml",
    );
}

#[test]
fn lift_off_is_a_boolean() {
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t, lift_off: 1}}",
    );
    assert_problems(
        &yaml,
        "error: expected true or false, found a number
  --> demo.yaml:10:103
   = at: axles.wheel.tire.lift_off
1 error in demo.yaml",
    );
}

/// [`QUARTER`] with the parameters the nonlinear-element cases use (lines 7–13), its axle on
/// line 17 replaced by `axle`.
fn nonlinear_quarter(axle: &str) -> String {
    let m_w = "  m_w: {value: 40, unit: kg, source: test}";
    let with = edit(
        QUARTER,
        6,
        m_w,
        &format!(
            "{m_w}
  v_1: {{value: 0.2, unit: m/s, source: test}}
  v_2: {{value: 0.5, unit: m/s, source: test}}
  f_1: {{value: 100, unit: N, source: test}}
  f_2: {{value: 300, unit: N, source: test}}
  g_0: {{value: 0, unit: mm, source: test}}
  c_1: {{value: 500, unit: N*s/m, source: test}}
  c_2: {{value: -100, unit: N*s/m, source: test}}"
        ),
    );
    edit(
        &with,
        17,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        &format!(
            "  wheel: {{body: body, x: 0, mass: m_w, suspension: {{stiffness: k_s, {axle}}}, tire: {{stiffness: k_t}}}}"
        ),
    )
}

#[test]
fn asymmetric_dampers_and_stops_are_read_where_written() {
    assert_problems(
        &nonlinear_quarter("damping: {}"),
        "error: an asymmetric damper needs `bound` and `rebound`, or a `table`
  --> demo.yaml:17:78
   = at: axles.wheel.suspension.damping
   = hint: or write the linear coefficient as an expression: `damping: c_s`
1 error in demo.yaml",
    );
    assert_problems(
        &nonlinear_quarter("damping: {bound: k_s}"),
        "error: missing `rebound`
  --> demo.yaml:17:78
   = at: axles.wheel.suspension.damping
   = hint: an asymmetric damper gives both `bound` and `rebound`
error: expected a damping coefficient (kg*s^-1), but parameter 'k_s' is a stiffness (kg*s^-2)
  --> demo.yaml:17:86
   = at: axles.wheel.suspension.damping.bound
   = hint: check the unit of 'k_s' where it is declared (this field is in N*s/m)
   = note: 'k_s' is declared here in kN/m: a stiffness (kg*s^-2)
     --> demo.yaml:4:3
2 errors in demo.yaml",
    );
    assert_problems(
        &nonlinear_quarter("damping: {table: [[0, 0], [v_1]]}"),
        "error: a table row is [velocity, force], found 1 value
  --> demo.yaml:17:95
   = at: axles.wheel.suspension.damping.table[1]
1 error in demo.yaml",
    );
    assert_problems(
        &nonlinear_quarter("damping: {table: [[v_1, f_1], [0, 0]]}"),
        "error: a damper table passes through [0, 0] with rows in bound (below) and rebound (above) it
  --> demo.yaml:17:86
   = at: axles.wheel.suspension.damping.table
   = hint: write the row [0, 0] between the negative and the positive velocities
1 error in demo.yaml",
    );
    assert_problems(
        &nonlinear_quarter("bump_stop: {gap: g_0}"),
        "error: missing required key 'stiffness'
  --> demo.yaml:17:80
   = at: axles.wheel.suspension.bump_stop
1 error in demo.yaml",
    );
}

#[test]
fn nonlinear_laws_are_checked_at_the_values() {
    assert_problems(
        &nonlinear_quarter("damping: {table: [[v_1, f_1], [0, 0], [v_2, f_2]]}"),
        "error: the table's velocities do not increase: row 1 has 0 m/s after 0.2 m/s
  --> demo.yaml:17:100
   = at: axles.wheel.suspension.damping.table[1][0]
   = hint: order the rows by velocity, bound (negative) first
1 error in demo.yaml",
    );
    // A repeated velocity is the rows' error, not an overflow of the law's slope at one of
    // its parameters (issue 24 item 10).
    assert_problems(
        &nonlinear_quarter("damping: {table: [[-v_1, -f_1], [0, 0], [v_1, f_1], [v_1, f_2]]}"),
        "error: the table's velocities do not increase: row 3 has 0.2 m/s after 0.2 m/s
  --> demo.yaml:17:122
   = at: axles.wheel.suspension.damping.table[3][0]
   = hint: order the rows by velocity, bound (negative) first
1 error in demo.yaml",
    );
    // An end segment that falls away from the origin is continued past the table to a force
    // of the wrong sign (issue 24 item 9: `check` passed it and `simulate` diverged).
    assert_problems(
        &nonlinear_quarter("damping: {table: [[-v_1, -f_1], [0, 0], [v_1, f_2], [v_2, f_1]]}"),
        "error: the table's last segment, from [0.2, 300] to [0.5, 100], loses force away from the origin: continued beyond the table its force crosses zero at 0.65 m/s and the damper would feed energy in
  --> demo.yaml:17:127
   = at: axles.wheel.suspension.damping.table[3][1]
   = hint: end the table with a segment whose force keeps or gains magnitude away from the origin (the law continues along its end segments)
1 error in demo.yaml",
    );
    assert_problems(
        &nonlinear_quarter("damping: {table: [[-v_2, -f_1], [-v_1, -f_2], [0, 0], [v_1, f_1]]}"),
        "error: the table's first segment, from [-0.5, -100] to [-0.2, -300], loses force away from the origin: continued beyond the table its force crosses zero at -0.65 m/s and the damper would feed energy in
  --> demo.yaml:17:94
   = at: axles.wheel.suspension.damping.table[0][1]
   = hint: end the table with a segment whose force keeps or gains magnitude away from the origin (the law continues along its end segments)
1 error in demo.yaml",
    );
    assert_problems(
        &nonlinear_quarter("bump_stop: {gap: g_0, stiffness: k_s}"),
        "error: the stop's gap is 0 m; it is the travel from the static position to contact
  --> demo.yaml:17:86
   = at: axles.wheel.suspension.bump_stop.gap
   = hint: give a positive gap (a stop in contact at rest is part of the spring)
1 error in demo.yaml",
    );
    assert_problems(
        &nonlinear_quarter("damping: {bound: c_1, rebound: c_2}"),
        "error: 'c_2' is -100: a damper dissipates, its coefficient is not negative
  --> demo.yaml:17:100
   = at: axles.wheel.suspension.damping.rebound
   = hint: check the value and sign of the coefficient
1 error in demo.yaml",
    );
}

/// Every mistake of an anti-roll bar between independent wheels (`wheels: [A, B]`) once, in
/// one file: each reported in one run, at its key, with a hint.
#[test]
fn independent_wheel_bars_report_every_problem_at_once() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_models/independent_bar_errors.yaml");
    let Err(LoadError::Invalid(d)) = load_file(&path) else {
        panic!("independent_bar_errors.yaml must be invalid");
    };
    let file = path.display().to_string();
    let expected = format!(
        "error: give `axle` (a beam axle) or `wheels` (two independent wheels), not both
  --> {file}:26:41
   = at: anti_roll_bars.both.wheels
   = hint: keep the one the bar's links reach
error: anti-roll bar 'neither' reaches no axle
  --> {file}:27:12
   = at: anti_roll_bars.neither
   = hint: give `axle: NAME` (a beam axle) or `wheels: [LEFT, RIGHT]` (two independent wheels)
error: expected a list of two wheels, found a string
  --> {file}:28:35
   = at: anti_roll_bars.not_a_list.wheels
   = hint: e.g. wheels: [front_left, front_right]
error: an anti-roll bar joins exactly two wheels, found 3
  --> {file}:29:30
   = at: anti_roll_bars.three.wheels
   = hint: e.g. wheels: [front_left, front_right]
error: unknown axle 'fx'
  --> {file}:30:37
   = at: anti_roll_bars.unknown.wheels[1]
   = hint: did you mean 'fl'?
error: axle 'beam' is a beam axle, not an independent wheel
  --> {file}:31:40
   = at: anti_roll_bars.beam_wheel.wheels[1]
   = hint: a bar on a beam axle is written `axle: beam`
error: wheel 'pod_wheel' hangs from body 'pod', not from the bar's body 'car'
  --> {file}:32:40
   = at: anti_roll_bars.other_body.wheels[1]
   = hint: a bar joins two wheels of the body that holds its bearings
error: the bar names wheel 'fr' twice
  --> {file}:33:30
   = at: anti_roll_bars.twice.wheels
   = hint: name the left and the right wheel of one axle line
error: wheels 'rl' and 'rc' are at the same lateral position, so they have no relative roll
  --> {file}:34:34
   = at: anti_roll_bars.same_side.wheels
   = hint: a bar joins a left and a right wheel (`y:` of opposite sides)
error: wheels 'rl' and 'rr' are both at y = 0.75 m at the file's values, so they have no relative roll
  --> {file}:35:3
   = at: anti_roll_bars.same_value
   = hint: a bar joins a left and a right wheel (`y:` of opposite sides)
error: axle 'fl' is not a beam axle, so it has no roll for a bar to resist
  --> {file}:36:34
   = at: anti_roll_bars.single_axle.axle
   = hint: give the axle `track` and `roll_inertia`, or join two independent wheels with `wheels: [LEFT, RIGHT]`
11 errors in {file}"
    );
    let got = d.to_string();
    assert!(
        got == expected,
        "diagnostics differ\n--- got:\n{got}\n--- expected:\n{expected}"
    );
}

/// Every new key of the three-dimensional format (issue 13) broken once in one file: each
/// mistake is reported in one run, at its key, with a hint.
#[test]
fn full_vehicle_keys_report_every_problem_at_once() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_models/full_vehicle_errors.yaml");
    let Err(LoadError::Invalid(d)) = load_file(&path) else {
        panic!("full_vehicle_errors.yaml must be invalid");
    };
    let file = path.display().to_string();
    let expected = format!(
        "error: body 'tractor' rolls but has no `roll_inertia`
  --> {file}:15:12
   = at: bodies.tractor
   = hint: give its roll moment of inertia about the CG, e.g. `roll_inertia: I_x`
error: the product of inertia couples pitch and roll, but body 'trailer' does not both pitch and roll
  --> {file}:16:51
   = at: bodies.trailer.inertia_xy
   = hint: add pitch and roll to the body's motions, or remove `inertia_xy`
error: both bodies of joint 'fifth_wheel' roll: say how the joint treats roll
  --> {file}:19:3
   = at: joints.fifth_wheel
   = hint: `roll: coupled` (equal roll angles: a fifth wheel's plate carries the roll moment) or `roll: free` (the second body rolls about the joint, as about a kingpin)
error: unknown joint roll 'lock'
  --> {file}:20:69
   = at: joints.hitch.roll
   = hint: one of: coupled, free
error: a beam axle needs `roll_inertia` as well as `track`
  --> {file}:22:10
   = at: axles.front
   = hint: a solid beam axle has a track (its wheels at ± half of it) and a roll inertia; an independent wheel has neither (place it with `y`)
error: a beam axle has a contact at each wheel
  --> {file}:24:80
   = at: axles.middle.contact
   = hint: write `contact: {{left: NAME, right: NAME}}`, or leave it out for `<axle>_left`, `<axle>_right`
error: a single-wheel axle has one spring: `track` is for a beam axle's pair
  --> {file}:25:79
   = at: axles.single.suspension.track
   = hint: make the axle a beam axle (`track` and `roll_inertia` on the axle), or remove this
error: axle 'single' does not roll, so a point on it moves with its centre
  --> {file}:27:69
   = at: springs.extra.to.y
   = hint: name the axle alone (`single`), or make it a beam axle
error: axle 'single' is not a beam axle, so it has no roll for a bar to resist
  --> {file}:29:30
   = at: anti_roll_bars.bar.axle
   = hint: give the axle `track` and `roll_inertia`, or join two independent wheels with `wheels: [LEFT, RIGHT]`
error: anti-roll bar 'bar2' needs `link_spacing` with torsional_stiffness, arm
  --> {file}:30:9
   = at: anti_roll_bars.bar2
   = hint: the bar's roll stiffness is torsional_stiffness · (link_spacing / arm)²
error: this is a beam axle with a tire at each wheel: name the wheel
  --> {file}:32:48
   = at: outputs.rear_force.axle
   = hint: write `contact: rear_left` or `contact: rear_right` instead of `axle`
error: unknown contact 'rear_lft'
  --> {file}:33:52
   = at: outputs.bad_contact.contact
   = hint: did you mean 'rear_left'?
error: this body does not roll, so its roll acceleration is zero
  --> {file}:34:44
   = at: outputs.no_roll.body
   = hint: add roll to the body's motions (with `roll_inertia`), or name a body that rolls
13 errors in {file}"
    );
    let got = d.to_string();
    assert!(
        got == expected,
        "diagnostics differ\n--- got:\n{got}\n--- expected:\n{expected}"
    );
}

/// A product of inertia at or beyond `√(I_x I_y)` makes the inertia tensor (and M) indefinite.
#[test]
fn product_of_inertia_beyond_the_tensor_bound_is_refused() {
    let yaml = "model: demo
parameters:
  m: {value: 1000, unit: kg, source: test}
  Iy: {value: 400, unit: kg*m^2, source: test}
  Ix: {value: 100, unit: kg*m^2, source: test}
  Ixy: {value: -200, unit: kg*m^2, source: test}
  k: {value: 10, unit: kN/m, source: test}
  a: {value: 1, unit: m, source: test}
bodies:
  b: {mass: m, pitch_inertia: Iy, roll_inertia: Ix, inertia_xy: Ixy, motions: [bounce, pitch, roll]}
springs:
  s1: {from: {body: b, x: a, y: a}, to: ground, stiffness: k}
  s2: {from: {body: b, x: a, y: -a}, to: ground, stiffness: k}
  s3: {from: {body: b, x: -a, y: a}, to: ground, stiffness: k}
";
    assert_problems(
        yaml,
        "error: the product of inertia -200 kg*m^2 of body 'b' is at least √(I_x I_y) = 200 kg*m^2 in magnitude, so the inertia tensor is not positive definite; parameters involved: Ixy = -200 kg*m^2 (line 6), Iy = 400 kg*m^2 (line 4), Ix = 100 kg*m^2 (line 5)
  --> demo.yaml:10:65
   = at: bodies.b.inertia_xy
   = hint: check the value and its sign convention: I_xy = ∫ (x − x_g)(y − y_g) dm
1 error in demo.yaml",
    );
    // Just inside the bound it loads and derives.
    let ok = yaml.replace("value: -200", "value: -199");
    let model = load(&ok, "demo.yaml").expect("loads");
    derive(&model).expect("derives");
}

// ---------------------------------------------------------------------------------------------
// One mistake, one error, at the place to fix it
// ---------------------------------------------------------------------------------------------

#[test]
fn a_misspelled_suspension_is_one_error_not_a_missing_spring_too() {
    // The output refers to the spring the axle would declare; only the misspelling is reported.
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel: {body: body, x: 0, mass: m_w, suspenson: {stiffness: k_s}, tire: {stiffness: k_t}}
outputs:
  travel: {kind: suspension_deflection, spring: wheel}",
    );
    assert_problems(
        &yaml,
        "error: unknown key 'suspenson'
  --> demo.yaml:10:40
   = at: axles.wheel.suspenson
   = hint: did you mean 'suspension'?
1 error in demo.yaml",
    );
}

#[test]
fn a_rejected_output_is_not_reported_again_by_the_totals_that_use_it() {
    let yaml = format!(
        "{QUARTER}outputs:
  seat: {{kind: vertical_acceleraton, point: body}}
vibration_totals:
  driver:
    factors: comfort
    axes: {{z: seat}}
"
    );
    assert_problems(
        &yaml,
        "error: unknown output kind 'vertical_acceleraton'
  --> demo.yaml:12:16
   = at: outputs.seat.kind
   = hint: did you mean 'vertical_acceleration'?
1 error in demo.yaml",
    );
}

#[test]
fn an_over_indented_key_names_both_lines_that_may_be_misaligned() {
    let yaml = edit(
        QUARTER,
        8,
        "  body: {mass: m_b, motions: [bounce]}",
        "  body:
     mass: m_b
    motions: [bounce]",
    );
    assert_problems(
        &yaml,
        "error: invalid YAML: while parsing a block mapping, did not find expected key
  --> demo.yaml:10:5
   = hint: check the indentation of lines 9 and 10: line 10 starts after 4 space(s), between \
the levels before it (5 on line 9, 2 on line 8); YAML nests by indentation, so a key lines up \
with its siblings
1 error in demo.yaml",
    );
}

#[test]
fn a_key_indented_under_a_line_that_opens_nothing_is_named() {
    let yaml = edit(
        QUARTER,
        8,
        "  body: {mass: m_b, motions: [bounce]}",
        "  body:
    mass: m_b
      motions: [bounce]",
    );
    let got = problems(&yaml);
    assert!(
        got.contains(
            "   = hint: check the indentation of line 10: it is indented deeper than the line \
             before, which does not open a block"
        ),
        "{got}"
    );
}

#[test]
fn an_under_indented_key_of_a_body_is_named_as_such() {
    // One error: the body's missing `motions` (so its default pitch and the pitch inertia it
    // would need) follows from the misplaced key.
    let yaml = edit(
        QUARTER,
        8,
        "  body: {mass: m_b, motions: [bounce]}",
        "  body:
    mass: m_b
  motions: [bounce]",
    );
    assert_problems(
        &yaml,
        "error: 'motions' is a key of a body, not a body name
  --> demo.yaml:10:3
   = at: bodies.motions
   = hint: line 10 is indented to the level of the body names; if it belongs to body 'body' \
(line 8), indent it to line up with that body's keys
1 error in demo.yaml",
    );
}

#[test]
fn an_under_indented_required_key_of_an_axle_is_one_error() {
    let yaml = edit(
        QUARTER,
        10,
        "  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t}}",
        "  wheel:
    body: body
    x: 0
    mass: m_w
    suspension: {stiffness: k_s}
  tire: {stiffness: k_t}",
    );
    assert_problems(
        &yaml,
        "error: 'tire' is a key of an axle, not an axle name
  --> demo.yaml:15:3
   = at: axles.tire
   = hint: line 15 is indented to the level of the axle names; if it belongs to axle 'wheel' \
(line 10), indent it to line up with that axle's keys
1 error in demo.yaml",
    );
}
