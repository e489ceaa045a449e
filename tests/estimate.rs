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

/// The nearest-neighbour baseline of the issue "Walks in step": per take, the mean and spread of
/// head, hands and feet relative to the hips in the heading frame, and the mean speed; features
/// scaled by their spread over the prototypes; the nearest prototype by Euclidean distance.
struct Neighbours {
    prototypes: Vec<Vec<f64>>,
    scale: Vec<f64>,
}

impl Neighbours {
    fn features(m: &Motion) -> Vec<f64> {
        let track = hstmm::align::frame_track(m).unwrap();
        let local = hstmm::align::placed_frames(m, &|f| track[f].inverse());
        let mut out = Vec::new();
        for name in ["Head", "Hand_L", "Hand_R", "Foot_L", "Foot_R"] {
            let p = local.point_index(name).unwrap();
            for c in 0..3 {
                let v: Vec<f64> = (0..local.frame_count())
                    .map(|f| local.position(f, p).unwrap()[c])
                    .collect();
                let mean = v.iter().sum::<f64>() / v.len() as f64;
                let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64;
                out.extend([mean, var.sqrt()]);
            }
        }
        let path: f64 = track
            .windows(2)
            .map(|w| {
                (w[1].offset_m[0] - w[0].offset_m[0]).hypot(w[1].offset_m[1] - w[0].offset_m[1])
            })
            .sum();
        out.push(path / m.duration_s());
        out
    }

    fn new(prototypes: &[Motion]) -> Self {
        let prototypes: Vec<Vec<f64>> = prototypes.iter().map(Self::features).collect();
        let k = prototypes[0].len();
        let n = prototypes.len() as f64;
        let scale = (0..k)
            .map(|i| {
                let mean = prototypes.iter().map(|f| f[i]).sum::<f64>() / n;
                let var = prototypes
                    .iter()
                    .map(|f| (f[i] - mean).powi(2))
                    .sum::<f64>()
                    / n;
                var.sqrt().max(1e-9)
            })
            .collect();
        Self { prototypes, scale }
    }

    fn nearest(&self, m: &Motion) -> usize {
        let f = Self::features(m);
        let distance = |p: &Vec<f64>| -> f64 {
            p.iter()
                .zip(&f)
                .zip(&self.scale)
                .map(|((a, b), s)| ((a - b) / s).powi(2))
                .sum()
        };
        (0..self.prototypes.len())
            .min_by(|&a, &b| {
                distance(&self.prototypes[a]).total_cmp(&distance(&self.prototypes[b]))
            })
            .unwrap()
    }
}

/// Prints the confusion matrix of `found[i]` (the prototype chosen for query i) against the
/// truth (query i is style i).
fn print_confusion(title: &str, found: &[usize]) {
    let n = STYLES.len();
    eprintln!("{title}: queries (rows) against the prototype chosen (columns)");
    eprintln!(
        "{:>14} {}",
        "",
        STYLES
            .iter()
            .map(|s| format!("{:>4}", &s[..3]))
            .collect::<String>()
    );
    for (i, &f) in found.iter().enumerate() {
        let row: String = (0..n)
            .map(|j| format!("{:>4}", if j == f { "1" } else { "." }))
            .collect();
        eprintln!("{:>14} {row}", STYLES[i]);
    }
}

/// Walks analysed cycle by cycle (`estimate::analyse_cycles`): Bandai dataset-1 walks of 15
/// styles, first takes the prototypes (whole, cut into cycles as the CLI and the editor cut
/// them), then second takes of the same walk, and walks to the left and to the right (other
/// takes, which travel other ways), as queries. The prototype nearest in eq. 6's energy is the
/// own style for 13 of 15 second takes (the most-weighted prototype for 11, the nearest
/// neighbour on summary statistics for 11), and for 12 and 11 of 15 walks to the left and right
/// (nearest neighbour 5 and 6). Dashes, slashes and 15 of 15 bows are explained worse than
/// every walk (residuals, with the roots' travel and the feet's support compared; 13 bows
/// before the support counted double support, a figure standing having both feet down
/// throughout; 10 without the travel); so are 14 of 15 runs (8 before the feet's support was
/// compared: runs are gaits too, most of them jogs with a walk's stride, told apart by their
/// flight).
#[test]
fn real_walks_are_recognised_cycle_by_cycle_above_the_nearest_neighbour() {
    use hstmm::cycles::{CycleChoice, Cycled};
    let Some(data) =
        common::shared_data("real_walks_are_recognised_cycle_by_cycle_above_the_nearest_neighbour")
    else {
        return;
    };
    let read = |path: String| read_file(&data.join(path)).unwrap().1;
    let walk = |style: &str, take: u32| {
        read(format!(
            "bandai-walk/data/dataset-1_walk_{style}_00{take}.bvh"
        ))
    };
    let prototypes: Vec<Motion> = STYLES.iter().map(|s| walk(s, 1)).collect();
    let cycled = Cycled::prepare(prototypes.clone(), None, CycleChoice::Auto).unwrap();
    let plan = cycled.plan.clone().expect("the first takes are cyclic");
    let prepared = hstmm::align::prepare(cycled.motions.clone(), hstmm::align::AlignMode::Auto);
    let params = HierarchyParams::default();
    let model = HierarchicalModel::build(&prepared.motions, &cycled.cuts, &params).unwrap();
    let options = EstimateParams {
        convex: true,
        ..EstimateParams::default()
    };
    // With the roots' travel compared beside the bodies (the CLI's and the editor's way), or
    // without it.
    let analyse_with = |m: &Motion, with_travel: bool| {
        let local = prepared.alignment.performance(&prepared.world[0], m);
        let track = prepared.alignment.performance_track(&prepared.world[0], m);
        let travel =
            hstmm::estimate::Travel::of(prepared.alignment.prototype_tracks(), track.as_deref())
                .filter(|_| with_travel);
        assert_eq!(travel.is_some(), with_travel, "walks have tracks");
        let a =
            hstmm::estimate::analyse_cycles(&model, &params, &plan, m, &local, travel, &options)
                .unwrap();
        // The feet are placed in the world by the tracks the travel comes with.
        assert_eq!(a.support, with_travel, "walks have feet");
        a
    };
    let analyse = |m: &Motion| analyse_with(m, true);
    let neighbours = Neighbours::new(&prototypes);
    let (mut walk_residuals, mut side_residuals) = (Vec::new(), Vec::new());
    // Measured (docs/walks.md): by energy 13, 12, 11; by the most weight 11, 10, 11. Asserted
    // within one.
    for (queries, name, (nearest_goal, weights_goal)) in [
        ("walk", "second takes", (12, 10)),
        ("walk-left", "walks to the left", (11, 9)),
        ("walk-right", "walks to the right", (10, 10)),
    ] {
        let (mut by_energy, mut by_weights, mut by_neighbour) =
            (Vec::new(), Vec::new(), Vec::new());
        // Analysed on every core, read in order.
        let analysed = common::on_every_core(STYLES.to_vec(), |style| {
            let m = match queries {
                "walk" => walk(style, 2),
                kind => read(format!(
                    "bandai-actions/data/dataset-1_{kind}_{style}_001.bvh"
                )),
            };
            (analyse(&m), neighbours.nearest(&m))
        });
        for (style, (a, nearest)) in STYLES.into_iter().zip(analysed) {
            by_energy.push(a.nearest().unwrap());
            by_weights.push(most_weighted(&a.weights).unwrap());
            by_neighbour.push(nearest);
            if queries == "walk" {
                walk_residuals.push((style, a.residual));
            } else {
                side_residuals.push(a.residual);
                // Walks to the left and right are explained no worse than 4.97 (the sad walk to
                // the left, 47° off its facing; 7.31 before the roots' travel was compared, 97.1
                // when it was turned a quarter), within 10 %.
                assert!(
                    a.residual <= 1.1 * 4.97,
                    "{queries} {style}: residual {}",
                    a.residual
                );
            }
            if queries != "walk" && a.residual > 3.0 {
                eprintln!(
                    "{queries} {style}: residual {:.2} ({} cycles, {:?})",
                    a.residual,
                    a.cycles.len(),
                    a.whole
                );
            }
        }
        let right = |found: &[usize]| found.iter().enumerate().filter(|(i, f)| i == *f).count();
        let (e, w, n) = (right(&by_energy), right(&by_weights), right(&by_neighbour));
        print_confusion(&format!("{name}, nearest in eq. 6 energy"), &by_energy);
        eprintln!(
            "{name}: own style first {e} of 15 by eq. 6 energy, {w} by the most weight, {n} by the nearest neighbour"
        );
        assert!(
            e >= n,
            "{name}: analysis {e} below the nearest neighbour's {n}"
        );
        assert!(e >= nearest_goal, "{name}: {e} of 15 by energy");
        assert!(w >= weights_goal, "{name}: {w} of 15 by weights");
    }
    let worst_walk = walk_residuals.iter().map(|w| w.1).fold(0.0, f64::max);
    eprintln!("largest residual of a second take {worst_walk:.3}");
    let listed: Vec<String> = walk_residuals
        .iter()
        .map(|(s, r)| format!("{s} {r:.2}"))
        .collect();
    eprintln!("second takes' residuals: {}", listed.join(", "));
    eprintln!(
        "walks to the left and right: residuals {:.2}-{:.2}",
        side_residuals.iter().copied().fold(f64::INFINITY, f64::min),
        side_residuals.iter().copied().fold(0.0, f64::max)
    );
    // Every style's run, dash and bow, and the slashes: how many are explained worse than every
    // second take of a walk.
    let present: Vec<(&str, &str, std::path::PathBuf)> = ["run", "dash", "bow", "slash"]
        .into_iter()
        .flat_map(|action| STYLES.into_iter().map(move |style| (action, style)))
        .map(|(action, style)| {
            let path = data.join(format!(
                "bandai-actions/data/dataset-1_{action}_{style}_001.bvh"
            ));
            (action, style, path)
        })
        .filter(|(_, _, path)| path.exists())
        .collect();
    let clips: Vec<(&str, &str, f64)> = common::on_every_core(present, |(a, s, path)| {
        (a, s, analyse(&read_file(&path).unwrap().1).residual)
    });
    let above = |action: &str| {
        let of: Vec<_> = clips.iter().filter(|c| c.0 == action).collect();
        (of.iter().filter(|c| c.2 > worst_walk).count(), of.len())
    };
    for action in ["run", "dash", "bow", "slash"] {
        let (a, n) = above(action);
        let below: Vec<String> = clips
            .iter()
            .filter(|c| c.0 == action && c.2 <= worst_walk)
            .map(|c| format!("{} {:.2}", c.1, c.2))
            .collect();
        let least = clips
            .iter()
            .filter(|c| c.0 == action)
            .map(|c| c.2)
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "{action}: {a} of {n} above every walk (least residual {least:.2}); not: {}",
            below.join(", ")
        );
    }
    for (action, style, r) in &clips {
        if *style == "normal" {
            eprintln!("{action} (normal): residual {r:.3}");
            if *action != "run" {
                assert!(
                    *r > worst_walk,
                    "{action}: {r} against the walks' {worst_walk}"
                );
            }
        }
    }
    // Without the roots' travel, 10 bows of 15 were above every walk (docs/walks.md): a bow
    // stands on the spot while every walk goes on.
    let without = |m: Motion| analyse_with(&m, false).residual;
    let worst_walk_without = common::on_every_core(STYLES.to_vec(), |s| without(walk(s, 2)))
        .into_iter()
        .fold(0.0, f64::max);
    let bows_without = common::on_every_core(STYLES.to_vec(), |s| {
        let path = data.join(format!("bandai-actions/data/dataset-1_bow_{s}_001.bvh"));
        without(read_file(&path).unwrap().1)
    })
    .into_iter()
    .filter(|&r| r > worst_walk_without)
    .count();
    eprintln!(
        "without the travel: {bows_without} bows of 15 above every walk (largest {worst_walk_without:.3})"
    );
    assert!(bows_without.abs_diff(10) <= 1, "{bows_without} bows");
    assert!(above("bow").0 > bows_without);
    // A bow stands on both feet throughout, which no walk does: the least bow is explained at
    // 3.51 (docs/walks.md), within 10 %, against the walks' 0.96.
    let least_bow = clips
        .iter()
        .filter(|c| c.0 == "bow")
        .map(|c| c.2)
        .fold(f64::INFINITY, f64::min);
    assert!(least_bow >= 0.9 * 3.51, "least bow {least_bow}");
    // docs/walks.md: 15 of 15 dashes, 15 of 15 bows, 14 of 15 runs, the 1 slash.
    for (action, claimed) in [("run", 14), ("dash", 15), ("bow", 15), ("slash", 1)] {
        let (a, n) = above(action);
        assert!(
            a.abs_diff(claimed) <= 1,
            "{action}: {a} of {n} above every walk, the docs claim {claimed} (margin 1)"
        );
    }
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
