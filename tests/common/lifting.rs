//! A model file's text with every tire allowed to leave the road: `lift_off: true` added to
//! each one-line `tire: {…}` mapping (the form the bundled models use).

/// `text` with `lift_off: true` in every tire, and the number of tires changed.
pub fn every_tire_lifts(text: &str) -> (String, usize) {
    let mut out = String::new();
    let mut n = 0;
    for line in text.lines() {
        if line.trim_start().starts_with("tire: {") && line.ends_with('}') {
            out.push_str(&line[..line.len() - 1]);
            out.push_str(", lift_off: true}");
            n += 1;
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    (out, n)
}
