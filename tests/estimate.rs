//! Analysis by synthesis (`hstmm::estimate`): morphs with known weights are recovered, generated
//! kata performances are placed between the skill levels in order, real walks are recognised by
//! style, and bad performances get clear errors.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use hstmm::demo::kata::{kata_sequence, Skill, BEGINNER, EXPERT, INTERMEDIATE};
use hstmm::estimate::{
    estimate, label, most_weighted, EstimateError, EstimateParams, LabelValue, Labels,
};
use hstmm::formats::read_file;
use hstmm::hierarchy::{HierarchicalModel, HierarchyParams};
use hstmm::Motion;

fn kata(skills: &[Skill]) -> (Vec<Motion>, Vec<Vec<(usize, usize)>>) {
    let built: Vec<_> = skills.iter().map(|s| kata_sequence(*s).unwrap()).collect();
    (
        built.iter().map(|b| b.motion.clone()).collect(),
        built.iter().map(|b| b.cuts.clone()).collect(),
    )
}

/// The result's primitives as inclusive frame ranges, from its segment boundaries.
fn cuts_of(boundaries: &[usize]) -> Vec<(usize, usize)> {
    boundaries.windows(2).map(|w| (w[0], w[1])).collect()
}

fn recovered(
    model: &HierarchicalModel,
    prototypes: &[Motion],
    weights: &[Vec<f64>],
    convex: bool,
) -> f64 {
    let params = HierarchyParams::default();
    let order: Vec<usize> = (0..model.primitives.len()).collect();
    let s = model.synthesize(weights, &order).unwrap();
    let motion = model.to_motion(&s, "morph", &prototypes[0]).unwrap();
    let cuts = cuts_of(&s.boundaries);
    let e = estimate(
        model,
        &params,
        &motion,
        &cuts,
        &EstimateParams {
            convex,
            ..EstimateParams::default()
        },
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    for (l, p) in e.primitives.iter().enumerate() {
        let truth = &weights[l.min(weights.len() - 1)];
        assert!((p.weights.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        for (a, b) in p.weights.iter().zip(truth) {
            worst = worst.max((a - b).abs());
        }

        assert!(p.residual < 0.02, "primitive {l}: residual {}", p.residual);
    }
    worst
}

/// A karateka who is fast and steps long like an expert but stands shallow, bends the elbow
/// and pauses like a beginner: not a mix of the two, so that three prototypes' weights are
/// identifiable (the three skill levels nearly lie on one line: the intermediate is close to
/// the beginner-expert average, and any weights along that line give almost the same morph).
const ODD: Skill = Skill {
    name: "odd",
    technique_s: 0.6,
    pause_s: 0.6,
    stance_depth_m: 0.04,
    step_m: 0.8,
    extension_bend: 0.4,
    onset: 0.85,
};

#[test]
fn known_weights_are_recovered_for_two_and_three_prototypes() {
    let (prototypes, cuts) = kata(&[BEGINNER, EXPERT, ODD]);
    let params = HierarchyParams::default();
    let three = HierarchicalModel::build(&prototypes, &cuts, &params).unwrap();
    let two = HierarchicalModel::build(&prototypes[..2], &cuts[..2], &params).unwrap();
    let l = three.primitives.len();
    let gradient2: Vec<Vec<f64>> = (0..l)
        .map(|i| {
            let a = i as f64 / (l - 1) as f64;
            vec![1.0 - a, a]
        })
        .collect();
    let gradient3: Vec<Vec<f64>> = (0..l)
        .map(|i| {
            let a = i as f64 / (l - 1) as f64;
            vec![(1.0 - a) * 0.7, 0.3, a * 0.7]
        })
        .collect();
    type Case<'a> = (
        &'a str,
        &'a HierarchicalModel,
        &'a [Motion],
        Vec<Vec<f64>>,
        bool,
    );
    let cases: Vec<Case> = vec![
        (
            "2 prototypes, 0.3/0.7",
            &two,
            &prototypes[..2],
            vec![vec![0.3, 0.7]],
            true,
        ),
        (
            "2 prototypes, gradient (LC 2)",
            &two,
            &prototypes[..2],
            gradient2,
            true,
        ),
        (
            "2 prototypes, -0.1/1.1",
            &two,
            &prototypes[..2],
            vec![vec![-0.1, 1.1]],
            false,
        ),
        (
            "3 prototypes, 0.2/0.5/0.3",
            &three,
            &prototypes,
            vec![vec![0.2, 0.5, 0.3]],
            true,
        ),
        (
            "3 prototypes, gradient",
            &three,
            &prototypes,
            gradient3,
            true,
        ),
        (
            "3 prototypes, -0.1/0.5/0.6",
            &three,
            &prototypes,
            vec![vec![-0.1, 0.5, 0.6]],
            false,
        ),
    ];
    for (what, model, protos, weights, convex) in cases {
        let worst = recovered(model, protos, &weights, convex && weights.len() > 1);
        eprintln!("{what}: largest weight error {worst:.4}");
        assert!(worst < 0.02, "{what}: largest weight error {worst}");
    }
}

#[test]
fn generated_karatekas_are_placed_between_the_skill_levels_in_order() {
    let (prototypes, cuts) = kata(&[BEGINNER, INTERMEDIATE, EXPERT]);
    let params = HierarchyParams::default();
    let model = HierarchicalModel::build(&prototypes, &cuts, &params).unwrap();
    let labels = Labels::Numeric(vec![1.0, 2.0, 3.0]);
    let mut last = f64::NEG_INFINITY;
    for (a, b, t) in [
        (BEGINNER, INTERMEDIATE, 0.3),
        (BEGINNER, INTERMEDIATE, 0.7),
        (INTERMEDIATE, EXPERT, 0.3),
        (INTERMEDIATE, EXPERT, 0.7),
    ] {
        let built = kata_sequence(a.towards(&b, t)).unwrap();
        let e = estimate(
            &model,
            &params,
            &built.motion,
            &built.cuts,
            &EstimateParams {
                convex: true,
                ..EstimateParams::default()
            },
        )
        .unwrap();
        let LabelValue::Number(level) = label(&labels, &e.weights).0 else {
            panic!("numeric labels give numbers");
        };
        let (lo, hi) = if a == BEGINNER {
            (1.0, 2.0)
        } else {
            (2.0, 3.0)
        };
        eprintln!(
            "{} → {} at {t}: skill {level:.3}, weights {:?}, residual {:.4}",
            a.name, b.name, e.weights, e.residual
        );
        assert!(
            level > lo && level < hi,
            "skill {level} not in ({lo}, {hi})"
        );
        assert!(level > last, "skill {level} not above {last}");
        last = level;
    }
}

#[test]
fn a_performance_missing_points_or_primitives_gets_a_clear_error() {
    let (prototypes, cuts) = kata(&[BEGINNER, EXPERT]);
    let params = HierarchyParams::default();
    let model = HierarchicalModel::build(&prototypes, &cuts, &params).unwrap();
    let performance = &prototypes[0];
    let names: Vec<&str> = performance.point_names()[1..]
        .iter()
        .map(String::as_str)
        .collect();
    let fewer = performance.select_points(&names).unwrap();
    let e = estimate(
        &model,
        &params,
        &fewer,
        &cuts[0],
        &EstimateParams::default(),
    );
    assert!(
        matches!(&e, Err(EstimateError::MissingPoint { point }) if *point == performance.point_names()[0]),
        "{e:?}"
    );
    let e = estimate(
        &model,
        &params,
        performance,
        &cuts[0][1..],
        &EstimateParams::default(),
    );
    assert!(
        matches!(e, Err(EstimateError::PrimitiveCount { .. })),
        "{e:?}"
    );
    let mut bad = cuts[0].clone();
    bad[2] = (bad[2].1, bad[2].0);
    let e = estimate(
        &model,
        &params,
        performance,
        &bad,
        &EstimateParams::default(),
    );
    assert!(
        matches!(e, Err(EstimateError::BadCut { primitive: 2, .. })),
        "{e:?}"
    );
    let e = estimate(
        &model,
        &params,
        performance,
        &cuts[0],
        &EstimateParams {
            time_weight: f64::NAN,
            ..EstimateParams::default()
        },
    );
    assert!(
        matches!(e, Err(EstimateError::BadFitWeight { .. })),
        "{e:?}"
    );
}

use common::BANDAI_STYLES as STYLES;

/// Two gait cycles from the middle of a Bandai walk: from one forward-most point of the left
/// foot (relative to the hips, about heel strike) to the one two cycles later, so that every
/// take starts at the same phase.
fn middle(m: Motion) -> Option<Motion> {
    let (hips, foot) = (m.point_index("Hips")?, m.point_index("Foot_L")?);
    let reach = |f: usize| {
        let (h, p) = (m.position(f, hips)?, m.position(f, foot)?);
        Some(p[2] - h[2])
    };
    let values: Vec<f64> = (0..m.frame_count())
        .map(|f| reach(f).unwrap_or(f64::NAN))
        .collect();
    let half = (0.3 * m.fps()).round() as usize;
    let strikes: Vec<usize> = (half..values.len().saturating_sub(half))
        .filter(|&f| (f - half..=f + half).all(|g| values[g] <= values[f]))
        .collect();
    if strikes.len() < 3 {
        return None;
    }
    let first = (strikes.len() - 3) / 2;
    m.slice(strikes[first], strikes[first + 2] + 1).ok()
}

#[test]
fn real_walks_are_recognised_by_style_and_other_actions_explained_worse() {
    let Some(data) =
        common::shared_data("real_walks_are_recognised_by_style_and_other_actions_explained_worse")
    else {
        return;
    };
    let walk = |style: &str, take: u32| {
        let path = data.join(format!(
            "bandai-walk/data/dataset-1_walk_{style}_00{take}.bvh"
        ));
        read_file(&path).ok().and_then(|(_, m)| middle(m))
    };
    let mut styles = Vec::new();
    let mut prototypes = Vec::new();
    let mut performances = Vec::new();
    for style in STYLES {
        if let (Some(a), Some(b)) = (walk(style, 1), walk(style, 2)) {
            styles.push(style);
            prototypes.push(a);
            performances.push(b);
        }
    }
    assert!(
        styles.len() >= 10,
        "only {} styles with two usable takes",
        styles.len()
    );
    let cuts: Vec<Vec<(usize, usize)>> = prototypes
        .iter()
        .map(|m| vec![(0, m.frame_count() - 1)])
        .collect();
    let params = HierarchyParams::default();
    let model = HierarchicalModel::build(&prototypes, &cuts, &params).unwrap();
    let options = EstimateParams {
        convex: true,
        ..EstimateParams::default()
    };
    let n = styles.len();
    let mut confusion = vec![vec![0usize; n]; n];
    let mut correct = 0;
    let mut worst_walk: f64 = 0.0;
    for (i, m) in performances.iter().enumerate() {
        let e = estimate(&model, &params, m, &[(0, m.frame_count() - 1)], &options).unwrap();
        let best = most_weighted(&e.weights).unwrap();
        confusion[i][best] += 1;
        correct += usize::from(best == i);
        worst_walk = worst_walk.max(e.residual);
    }
    eprintln!("second takes (rows) against the most-weighted first take (columns):");
    eprintln!(
        "{:>14} {}",
        "",
        styles
            .iter()
            .map(|s| format!("{:>4}", &s[..3]))
            .collect::<String>()
    );
    for (i, row) in confusion.iter().enumerate() {
        eprintln!(
            "{:>14} {}",
            styles[i],
            row.iter().map(|c| format!("{c:>4}")).collect::<String>()
        );
    }
    eprintln!(
        "own style most weighted: {correct} of {n} ({:.0} %; chance {:.0} %); largest walk residual {worst_walk:.4}",
        100.0 * correct as f64 / n as f64,
        100.0 / n as f64
    );
    // Far from perfect (see the README), but well above chance.
    assert!(correct >= 3, "only {correct} of {n} recognised");
    // Other actions of the same actor are explained worse than any walk.
    let mut others = 0;
    for action in ["run", "dash", "bow"] {
        let path = data.join(format!(
            "bandai-actions/data/dataset-1_{action}_normal_001.bvh"
        ));
        let Ok((_, m)) = read_file(&path) else {
            continue;
        };
        let e = estimate(&model, &params, &m, &[(0, m.frame_count() - 1)], &options).unwrap();
        eprintln!("{action}: residual {:.4}", e.residual);
        assert!(
            e.residual > worst_walk,
            "{action}: {} vs walks' {worst_walk}",
            e.residual
        );
        others += 1;
    }
    assert!(others > 0, "no run, dash or bow take found");
}

/// A model of three kata skill levels (labelled 1, 2, 3) and what refining cuts needs.
struct SkillModel {
    prototypes: Vec<Motion>,
    cuts: Vec<Vec<(usize, usize)>>,
    params: HierarchyParams,
    model: HierarchicalModel,
    options: EstimateParams,
}

impl SkillModel {
    fn new() -> Self {
        let (prototypes, cuts) = kata(&[BEGINNER, INTERMEDIATE, EXPERT]);
        let params = HierarchyParams::default();
        let model = HierarchicalModel::build(&prototypes, &cuts, &params).unwrap();
        SkillModel {
            prototypes,
            cuts,
            params,
            model,
            options: EstimateParams::default(),
        }
    }

    /// The skill the weights give.
    fn skill(&self, weights: &[f64]) -> f64 {
        let labels = Labels::Numeric(vec![1.0, 2.0, 3.0]);
        let LabelValue::Number(level) = label(&labels, weights).0 else {
            panic!("numeric labels give numbers");
        };
        level
    }
}

/// The most frames any start or end of `found` is from `truth`'s.
fn frames_off(found: &[(usize, usize)], truth: &[(usize, usize)]) -> usize {
    found
        .iter()
        .zip(truth)
        .map(|(a, b)| a.0.abs_diff(b.0).max(a.1.abs_diff(b.1)))
        .max()
        .unwrap_or(0)
}

#[test]
fn refining_automatic_cuts_by_synthesis_finds_the_primitives_and_the_skill() {
    use hstmm::estimate::{refine_cuts, segment_performance};
    let skill = SkillModel::new();
    let SkillModel {
        prototypes,
        cuts,
        params,
        model,
        options,
    } = &skill;
    let points = hstmm::editor::auto_segment::default_points(&prototypes[0]);
    for t in [0.3, 0.7] {
        let built = kata_sequence(INTERMEDIATE.towards(&EXPERT, t)).unwrap();
        let candidates = segment_performance(
            prototypes,
            cuts,
            &points,
            &built.motion,
            &hstmm::segmentation::SegmentationParams::default(),
        )
        .unwrap();
        let (found, _) = &candidates[0];
        let before = estimate(model, params, &built.motion, found, options).unwrap();
        let (refined, e) = refine_cuts(model, params, &built.motion, found, options).unwrap();
        let off = |c: &[(usize, usize)]| frames_off(c, &built.cuts);
        let level = skill.skill(&e.weights);
        eprintln!(
            "t {t}: found {found:?} (off by {} frames, residual {:.3}), refined {refined:?} (off by {} frames, residual {:.4}), skill {level:.3}",
            off(found),
            before.residual,
            off(&refined),
            e.residual
        );
        assert!(e.residual <= before.residual);
        assert!(
            off(&refined) <= 12,
            "refined cuts {refined:?} vs {:?}",
            built.cuts
        );
        let truth = 2.0 + t;
        assert!((level - truth).abs() < 0.1, "skill {level} for {truth}");
    }
}

/// Cuts far off (every inner boundary 30 frames out of place, earlier and later in turn, as
/// eqs. 1-4 alone left them) are brought back by the refinement, whose steps start small and
/// grow while they gain.
#[test]
fn refining_cuts_far_off_brings_them_back() {
    use hstmm::estimate::refine_cuts;
    let skill = SkillModel::new();
    let built = kata_sequence(INTERMEDIATE.towards(&EXPERT, 0.5)).unwrap();
    let count = built.cuts.len();
    // Boundary b (between primitives b and b + 1) moved 30 frames, earlier and later in turn.
    let moved = |b: usize, f: usize| {
        let shift = if b % 2 == 0 { -30 } else { 30 };
        (f as i64 + shift) as usize
    };
    let far: Vec<(usize, usize)> = built
        .cuts
        .iter()
        .enumerate()
        .map(|(l, &(start, end))| {
            (
                if l == 0 { start } else { moved(l - 1, start) },
                if l + 1 == count { end } else { moved(l, end) },
            )
        })
        .collect();
    let (refined, e) = refine_cuts(
        &skill.model,
        &skill.params,
        &built.motion,
        &far,
        &skill.options,
    )
    .unwrap();
    let off = frames_off(&refined, &built.cuts);
    let level = skill.skill(&e.weights);
    eprintln!("from {far:?}: refined {refined:?} (off by {off} frames), skill {level:.3}");
    assert!(off <= 6, "refined cuts {refined:?} vs {:?}", built.cuts);
    assert!((level - 2.5).abs() < 0.1, "skill {level} for 2.5");
}
