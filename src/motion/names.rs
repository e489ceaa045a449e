//! What a point's name says about the body: its side (`RFIN`, `Hand_L`, `LeftFoot`) and the
//! part it names once the side is taken out.

/// A side of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

/// Side and the rest of a point name, lower case without separators: `RFIN` → (Right, "fin"),
/// `Hand_L` → (Left, "hand"), `LeftFoot` → (Left, "foot").
pub fn side_and_part(name: &str) -> (Option<Side>, String) {
    let lower = name.to_ascii_lowercase();
    let tokens: Vec<&str> = lower
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|t| !t.is_empty())
        .collect();
    let joined: String = tokens.concat();
    for (word, side) in [("right", Side::Right), ("left", Side::Left)] {
        if joined.contains(word) {
            return (Some(side), joined.replacen(word, "", 1));
        }
    }
    if tokens.len() > 1 {
        for (letter, side) in [("r", Side::Right), ("l", Side::Left)] {
            if tokens.first() == Some(&letter) || tokens.last() == Some(&letter) {
                let rest: String = tokens.iter().filter(|t| **t != letter).copied().collect();
                return (Some(side), rest);
            }
        }
    }
    // A marker name with a side letter in front: RFIN, LSHO, RHand.
    let starts_upper_part = name
        .get(1..)
        .is_some_and(|rest| rest.starts_with(|c: char| c.is_ascii_uppercase()));
    if starts_upper_part {
        for (letter, side) in [('r', Side::Right), ('l', Side::Left)] {
            if joined.starts_with(letter) {
                return (Some(side), joined[1..].to_string());
            }
        }
    }
    (None, joined)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_of_marker_sets_and_skeletons_are_recognised() {
        assert_eq!(side_and_part("RFIN"), (Some(Side::Right), "fin".into()));
        assert_eq!(side_and_part("Hand_L"), (Some(Side::Left), "hand".into()));
        assert_eq!(side_and_part("LeftFoot"), (Some(Side::Left), "foot".into()));
        assert_eq!(side_and_part("RHand"), (Some(Side::Right), "hand".into()));
        assert_eq!(side_and_part("Hips").0, None);
        // A name that starts with a letter of more than one byte is read, not cut inside it.
        assert_eq!(side_and_part("ÄRM").0, None);
        assert_eq!(side_and_part("é").0, None);
        assert_eq!(side_and_part("").0, None);
    }
}
