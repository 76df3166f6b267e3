//! "Did you mean …?" suggestions for misspelt names.
//!
//! Closeness is the optimal-string-alignment edit distance by characters
//! ([`strsim::osa_distance`]): insertions, deletions, substitutions and transpositions of two
//! adjacent characters each count one, so the commonest typo, swapped letters (`saet` for
//! `seat`), is one edit.

/// The closest candidate to `name`, if it is close enough to be a plausible typo: at most one
/// edit for short names, about a third of the length for longer ones. Ties go to the first
/// candidate, so the suggestion is deterministic.
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    let lower = name.to_lowercase();
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = strsim::osa_distance(&lower, &c.to_lowercase());
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_names_only() {
        assert_eq!(did_you_mean("trailr", ["tractor", "trailer"]), Some("trailer"));
        assert_eq!(did_you_mean("m_T", ["m_t", "m_s"]), Some("m_t"));
        assert_eq!(did_you_mean("wheel", ["tractor", "trailer"]), None);
        // A transposition is one edit; case is ignored; ties go to the first candidate.
        assert_eq!(did_you_mean("saet", ["body", "seat"]), Some("seat"));
        assert_eq!(did_you_mean("SEAT", ["seats", "seat"]), Some("seat"));
        assert_eq!(did_you_mean("pitc", ["pitch", "pinch"]), Some("pitch"));
        // The limit: a third of the length, at least one edit.
        assert_eq!(did_you_mean("bonce", ["bounce"]), Some("bounce"));
        assert_eq!(did_you_mean("bnce", ["bounce"]), None);
        assert_eq!(
            did_you_mean("suspension_trvl", ["suspension_travel"]),
            Some("suspension_travel")
        );
        assert_eq!(did_you_mean("x", std::iter::empty()), None);
    }
}
