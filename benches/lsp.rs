//! `mdlc lsp`'s re-check after an edit: a 500-line slot behavior checked as a document (the
//! whole check of `mdlc check`, the diagnostics turned into the editor's, the line table), with a
//! baseline in the same run: quick-xml reading the same bytes with no checking. The target is
//! 10 ms per re-check (docs/performance.md).

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use mdlc::lsp::{doc::Document, features};
use std::hint::black_box;

/// A slot behavior of `lines` lines: slots of eight moves, each reading a sensor, and one
/// mistake (a knee target out of range), as a file being edited has.
pub fn behavior(lines: usize) -> String {
    let joints = ["LThigh1", "RThigh1", "LThigh2", "RThigh2", "LKnee", "RKnee", "LAnkle1", "RAnkle1"];
    let mut s = String::from("<behavior name=\"long\" type=\"slot\">\n    <param name=\"gain\" value=\"0.01\" min=\"0\" max=\"0.02\" />\n");
    let mut k = 0;
    while s.lines().count() + 11 < lines {
        s.push_str(&format!("    <slot name=\"s{k}\" delta=\"200\">\n"));
        for (i, j) in joints.iter().enumerate() {
            let angle = if j.ends_with("Knee") { -20.0 - (k % 7) as f64 } else { (i as f64) * 2.0 - 5.0 };
            s.push_str(&format!("        <move id=\"&{j};\" angle=\"{angle} + $gain * gyro.y\" />\n"));
        }
        s.push_str("    </slot>\n");
        k += 1;
    }
    s.push_str("    <slot name=\"bad\" delta=\"200\">\n        <move id=\"&RKnee;\" angle=\"43\" />\n    </slot>\n</behavior>\n");
    s
}

fn bench(c: &mut Criterion) {
    let text = behavior(500);
    assert!((495..=505).contains(&text.lines().count()), "{}", text.lines().count());
    let uri: lsp_types::Uri = "file:///long.xml".parse().expect("a URI");
    // The one mistake, and nothing else.
    let doc = Document::new("long.xml", 1, text.clone(), None);
    assert_eq!(features::diagnostics(&doc, &uri).len(), 1);
    let mut g = c.benchmark_group("lsp_500_lines");
    g.bench_function("recheck_after_edit", |b| {
        b.iter(|| {
            let doc = Document::new("long.xml", 2, black_box(text.clone()), None);
            features::diagnostics(&doc, &uri).len()
        })
    });
    g.bench_function("baseline_quick_xml_events", |b| b.iter(|| common::xml_events_only(black_box(text.as_bytes()))));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
