//! `mdlc check` over the whole FCPCodebase corpus (19 files) and the examples, with a baseline in
//! the same run: quick-xml reading the same bytes with no checking, so the figure reads as a ratio.

mod common;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use mdlc::driver::{self, Options};
use mdlc::robot::Robot;
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("readable folder").flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "xml" || x == "step") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

fn load(dir: &str) -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    files(&root).iter().map(|p| std::fs::read(p).expect("readable file")).collect()
}

fn bench(c: &mut Criterion) {
    let nao = Robot::builtin("nao").expect("built in");
    let corpus = load("tests/data/fcpcodebase");
    assert_eq!(corpus.len(), 19);
    let bytes: usize = corpus.iter().map(Vec::len).sum();
    let mut g = c.benchmark_group("corpus");
    g.throughput(Throughput::Bytes(bytes as u64));
    g.bench_function("mdlc_check", |b| b.iter(|| corpus.iter().map(|f| driver::check(black_box(f), &nao, &Options::default()).diags.len()).sum::<usize>()));
    g.bench_function("baseline_quick_xml_events", |b| b.iter(|| corpus.iter().map(|f| common::xml_events_only(black_box(f))).sum::<usize>()));
    g.finish();

    let examples = load("examples");
    let mut g = c.benchmark_group("examples");
    g.bench_function("mdlc_check", |b| b.iter(|| examples.iter().map(|f| driver::check(black_box(f), &nao, &Options::default()).diags.len()).sum::<usize>()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
