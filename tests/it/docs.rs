//! The docs stay true to the code: every diagnostic code the sources can emit is documented in
//! docs/diagnostics.md and has a fail fixture named after it, and the docs list no code that
//! does not exist; docs/bytecode.md documents every instruction (opcode, function id, mnemonic),
//! every section of the file and every `LoadError` of the verifier, and nothing the code lacks.

use crate::support::*;
use std::collections::BTreeSet;

/// Every `"mdl::stage::name"` string literal in `text`.
fn codes_in(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find("mdl::") {
        let tail = &rest[i..];
        let end = tail.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':')).unwrap_or(tail.len());
        let code = tail[..end].trim_end_matches(':');
        if code.matches("::").count() == 2 {
            out.insert(code.to_string());
        }
        rest = &tail[end..];
    }
    out
}

fn source_codes() -> BTreeSet<String> {
    let mut all = BTreeSet::new();
    for f in files(&root().join("src"), &["rs"]) {
        let text = std::fs::read_to_string(&f).unwrap();
        // Only string literals count: a code in a doc comment is not an emitted code.
        for code in codes_in(&text) {
            if text.contains(&format!("\"{code}\"")) {
                all.insert(code);
            }
        }
    }
    all
}

#[test]
fn every_emitted_code_is_documented_and_every_documented_code_exists() {
    let src = source_codes();
    assert!(src.len() > 50, "found only {} codes", src.len());
    let doc = codes_in(&std::fs::read_to_string(root().join("docs/diagnostics.md")).unwrap());
    let undocumented: Vec<_> = src.difference(&doc).collect();
    let stale: Vec<_> = doc.difference(&src).collect();
    assert!(undocumented.is_empty(), "codes missing from docs/diagnostics.md: {undocumented:?}");
    assert!(stale.is_empty(), "docs/diagnostics.md lists codes the sources never emit: {stale:?}");
}

#[test]
fn every_code_has_a_fail_fixture_named_after_it() {
    // A bug report, a file too large to keep as a fixture and a file that cannot be read have
    // none; the last one says so in docs/diagnostics.md.
    let exempt = ["mdl::internal", "mdl::syntax::file_too_large", "mdl::io::unreadable"];
    let doc = std::fs::read_to_string(root().join("docs/diagnostics.md")).unwrap();
    let entry = doc.split("### `mdl::io::unreadable`").nth(1).expect("docs/diagnostics.md documents mdl::io::unreadable");
    assert!(entry.split("\n#").next().unwrap().contains("It has no fail\nfixture"), "the entry of mdl::io::unreadable says why it has no fixture");
    let fixtures: BTreeSet<String> = files(&root().join("tests/fixtures"), &["xml", "step"])
        .iter()
        .filter(|p| rel(p).contains("/fail/"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    let missing: Vec<_> =
        source_codes().into_iter().filter(|c| !exempt.contains(&c.as_str())).filter(|c| !fixtures.contains(c.rsplit("::").next().unwrap())).collect();
    assert!(missing.is_empty(), "codes without a fail fixture: {missing:?}");
}

// ---- docs/bytecode.md: every instruction, section and load error of the code is documented

use mdlc::bc::disasm::disasm;
use mdlc::bc::encode::{encode, HEADER_LEN, OP_LEN, SECTIONS, SECTION_ENTRY_LEN};
use mdlc::bc::{Func1, Func2, JointInfo, Op, Phase, PhaseKind, Program};

fn bytecode_md() -> String {
    std::fs::read_to_string(root().join("docs/bytecode.md")).unwrap()
}

/// The text under the Markdown heading `heading` (`"### Instructions"`), up to the next heading
/// of the same or a higher level.
fn part<'a>(doc: &'a str, heading: &str) -> &'a str {
    let level = heading.chars().take_while(|&c| c == '#').count();
    let start = doc.find(&format!("\n{heading}\n")).unwrap_or_else(|| panic!("docs/bytecode.md has no `{heading}`")) + 1;
    let body = &doc[start + heading.len()..];
    let end = body
        .match_indices('\n')
        .map(|(i, _)| i + 1)
        .find(|&i| {
            let hashes = body[i..].chars().take_while(|&c| c == '#').count();
            (1..=level).contains(&hashes) && body[i + hashes..].starts_with(' ')
        })
        .unwrap_or(body.len());
    &body[..end]
}

/// The trimmed cells of every table row in `text` whose first cell is a number.
fn numbered_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter_map(|l| l.trim().strip_prefix('|')?.strip_suffix('|'))
        .map(|l| l.split('|').map(|c| c.trim().to_string()).collect::<Vec<_>>())
        .filter(|cells| cells[0].parse::<u32>().is_ok())
        .collect()
}

/// Does not compile when `Op` gains a variant, until `every_op` makes one of it.
fn exhaustive(op: &Op) {
    match op {
        Op::Mov { .. }
        | Op::Neg { .. }
        | Op::Add { .. }
        | Op::Sub { .. }
        | Op::Mul { .. }
        | Op::Div { .. }
        | Op::Pow { .. }
        | Op::Call1 { .. }
        | Op::Call2 { .. }
        | Op::Clamp { .. }
        | Op::FourierTerm { .. }
        | Op::SineInterp { .. }
        | Op::LinearInterp { .. }
        | Op::Emit { .. }
        | Op::Step { .. }
        | Op::Odw { .. } => {}
    }
}

/// One of every instruction, `Call1` and `Call2` once per function.
fn every_op() -> Vec<Op> {
    let mut ops = vec![
        Op::Mov { dst: 1, a: 2 },
        Op::Neg { dst: 1, a: 2 },
        Op::Add { dst: 1, a: 2, b: 3 },
        Op::Sub { dst: 1, a: 2, b: 3 },
        Op::Mul { dst: 1, a: 2, b: 3 },
        Op::Div { dst: 1, a: 2, b: 3 },
        Op::Pow { dst: 1, a: 2, b: 3 },
        Op::Clamp { dst: 1, x: 2, lo: 3, hi: 4 },
        Op::FourierTerm { pos: 1, vel: 2, amp: 3, omega: 4, phase: 5, offset: 6 },
        Op::SineInterp { pos: 1, vel: 2, from: 3, to: 4, phasei: 5, phasef: 6, duration: 7 },
        Op::LinearInterp { pos: 1, vel: 2, from: 3, to: 4, duration: 5 },
        Op::Emit { joint: 0, pos: 1, vel: 2, kp: 3, ki: 4, kd: 5 },
        Op::Step { joint: 0, from: 1, to: 2, tol: 3, gain: 4 },
        Op::Odw { leg: 1, out: 1, args: 2, geom: 3 },
    ];
    ops.extend(Func1::ALL.map(|f| Op::Call1 { f, dst: 1, a: 2 }));
    ops.extend(Func2::ALL.map(|f| Op::Call2 { f, dst: 1, a: 2, b: 3 }));
    ops.iter().for_each(exhaustive);
    ops
}

/// Each instruction as the code knows it: variant name, opcode and function byte as encoded,
/// and the first word the disassembler prints for it.
fn instructions() -> Vec<(String, u8, u8, String)> {
    let code = every_op();
    let n = code.len() as u32;
    let p = Program {
        robot: "nao".into(),
        joints: vec![JointInfo { name: "HeadYaw".into(), min: -90.0, max: 90.0, max_speed: 300.0 }],
        sensors: vec![],
        params: vec![],
        default_gains: [1.0, 0.0, 0.0],
        control: mdlc::bc::Control::Pid,
        step_timeout: 2.0,
        repeat: None,
        inputs: vec![],
        consts: vec![],
        registers: 8,
        code: code.clone(),
        phases: vec![Phase { kind: PhaseKind::Slot { hold: true }, init: 0..0, tick: 0..n, duration: 1, substeps: None }],
        spans: vec![],
    };
    let bytes = encode(&p);
    let entry = HEADER_LEN + SECTION_ENTRY_LEN * SECTIONS.iter().position(|s| *s == "code").unwrap();
    let code_at = u32::from_le_bytes(bytes[entry + 2..entry + 6].try_into().unwrap()) as usize;
    // the code section: registers (u16), count (u32), then the records
    let record = |pc: usize| &bytes[code_at + 6 + OP_LEN * pc..][..2];
    let listing = disasm(&p, None);
    let mnemonic = |pc: usize| {
        listing
            .lines()
            .find_map(|l| {
                let (at, rest) = l.trim_start().split_once(": ")?;
                (at.parse::<usize>().ok()? == pc).then(|| rest.split_whitespace().next().unwrap().to_string())
            })
            .unwrap_or_else(|| panic!("no line for pc {pc} in\n{listing}"))
    };
    code.iter()
        .enumerate()
        .map(|(pc, op)| {
            let debug = format!("{op:?}");
            let variant = debug.split(|c: char| !c.is_alphanumeric()).next().unwrap().to_string();
            (variant, record(pc)[0], record(pc)[1], mnemonic(pc))
        })
        .collect()
}

#[test]
fn every_instruction_is_documented_with_its_opcode_function_id_and_mnemonic() {
    let doc = bytecode_md();
    let table = numbered_rows(part(&doc, "### Instructions"));
    let functions = numbered_rows(part(&doc, "### Functions"));
    let ops = instructions();
    assert_eq!(ops.len(), 16 - 2 + Func1::ALL.len() + Func2::ALL.len());
    for (variant, opcode, func, mnemonic) in &ops {
        let row = table
            .iter()
            .find(|r| r[0] == opcode.to_string())
            .unwrap_or_else(|| panic!("docs/bytecode.md, Instructions: no row for opcode {opcode} (`{variant}`)"));
        assert!(row.contains(&format!("`{variant}`")), "opcode {opcode} is `{variant}`, the docs say {row:?}");
        if matches!(variant.as_str(), "Call1" | "Call2") {
            let documented = functions.iter().any(|r| r[..3] == [opcode.to_string(), func.to_string(), format!("`{mnemonic}`")]);
            assert!(documented, "docs/bytecode.md, Functions: no row `| {opcode} | {func} | `{mnemonic}` |`");
        } else {
            let shown = row.iter().any(|c| c.starts_with(&format!("`{mnemonic} ")) || *c == format!("`{mnemonic}`"));
            assert!(shown, "opcode {opcode} disassembles as `{mnemonic}`, the docs say {row:?}");
        }
        assert!(doc.contains(&format!("`{mnemonic}")), "`{mnemonic}` is not in docs/bytecode.md");
    }
    // and the docs list no opcode or function the code does not have
    let opcodes: BTreeSet<String> = ops.iter().map(|o| o.1.to_string()).collect();
    let documented: BTreeSet<String> = table.iter().map(|r| r[0].clone()).collect();
    assert_eq!(documented, opcodes, "the opcodes of docs/bytecode.md, Instructions");
    let calls = ops.iter().filter(|o| o.0.starts_with("Call")).count();
    assert_eq!(functions.len(), calls, "docs/bytecode.md, Functions has {} rows for {calls} functions", functions.len());
}

#[test]
fn every_section_of_the_format_is_documented_with_its_id() {
    let doc = bytecode_md();
    let rows = numbered_rows(part(&doc, "### Sections"));
    let documented: Vec<(String, String)> = rows.iter().map(|r| (r[0].clone(), r[1].clone())).collect();
    let sections: Vec<(String, String)> = SECTIONS.iter().enumerate().map(|(i, s)| ((i + 1).to_string(), format!("`{s}`"))).collect();
    assert_eq!(documented, sections, "docs/bytecode.md, Sections");
}

/// The variants of `LoadError`, read from its definition in src/bc/load.rs.
fn load_error_variants() -> BTreeSet<String> {
    let src = std::fs::read_to_string(root().join("src/bc/load.rs")).unwrap();
    let start = src.find("pub enum LoadError {").expect("LoadError is defined in src/bc/load.rs");
    let body = &src[start..];
    let body = &body[body.find('{').unwrap() + 1..body.find("\n}").unwrap()];
    // A variant starts a line at the enum's indentation (its fields may take lines of their own).
    body.lines()
        .filter_map(|l| l.strip_prefix("    "))
        .filter(|l| l.starts_with(|c: char| c.is_ascii_uppercase()))
        .map(|l| l.split(|c: char| !c.is_alphanumeric()).next().unwrap().to_string())
        .collect()
}

#[test]
fn the_verifier_table_names_every_load_error_and_no_other() {
    let variants = load_error_variants();
    assert!(variants.len() >= 30 && variants.contains("BadMagic") && variants.contains("SpanReversed"), "{variants:?}");
    let doc = bytecode_md();
    let documented: BTreeSet<String> = numbered_rows(part(&doc, "## The verifier")).iter().map(|r| r.last().unwrap().trim_matches('`').to_string()).collect();
    let missing: Vec<_> = variants.difference(&documented).collect();
    let stale: Vec<_> = documented.difference(&variants).collect();
    assert!(missing.is_empty(), "LoadError variants without a rule in docs/bytecode.md, The verifier: {missing:?}");
    assert!(stale.is_empty(), "docs/bytecode.md, The verifier names errors that LoadError does not have: {stale:?}");
}

/// A clone is the whole project: no code, test, script, doc or example reads or names the
/// workspace folder the test data was copied from. The unchanged copies keep their own text
/// (tests/data/*/NOTES.md, docs/protocols/*.md, docs/robots/nao.md, docs/thesis-errata.md), and
/// the READMEs that map the names in them to the project's folders may name it.
#[test]
fn nothing_in_the_project_reads_or_points_outside_it() {
    let outside = ["..", "shared"].join("/");
    let folders = ["corpus", "recordings", "protocols", "robots", "seed"].map(|f| ["shared", f].join("/"));
    let copies = [
        "docs/protocols/rcssservermj.md",
        "docs/protocols/simspark.md",
        "docs/robots/nao.md",
        "docs/thesis-errata.md",
        "tests/data/README.md",
        "docs/protocols/README.md",
        "docs/robots/README.md",
    ];
    let mut paths = Vec::new();
    for dir in ["src", "tests", "benches", "fuzz/fuzz_targets", "scripts", "docs", "examples", "robots", "grammar", ".ci"] {
        paths.extend(files(&root().join(dir), &["rs", "md", "toml", "xml", "step", "lalrpop", "py", "xsd", "snap", "jsonl"]));
    }
    paths.extend(["README.md", "Cargo.toml", "build.rs", ".ci/run", "scripts/setup-python", "scripts/validate-xsd"].map(|p| root().join(p)));
    let mut found = Vec::new();
    for path in &paths {
        let name = rel(path);
        if copies.contains(&name.as_str()) || (name.starts_with("tests/data/") && name.ends_with("NOTES.md")) {
            continue;
        }
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {name}: {e}"));
        let text = String::from_utf8_lossy(&bytes);
        for (i, line) in text.lines().enumerate() {
            if line.contains(&outside) || folders.iter().any(|f| line.contains(f.as_str())) {
                found.push(format!("{name}:{}: {}", i + 1, line.trim()));
            }
        }
    }
    assert!(paths.len() > 100, "too few files read: {}", paths.len());
    assert!(found.is_empty(), "{} line(s) point outside the project:\n{}", found.len(), found.join("\n"));
}

/// The library's modules and the modules each uses (`crate::x` outside test code and comments).
fn module_uses() -> std::collections::BTreeMap<String, BTreeSet<String>> {
    let src = root().join("src");
    let mut uses: std::collections::BTreeMap<String, BTreeSet<String>> = Default::default();
    for f in files(&src, &["rs"]) {
        let rel = f.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
        if rel == "main.rs" || rel == "lib.rs" || rel.starts_with("cli/") || rel.ends_with("/tests.rs") {
            continue;
        }
        let module = rel.split('/').next().unwrap().trim_end_matches(".rs").to_string();
        let text = std::fs::read_to_string(&f).unwrap();
        let code = text.find("#[cfg(test)]\nmod ").map_or(&text[..], |i| &text[..i]);
        let used = uses.entry(module.clone()).or_default();
        for line in code.lines() {
            let line = line.split("//").next().unwrap();
            let mut rest = line;
            while let Some(i) = rest.find("crate::") {
                let tail = &rest[i + "crate::".len()..];
                let name: String = tail.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                if !name.is_empty() && name != module {
                    used.insert(name);
                }
                rest = tail;
            }
        }
    }
    uses
}

/// docs/ARCHITECTURE.md's layer table: each module and the modules it may use.
fn layer_table() -> std::collections::BTreeMap<String, BTreeSet<String>> {
    let doc = std::fs::read_to_string(root().join("docs/ARCHITECTURE.md")).unwrap();
    let section = doc.split("\n## Layers\n").nth(1).expect("a Layers section").split("\n## ").next().unwrap();
    let mut table = std::collections::BTreeMap::new();
    for row in section.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let names = |cell: &str| -> BTreeSet<String> { cell.split('`').skip(1).step_by(2).map(String::from).collect() };
        let module = names(cells[1]).into_iter().next().unwrap();
        assert!(table.insert(module.clone(), names(cells[2])).is_none(), "`{module}` is in the table twice");
    }
    table
}

#[test]
fn every_module_uses_only_what_the_layer_table_allows_and_the_table_has_no_cycle() {
    let (uses, table) = (module_uses(), layer_table());
    for (module, used) in &uses {
        let allowed = table.get(module).unwrap_or_else(|| panic!("docs/ARCHITECTURE.md's layer table has no row for `{module}`"));
        let extra: Vec<&String> = used.difference(allowed).collect();
        assert!(extra.is_empty(), "`{module}` uses {extra:?}, which its row in docs/ARCHITECTURE.md's layer table does not allow");
    }
    for module in table.keys() {
        assert!(uses.contains_key(module), "the layer table names `{module}`, which is not a module of src/");
    }
    // No cycle: every module can be placed after everything it may use.
    let mut placed: BTreeSet<&String> = BTreeSet::new();
    while placed.len() < table.len() {
        let next: Vec<&String> = table.iter().filter(|(m, may)| !placed.contains(m) && may.iter().all(|u| placed.contains(u))).map(|(m, _)| m).collect();
        assert!(!next.is_empty(), "the layer table has a cycle among {:?}", table.keys().filter(|m| !placed.contains(m)).collect::<Vec<_>>());
        placed.extend(next);
    }
    // The arrows the issue named: the IR and the engine stay below the front end.
    for (module, forbidden) in [("ir", ["syntax", "lower", "vm"]), ("vm", ["syntax", "lower", "driver"])] {
        for f in forbidden {
            assert!(!uses[module].contains(f), "`{module}` uses `{f}`");
        }
    }
}

/// The code follows rustfmt.toml.
#[test]
fn the_code_is_formatted_as_rustfmt_toml_says() {
    let o = std::process::Command::new(env!("CARGO")).args(["fmt", "--check"]).current_dir(root()).output().expect("cargo fmt runs");
    assert!(o.status.success(), "the code is not formatted as rustfmt.toml says: run `cargo fmt`\n{}", String::from_utf8_lossy(&o.stdout));
}
