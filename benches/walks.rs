//! Walks in step (issue "Walks in step"): what opening two real 10 s walks and getting their
//! cycle-cut morph costs (the BVH text parsed, cycles found, lead-in and lead-out completed, the
//! prototypes aligned, the model built, the result synthesised and finished: rigid, placed,
//! feet planted, cut back), and what a weight change on that model costs (the live drag: the
//! synthesis with the editor's segment cache, and the finish), beside the same drag on the walks
//! as whole takes. Needs `../shared/data` (Bandai
//! dataset-1 walks sad and proud, 11.6 and 11.0 s at 30 fps); without it the benches say so
//! and are not run.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use hstmm::cycles::{CycleChoice, Cycled};
use hstmm::finish::Finishing;
use hstmm::formats::{read_bytes, Format, ReadOptions};
use hstmm::hierarchy::{HierarchicalModel, HierarchyParams, SegmentCache};
use hstmm::Motion;

/// The two walks' file contents, read once (the benches parse them).
fn walk_files() -> Option<Vec<(String, Vec<u8>)>> {
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/bandai-walk/data");
    ["sad", "proud"]
        .iter()
        .map(|s| {
            let name = format!("dataset-1_walk_{s}_001");
            std::fs::read(dir.join(format!("{name}.bvh")))
                .ok()
                .map(|b| (name, b))
        })
        .collect()
}

fn parse(files: &[(String, Vec<u8>)]) -> Vec<Motion> {
    files
        .iter()
        .map(|(name, bytes)| {
            read_bytes(bytes, Format::Bvh, name, None, &ReadOptions::default()).unwrap()
        })
        .collect()
}

fn walks(c: &mut Criterion) {
    let Some(files) = walk_files() else {
        eprintln!("walks benches skipped: ../shared/data/bandai-walk is not beside the checkout");
        return;
    };
    let params = HierarchyParams::default();
    let weights = vec![vec![0.5, 0.5]];
    // Beside the default, the same with eq. 6 solved in one pass, without the smooth
    // displacement field (the correspondence before issue 38), for the ratio in one run.
    let mut one_pass = params;
    one_pass.correspondence.displacement_passes = 0;
    for (name, params) in [
        ("two_10s_walks_opened_and_cycle_cut_morph", params),
        (
            "two_10s_walks_opened_and_cycle_cut_morph_without_displacement_field",
            one_pass,
        ),
    ] {
        c.bench_function(name, |b| {
            b.iter(|| {
                let cycled = Cycled::prepare(parse(&files), None, CycleChoice::Auto).unwrap();
                let prepared = hstmm::align::prepare(cycled.motions, hstmm::align::AlignMode::Auto);
                let model =
                    HierarchicalModel::build(&prepared.motions, &cycled.cuts, &params).unwrap();
                let order = cycled
                    .plan
                    .as_ref()
                    .map_or(vec![0], |p| p.order(p.default_count(&weights)));
                let finishing = Finishing::build(&prepared, &model, true)
                    .with_lead_crop(cycled.plan.map(|p| p.lead_crop()).unwrap());
                let s = model.synthesize(&weights, &order).unwrap();
                finishing
                    .finish(&model, s, &weights, &order, &prepared.motions[0], None)
                    .map(|f| f.motion.frame_count())
                    .unwrap_or(0)
            })
        });
    }
    // The live drag: the model stays, a weight changes.
    let cycled = Cycled::prepare(parse(&files), None, CycleChoice::Auto).unwrap();
    let plan = cycled.plan.clone().unwrap();
    let prepared = hstmm::align::prepare(cycled.motions, hstmm::align::AlignMode::Auto);
    let model = HierarchicalModel::build(&prepared.motions, &cycled.cuts, &params).unwrap();
    let finishing = Finishing::build(&prepared, &model, true).with_lead_crop(plan.lead_crop());
    let mut cache = SegmentCache::default();
    let mut k = 0usize;
    c.bench_function("two_10s_walks_weight_change_synthesis_and_finish", |b| {
        b.iter(|| {
            k += 1;
            let w = 0.3 + 0.02 * (k % 20) as f64;
            let weights = vec![vec![w, 1.0 - w]];
            let order = plan.order(plan.default_count(&weights));
            let s = model.synthesize_with(&weights, &order, &mut cache).unwrap();
            finishing
                .finish(&model, s, &weights, &order, &prepared.motions[0], None)
                .map(|f| f.motion.frame_count())
                .unwrap_or(0)
        })
    });
}

/// The same drag on the same walks as whole takes (`--cycles off`), the baseline of the same run
/// (and the only morph of whole takes the commit before this one had).
fn whole(c: &mut Criterion) {
    let Some(files) = walk_files() else {
        return;
    };
    let protos = parse(&files);
    let cuts: Vec<Vec<(usize, usize)>> = protos
        .iter()
        .map(|m| vec![(0, m.frame_count() - 1)])
        .collect();
    let prepared = hstmm::align::prepare(protos, hstmm::align::AlignMode::Auto);
    let model =
        HierarchicalModel::build(&prepared.motions, &cuts, &HierarchyParams::default()).unwrap();
    let finishing = Finishing::build(&prepared, &model, true);
    let mut cache = SegmentCache::default();
    let order = vec![0];
    let mut k = 0usize;
    c.bench_function(
        "two_10s_walks_whole_weight_change_synthesis_and_finish",
        |b| {
            b.iter(|| {
                k += 1;
                let w = 0.3 + 0.02 * (k % 20) as f64;
                let weights = vec![vec![w, 1.0 - w]];
                let s = model.synthesize_with(&weights, &order, &mut cache).unwrap();
                finishing
                    .finish(&model, s, &weights, &order, &prepared.motions[0], None)
                    .map(|f| f.motion.frame_count())
                    .unwrap_or(0)
            })
        },
    );
}

criterion_group!(benches, walks, whole);
criterion_main!(benches);
