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

use mdlc::bc::op::{Kind, INSTRUCTIONS};
use mdlc::bc::Func;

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

/// Each instruction of the table: its variant, opcode and the first word of its disassembly
/// (for `Call1` and `Call2`, once per function, with the function's id).
fn instructions() -> Vec<(String, u8, Option<u8>, String)> {
    let mut out = Vec::new();
    for info in INSTRUCTIONS {
        let first = info.syntax.split_whitespace().next().unwrap().to_string();
        match info.variant {
            "Call1" => out.extend(Func::UNARY.iter().map(|f| (info.variant.to_string(), info.opcode, f.id().map(|i| i as u8), f.name().to_string()))),
            "Call2" => out.extend(Func::BINARY.iter().map(|f| (info.variant.to_string(), info.opcode, f.id().map(|i| i as u8), f.name().to_string()))),
            _ => out.push((info.variant.to_string(), info.opcode, None, first)),
        }
    }
    out
}

#[test]
fn every_instruction_is_documented_with_its_opcode_function_id_and_mnemonic() {
    let doc = bytecode_md();
    let table = numbered_rows(part(&doc, "### Instructions"));
    let functions = numbered_rows(part(&doc, "### Functions"));
    let ops = instructions();
    for (variant, opcode, func, mnemonic) in &ops {
        let row = table
            .iter()
            .find(|r| r[0] == opcode.to_string())
            .unwrap_or_else(|| panic!("docs/bytecode.md, Instructions: no row for opcode {opcode} (`{variant}`)"));
        assert!(row.contains(&format!("`{variant}`")), "opcode {opcode} is `{variant}`, the docs say {row:?}");
        if let Some(func) = func {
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
    let calls = ops.iter().filter(|o| o.2.is_some()).count();
    assert_eq!(functions.len(), calls, "docs/bytecode.md, Functions has {} rows for {calls} functions", functions.len());
}

/// The instruction table's operands are the ones docs/bytecode.md lists, kind for kind.
#[test]
fn every_operand_is_documented_with_its_kind() {
    let doc = bytecode_md();
    let table = numbered_rows(part(&doc, "### Instructions"));
    for info in INSTRUCTIONS {
        let row = table.iter().find(|r| r[0] == info.opcode.to_string()).unwrap();
        let operands: Vec<String> = info
            .operands
            .iter()
            .map(|o| match o.kind {
                Kind::Read => format!("{} r", o.name),
                Kind::Write => format!("{} w", o.name),
                Kind::Update => format!("{} rw", o.name),
                Kind::ReadBlock(n) => format!("{} r×{n}", o.name),
                Kind::WriteBlock(n) => format!("{} w×{n}", o.name),
                Kind::Joint => format!("{} joint", o.name),
                Kind::Func1 | Kind::Func2 => format!("{} function", o.name),
                Kind::Leg => format!("{} leg", o.name),
            })
            .collect();
        assert_eq!(row[3], operands.join(", "), "docs/bytecode.md, Instructions, opcode {} (`{}`)", info.opcode, info.variant);
    }
}

/// Every part of the body the loader names in its errors is documented, and only those.
#[test]
fn every_part_of_the_body_is_documented_in_order() {
    let doc = bytecode_md();
    let rows = numbered_rows(part(&doc, "### The body"));
    let documented: Vec<String> = rows.iter().map(|r| r[1].trim_matches('`').to_string()).collect();
    assert_eq!(documented[0], "settings", "docs/bytecode.md, The body starts with the settings");
    let src = std::fs::read_to_string(root().join("src/bc/load.rs")).unwrap();
    let named: BTreeSet<String> = ["part = \"", "part: \""]
        .iter()
        .flat_map(|p| src.match_indices(p).map(|(i, m)| src[i + m.len()..].split('"').next().unwrap().to_string()).collect::<Vec<_>>())
        .collect();
    let documented: BTreeSet<String> = documented.into_iter().chain(["header".to_string()]).collect();
    assert_eq!(documented, named, "docs/bytecode.md, The body (and the header) against the parts src/bc/load.rs names");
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
    let documented: BTreeSet<String> = numbered_rows(part(&doc, "## The verifier"))
        .iter()
        .flat_map(|r| r.last().unwrap().split(", ").map(|e| e.trim_matches('`').to_string()).collect::<Vec<_>>())
        .collect();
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
