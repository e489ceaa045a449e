//! BVH has no length unit: the reader takes the one that makes the rest pose a person (standing
//! height 1.4-2.1 m) among mm, cm, inch, the CMU database's 1/0.45 inch and m, and says so.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::fixtures::person_bvh;
use hstmm::formats::{read_bytes, Format, LengthUnit, ReadOptions};

#[test]
fn every_unit_is_recognised_by_a_persons_height() {
    for unit in LengthUnit::ALL {
        let text = person_bvh(unit, 1.0);
        let m = read_bytes(
            text.as_bytes(),
            Format::Bvh,
            "p",
            None,
            &ReadOptions::default(),
        )
        .unwrap();
        let g = m.unit_guess.as_ref().expect("a BVH unit is guessed");
        eprintln!("{}: {g:?}", unit.name());
        assert_eq!(m.source_units, unit.name());
        assert!(g.sure);
        assert!((g.height_m - 1.75).abs() < 1e-6, "{g:?}");
        // Positions are in metres whatever the file's unit.
        let head_top = (0..m.point_count())
            .filter_map(|p| m.position(0, p))
            .map(|p| p[1])
            .fold(f64::MIN, f64::max);
        assert!(
            (head_top - 1.75).abs() < 1e-4,
            "{}: {head_top}",
            unit.name()
        );
    }
}

#[test]
fn a_cmu_style_bvh_is_read_at_human_size() {
    // A CMU-database conversion: 1.72 m in units of 1/0.45 inch (30.5 units tall).
    let text = person_bvh(LengthUnit::CmuUnit, 1.72 / 1.75);
    let m = read_bytes(
        text.as_bytes(),
        Format::Bvh,
        "cmu",
        None,
        &ReadOptions::default(),
    )
    .unwrap();
    let g = m.unit_guess.clone().unwrap();
    assert_eq!(g.unit, "cmu");
    assert!(g.sure && (1.4..=2.1).contains(&g.height_m), "{g:?}");
    // Read before as centimetres: a person 30 cm tall.
    assert!(g.height_units < 35.0, "{g:?}");
}

#[test]
fn a_figure_no_unit_makes_human_is_read_in_centimetres_and_says_so() {
    // A 0.5 m robot arm written in metres, and a hand.
    for scale in [0.5 / 1.75, 0.2 / 1.75] {
        let text = person_bvh(LengthUnit::Metre, scale);
        let m = read_bytes(
            text.as_bytes(),
            Format::Bvh,
            "robot",
            None,
            &ReadOptions::default(),
        )
        .unwrap();
        let g = m.unit_guess.clone().unwrap();
        assert_eq!(m.source_units, "cm");
        assert!(!g.sure, "{g:?}");
    }
    // An explicit unit overrides the guess and reports none.
    let text = person_bvh(LengthUnit::Metre, 0.5 / 1.75);
    let options = ReadOptions {
        bvh_units: Some(LengthUnit::Metre),
        ..ReadOptions::default()
    };
    let m = read_bytes(text.as_bytes(), Format::Bvh, "robot", None, &options).unwrap();
    assert_eq!(m.source_units, "m");
    assert!(m.unit_guess.is_none());
}

#[test]
fn real_bandai_walks_are_read_in_centimetres_at_human_size() {
    let Some(data) = common::shared_data("real_bandai_walks_are_read_in_centimetres_at_human_size")
    else {
        return;
    };
    for file in common::files_with_ext(&data.join("bandai-walk"), "bvh") {
        let (_, m) = hstmm::read_file(&file).unwrap();
        let g = m.unit_guess.clone().unwrap();
        assert_eq!(g.unit, "cm", "{}: {g:?}", file.display());
        assert!(g.sure, "{}: {g:?}", file.display());
    }
}

#[test]
fn units_on_the_command_line_override_the_guess() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("person.bvh");
    std::fs::write(&path, person_bvh(LengthUnit::Centimetre, 1.0)).unwrap();
    let path = path.to_str().unwrap();
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_hstmm"))
            .args(args)
            .output()
            .unwrap()
    };
    let json = |out: std::process::Output| -> serde_json::Value {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let guessed = json(run(&["info", path, "--json"]));
    assert_eq!(guessed["units"], "cm");
    assert_eq!(guessed["unit_guess"]["sure"], true);
    let given = json(run(&["info", path, "--json", "--units", "in"]));
    assert_eq!(given["units"], "in");
    assert!(given["unit_guess"].is_null());
    let out = run(&["info", path, "--units", "furlong"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--units"));
}
