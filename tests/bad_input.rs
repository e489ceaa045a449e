//! Malformed input: every reader returns an error (never panics) and allocates in proportion to
//! the input, whatever the header claims. Mutations of generated and real files in a property
//! test, plus the classic cases by hand.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;

use common::fixtures;
use hstmm::formats::{read_bytes, read_file, write_string, Format, ReadOptions};
use proptest::prelude::*;

/// Counts the bytes live on this thread and their peak, to show allocations stay bounded.
struct CountingAllocator;

thread_local! {
    static LIVE: Cell<usize> = const { Cell::new(0) };
    static PEAK: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = LIVE.try_with(|live| {
            let now = live.get() + layout.size();
            live.set(now);
            let _ = PEAK.try_with(|p| p.set(p.get().max(now)));
        });
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        let _ = LIVE.try_with(|live| live.set(live.get().saturating_sub(layout.size())));
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Reads `bytes`, returning the result and the peak bytes allocated during the read.
fn read_measured(bytes: &[u8], format: Format) -> (Result<hstmm::Motion, String>, usize) {
    let base = LIVE.with(|l| l.get());
    PEAK.with(|p| p.set(base));
    let result = read_bytes(bytes, format, "mutant", None, &ReadOptions::default())
        .map_err(|e| e.to_string());
    let peak = PEAK.with(|p| p.get()) - base;
    (result, peak)
}

/// What a reader may allocate for an input of `len` bytes: the motion as f64 triples is at most
/// ~24 bytes per input byte for text (a 1-character number), ~12 for C3D integer data.
fn allocation_budget(len: usize) -> usize {
    200 * len + (4 << 20)
}

fn sources() -> Vec<(Format, Vec<u8>)> {
    let mut out = vec![
        (Format::Bvh, fixtures::bvh_text(30, "\n").into_bytes()),
        (Format::Bvh, fixtures::bvh_text(10, "\r\n").into_bytes()),
        (Format::Unipen, fixtures::unipen_text().into_bytes()),
    ];
    let frames = fixtures::c3d_frames();
    for processor in [
        fixtures::Processor::Intel,
        fixtures::Processor::Dec,
        fixtures::Processor::Mips,
    ] {
        for float in [false, true] {
            out.push((
                Format::C3d,
                fixtures::c3d_bytes(&fixtures::C3dSpec {
                    processor,
                    float,
                    labels: &["A", "B", "C"],
                    frames: &frames,
                    rate_hz: 50.0,
                    scale: 0.25,
                    analog_channels: 3,
                    units: "mm",
                }),
            ));
        }
    }
    let m = read_bytes(&out[0].1, Format::Bvh, "m", None, &ReadOptions::default()).unwrap();
    out.push((
        Format::Trc,
        write_string(&m, Format::Trc).unwrap().into_bytes(),
    ));
    out.push((
        Format::Csv,
        write_string(&m, Format::Csv).unwrap().into_bytes(),
    ));
    if let Some(data) = common::shared_data("bad_input real-file mutations") {
        let mut real: Vec<PathBuf> = Vec::new();
        real.extend(
            common::files_with_ext(&data.join("bandai-walk"), "bvh")
                .into_iter()
                .take(2),
        );
        real.extend(common::files_with_ext(&data.join("c3d"), "c3d"));
        real.extend(
            common::files_with_ext(&data.join("unipen/include/sie/data/word/gsaa"), "dat")
                .into_iter()
                .take(3),
        );
        for path in real {
            let format = Format::from_extension(&path).unwrap();
            out.push((format, std::fs::read(&path).unwrap()));
        }
    }
    out
}

#[derive(Debug, Clone)]
enum Mutation {
    Truncate(f64),
    FlipBytes(Vec<(f64, u8)>),
    /// Replace the n-th run of digits by another number.
    ChangeNumber(f64, u64),
    InsertText(f64, &'static str),
    DropLine(f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0.0..1.0).prop_map(Mutation::Truncate),
        prop::collection::vec((0.0..1.0, 1u8..=255), 1..8).prop_map(Mutation::FlipBytes),
        (
            0.0..1.0,
            prop_oneof![
                Just(0u64),
                Just(1),
                Just(65_535),
                Just(4_000_000_000),
                Just(u64::MAX),
                0u64..100_000
            ]
        )
            .prop_map(|(a, b)| Mutation::ChangeNumber(a, b)),
        (
            0.0..1.0,
            prop_oneof![
                Just("NaN"),
                Just(" inf "),
                Just("abc"),
                Just("\n"),
                Just("{"),
                Just("}"),
                Just("\t\t"),
                Just("-"),
                Just(".PEN_DOWN\n")
            ]
        )
            .prop_map(|(a, t)| Mutation::InsertText(a, t)),
        (0.0..1.0).prop_map(Mutation::DropLine),
    ]
}

fn apply(bytes: &[u8], m: &Mutation) -> Vec<u8> {
    let at = |f: f64| ((bytes.len() as f64 * f) as usize).min(bytes.len());
    match m {
        Mutation::Truncate(f) => bytes[..at(*f)].to_vec(),
        Mutation::FlipBytes(flips) => {
            let mut b = bytes.to_vec();
            for (f, x) in flips {
                // C3D headers and parameters live in the first blocks: aim half the flips there.
                let i = if b.len() > 4096 && *x % 2 == 0 {
                    (f * 4096.0) as usize
                } else {
                    at(*f)
                };
                if let Some(v) = b.get_mut(i) {
                    *v ^= x;
                }
            }
            b
        }
        Mutation::ChangeNumber(f, value) => {
            let text = String::from_utf8_lossy(bytes);
            let runs: Vec<(usize, usize)> = {
                let mut v = Vec::new();
                let mut start = None;
                for (i, c) in text.char_indices() {
                    match (c.is_ascii_digit(), start) {
                        (true, None) => start = Some(i),
                        (false, Some(s)) => {
                            v.push((s, i));
                            start = None;
                        }
                        _ => {}
                    }
                }
                v
            };
            if runs.is_empty() {
                return bytes.to_vec();
            }
            // Early numbers (header counts) are the interesting ones.
            let k = ((runs.len().min(200) as f64) * f) as usize;
            let (s, e) = runs[k.min(runs.len() - 1)];
            let mut out = text[..s].as_bytes().to_vec();
            out.extend(value.to_string().as_bytes());
            out.extend(text[e..].as_bytes());
            out
        }
        Mutation::InsertText(f, t) => {
            let i = at(*f);
            let mut b = bytes[..i].to_vec();
            b.extend(t.as_bytes());
            b.extend(&bytes[i..]);
            b
        }
        Mutation::DropLine(f) => {
            let text = String::from_utf8_lossy(bytes);
            let lines: Vec<&str> = text.split('\n').collect();
            let k = ((lines.len() as f64) * f) as usize;
            let kept: Vec<&str> = lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, l)| *l)
                .collect();
            kept.join("\n").into_bytes()
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_files_never_panic_and_stay_bounded(source_pick in 0.0..1.0f64, m in mutation()) {
        thread_local!(static SOURCES: Vec<(Format, Vec<u8>)> = sources());
        let (format, original) = SOURCES.with(|s| s[((s.len() as f64 * source_pick) as usize).min(s.len() - 1)].clone());
        let mutant = apply(&original, &m);
        let (result, peak) = read_measured(&mutant, format);
        prop_assert!(peak <= allocation_budget(mutant.len()), "{format}: {peak} bytes allocated for {} input bytes", mutant.len());
        if let Err(message) = result {
            prop_assert!(!message.is_empty() && !message.contains('\n'), "{format}: {message:?}");
        }
    }
}

/// Every real and generated file, cut at every few hundred bytes, gives an error or a motion.
#[test]
fn truncation_at_many_points() {
    for (format, bytes) in sources() {
        let (whole, peak) = read_measured(&bytes, format);
        assert!(whole.is_ok(), "{format}: the unmutated source reads");
        assert!(
            peak > bytes.len() / 10,
            "{format}: the allocation counter sees the motion ({peak} bytes)"
        );
        let step = (bytes.len() / 60).max(1);
        for cut in (0..bytes.len()).step_by(step) {
            let (result, peak) = read_measured(&bytes[..cut], format);
            assert!(
                peak <= allocation_budget(cut),
                "{format} cut at {cut}: {peak} bytes"
            );
            if let Err(e) = result {
                assert!(!e.contains('\n'));
            }
        }
    }
}

fn write_temp(dir: &tempfile::TempDir, name: &str, content: &[u8]) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, content).unwrap();
    p
}

#[allow(clippy::ptr_arg)] // called with the PathBufs the cases build
fn error_of(path: &PathBuf) -> String {
    match read_file(path) {
        Ok(_) => panic!("{} read without error", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn classic_bad_inputs_name_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = fixtures::bvh_text(5, "\n");

    let empty = write_temp(&dir, "empty.bvh", b"");
    assert!(error_of(&empty).contains("empty"), "{}", error_of(&empty));
    assert!(error_of(&dir.path().to_path_buf()).contains("directory"));
    assert!(error_of(&dir.path().join("missing.c3d")).contains("missing.c3d"));

    let huge = write_temp(
        &dir,
        "huge.bvh",
        bvh.replace("Frames:\t5", "Frames: 4000000000").as_bytes(),
    );
    let e = error_of(&huge);
    assert!(e.contains("huge.bvh") && e.contains("4000000000"), "{e}");

    let nan = write_temp(
        &dir,
        "nan.bvh",
        bvh.replacen("10.000000", "NaN", 1)
            .replacen("0.000000 ", "NaN ", 1)
            .as_bytes(),
    );
    let e = error_of(&nan);
    assert!(
        e.contains("nan.bvh") && e.contains("line ") && e.contains("not a finite number"),
        "{e}"
    );

    let text = write_temp(
        &dir,
        "text.bvh",
        bvh.replacen("OFFSET 0 10 0", "OFFSET 0 ten 0", 1)
            .as_bytes(),
    );
    let e = error_of(&text);
    assert!(e.contains("line 8") && e.contains("\"ten\""), "{e}");

    let wrong_count = write_temp(
        &dir,
        "count.bvh",
        bvh.replace("Frames:\t5", "Frames: 6").as_bytes(),
    );
    let e = error_of(&wrong_count);
    assert!(e.contains("declares 6") && e.contains("holds 5"), "{e}");

    let m = read_bytes(
        bvh.as_bytes(),
        Format::Bvh,
        "m",
        None,
        &ReadOptions::default(),
    )
    .unwrap();
    let trc = write_string(&m, Format::Trc).unwrap();
    let lines: Vec<&str> = trc.lines().collect();
    let bad_header = lines[2].replacen(&format!("\t{}\t", m.frame_count()), "\t4000000000\t", 1);
    let trc_huge = write_temp(
        &dir,
        "huge.trc",
        trc.replacen(lines[2], &bad_header, 1).as_bytes(),
    );
    let e = error_of(&trc_huge);
    assert!(e.contains("huge.trc") && e.contains("NumFrames"), "{e}");
    let trc_nan = write_temp(
        &dir,
        "bad.trc",
        trc.replacen(&lines[7][..lines[7].find('\t').unwrap()], "x", 1)
            .as_bytes(),
    );
    let _ = error_of(&trc_nan);

    let csv = write_string(&m, Format::Csv).unwrap();
    let csv_bad = write_temp(
        &dir,
        "bad.csv",
        csv.replacen('\n', "\nnot,a,row\n", 1).as_bytes(),
    );
    let e = error_of(&csv_bad);
    assert!(e.contains("bad.csv") && e.contains("line 2"), "{e}");

    let frames = fixtures::c3d_frames();
    let mut c3d = fixtures::c3d_bytes(&fixtures::C3dSpec {
        processor: fixtures::Processor::Intel,
        float: false,
        labels: &["A", "B", "C"],
        frames: &frames,
        rate_hz: 50.0,
        scale: 0.25,
        analog_channels: 0,
        units: "mm",
    });
    c3d[8..10].copy_from_slice(&u16::MAX.to_le_bytes()); // last frame 65535
    let c3d_huge = write_temp(&dir, "huge.c3d", &c3d);
    let e = error_of(&c3d_huge);
    assert!(
        e.contains("huge.c3d") && e.contains("byte ") && e.contains("declares 65535"),
        "{e}"
    );

    let unipen = fixtures::unipen_text().replacen("1010 ", "1010.5.5 ", 1);
    let up = write_temp(&dir, "bad.dat", unipen.as_bytes());
    let e = error_of(&up);
    assert!(e.contains("bad.dat") && e.contains("line "), "{e}");

    let unknown = write_temp(&dir, "notes.txt", b"hello world\n");
    assert!(error_of(&unknown).contains("unknown format"));
}
