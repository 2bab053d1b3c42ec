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
    let fixtures: BTreeSet<String> = files(&root().join("tests/fixtures"), &["xml", "step", "toml"])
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
    // The loader's files: the reader, the verifier, the errors.
    let src: String = ["mod.rs", "verify.rs", "error.rs"].iter().map(|f| std::fs::read_to_string(root().join("src/bc/load").join(f)).unwrap()).collect();
    let named: BTreeSet<String> = ["part = \"", "part: \""]
        .iter()
        .flat_map(|p| src.match_indices(p).map(|(i, m)| src[i + m.len()..].split('"').next().unwrap().to_string()).collect::<Vec<_>>())
        .collect();
    let documented: BTreeSet<String> = documented.into_iter().chain(["header".to_string()]).collect();
    assert_eq!(documented, named, "docs/bytecode.md, The body (and the header) against the parts src/bc/load/ names");
}

/// The variants of `LoadError`, read from its definition in src/bc/load/error.rs.
fn load_error_variants() -> BTreeSet<String> {
    let src = std::fs::read_to_string(root().join("src/bc/load/error.rs")).unwrap();
    let start = src.find("pub enum LoadError {").expect("LoadError is defined in src/bc/load/error.rs");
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

// ---- docs/ARCHITECTURE.md's layer table: what each module, and the binary, may use

use std::collections::BTreeMap;

/// Each module of the layer table and the modules it may use.
type Table = BTreeMap<String, BTreeSet<String>>;

/// A source file: its path (`src/vm/mod.rs`) and its code (see `code_only`).
type Source = (String, String);

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// `text` with its comments and its string and character literals blanked (every byte but a
/// line break turned to a space), so that a path in a doc comment or in a message is not read
/// as a use and every path keeps its line.
fn code_only(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = b.to_vec();
    let mut i = 0;
    while i < b.len() {
        let rest = &b[i..];
        // Where the comment or literal at `i` ends (`None`: `i` is code).
        let end = if rest.starts_with(b"//") {
            Some(i + rest.iter().position(|&c| c == b'\n').unwrap_or(rest.len()))
        } else if rest.starts_with(b"/*") {
            // Block comments nest.
            let (mut depth, mut j) = (0, i);
            while j < b.len() {
                if b[j..].starts_with(b"/*") {
                    (depth, j) = (depth + 1, j + 2);
                } else if b[j..].starts_with(b"*/") {
                    (depth, j) = (depth - 1, j + 2);
                    if depth == 0 {
                        break;
                    }
                } else {
                    j += 1;
                }
            }
            Some(j.min(b.len()))
        } else if b[i] == b'r' && (i == 0 || !is_ident(b[i - 1]) || (matches!(b[i - 1], b'b' | b'c') && (i < 2 || !is_ident(b[i - 2])))) {
            // A raw string (`r"…"`, `r#"…"#`, `br"…"`) has no escapes and ends at a quote
            // followed by as many `#` as it opened with; `r#name` is a raw identifier.
            let hashes = rest[1..].iter().take_while(|&&c| c == b'#').count();
            (rest.get(1 + hashes) == Some(&b'"')).then(|| {
                let close = format!("\"{}", "#".repeat(hashes));
                let body = 2 + hashes;
                i + body + rest[body..].windows(close.len()).position(|w| w == close.as_bytes()).map_or(rest.len() - body, |n| n + close.len())
            })
        } else if b[i] == b'"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != b'"' {
                j += if b[j] == b'\\' { 2 } else { 1 };
            }
            Some((j + 1).min(b.len()))
        } else if b[i] == b'\'' {
            // A character literal (`'x'`, `'\n'`, `'\''`), not a lifetime (`'a`).
            if rest.get(1) == Some(&b'\\') {
                Some(rest.iter().skip(3).position(|&c| c == b'\'').map_or(b.len(), |n| i + 3 + n + 1))
            } else {
                let len = text[i + 1..].chars().next().map_or(0, char::len_utf8);
                (len > 0 && rest.get(1 + len) == Some(&b'\'')).then_some(i + 2 + len)
            }
        } else {
            None
        };
        match end {
            Some(end) => {
                for c in &mut out[i..end] {
                    if *c != b'\n' {
                        *c = b' ';
                    }
                }
                i = end;
            }
            None => i += 1,
        }
    }
    String::from_utf8(out).expect("only whole characters are blanked")
}

/// Every path of `code` (see `code_only`) that starts at `root::`, spelt out once per leaf of
/// its `{…}` groups (`crate::{a::x, b::{c, d}}` gives `crate::a::x`, `crate::b::c` and
/// `crate::b::d`), each with the line of its first segment after the root.
fn paths_from(code: &str, root: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (i, _) in code.match_indices(&format!("{root}::")) {
        // `mycrate::` is another root; `$crate::` (in a macro) is this one.
        if i > 0 && is_ident(code.as_bytes()[i - 1]) {
            continue;
        }
        use_tree(code, &mut (i + root.len() + 2), root, None, &mut out);
    }
    out.into_iter().map(|(at, path)| (code[..at].matches('\n').count() + 1, path)).collect()
}

/// Reads the tree of a path after `prefix::` from `*i` into `out` (the offset of the path's
/// first segment, the path): a segment (then `::` and the rest of the tree), `*`, or a `{…}`
/// group of trees, over as many lines as it takes. `first` is the offset of the first segment
/// after the root, once read.
fn use_tree(code: &str, i: &mut usize, prefix: &str, first: Option<usize>, out: &mut Vec<(usize, String)>) {
    let b = code.as_bytes();
    let skip_space = |i: &mut usize| {
        while b.get(*i).is_some_and(u8::is_ascii_whitespace) {
            *i += 1;
        }
    };
    skip_space(i);
    if b.get(*i) == Some(&b'{') {
        *i += 1;
        loop {
            skip_space(i);
            match b.get(*i) {
                None => return,
                Some(b'}') => {
                    *i += 1;
                    return;
                }
                Some(b',') => *i += 1,
                Some(_) => {
                    let before = *i;
                    use_tree(code, i, prefix, first, out);
                    // Step over what is no path, so that the group's end is still found.
                    if *i == before {
                        *i += 1;
                    }
                }
            }
        }
    }
    let at = *i;
    let len = if b.get(at) == Some(&b'*') { 1 } else { b[at..].iter().take_while(|&&c| is_ident(c)).count() };
    if len == 0 {
        // `crate::a::f::<T>`: the path ends at the last segment read.
        if let Some(first) = first {
            out.push((first, prefix.to_string()));
        }
        return;
    }
    *i += len;
    let first = first.unwrap_or(at);
    // `crate::a::{self, x}`: `self` is `crate::a` itself.
    let path = if &code[at..*i] == "self" && first != at { prefix.to_string() } else { format!("{prefix}::{}", &code[at..*i]) };
    if code[*i..].starts_with("::") {
        *i += 2;
        use_tree(code, i, &path, Some(first), out);
    } else {
        out.push((first, path));
        // `a as b`: the new name is no path.
        let mut j = *i;
        skip_space(&mut j);
        if code[j..].starts_with("as") && b.get(j + 2).is_some_and(u8::is_ascii_whitespace) {
            j += 2;
            skip_space(&mut j);
            *i = j + b[j..].iter().take_while(|&&c| is_ident(c)).count();
        }
    }
}

/// The module a path names (`crate::vm::Engine` names `vm`).
fn first_segment(path: &str) -> &str {
    path.split("::").nth(1).unwrap_or_default()
}

/// The library module a source file belongs to: `src/vm.rs`, `src/vm/mod.rs` and every file
/// under `src/vm/` belong to `vm`.
fn module_of(file: &str) -> &str {
    let rel = file.strip_prefix("src/").unwrap_or(file);
    rel.split('/').next().unwrap_or_default().trim_end_matches(".rs")
}

/// The sources of the library and of the binary (`src/main.rs`, `src/cli/`): each file's path
/// and its code outside test code (the first `#[cfg(test)]` module on, and `tests.rs` files),
/// comments and literals blanked. `src/lib.rs` only declares the modules.
fn sources() -> (Vec<Source>, Vec<Source>) {
    let (mut library, mut binary) = (Vec::new(), Vec::new());
    for f in files(&root().join("src"), &["rs"]) {
        let file = rel(&f);
        if file == "src/lib.rs" || file.ends_with("/tests.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        let code = code_only(text.find("#[cfg(test)]\nmod ").map_or(&text[..], |i| &text[..i]));
        if file == "src/main.rs" || file == "src/cli.rs" || file.starts_with("src/cli/") {
            binary.push((file, code));
        } else {
            library.push((file, code));
        }
    }
    library.sort();
    binary.sort();
    (library, binary)
}

/// The library's modules and the modules each uses (its `crate::` paths to other modules).
fn module_uses(library: &[Source]) -> Table {
    let mut uses = Table::new();
    for (file, code) in library {
        let module = module_of(file);
        let used = uses.entry(module.to_string()).or_default();
        used.extend(paths_from(code, "crate").iter().map(|(_, path)| first_segment(path)).filter(|&u| u != module).map(String::from));
    }
    uses
}

/// Where the library's `files` (path, code) break the layer `table`: a module without a row,
/// and each `crate::` path to a module its row does not allow (file, line and path).
fn library_breaches(files: &[Source], table: &Table) -> Vec<String> {
    let mut out = Vec::new();
    let mut unlisted = BTreeSet::new();
    for (file, code) in files {
        let module = module_of(file);
        let Some(allowed) = table.get(module) else {
            if unlisted.insert(module) {
                out.push(format!("{file}: the module `{module}` has no row in docs/ARCHITECTURE.md's layer table"));
            }
            continue;
        };
        for (line, path) in paths_from(code, "crate") {
            let used = first_segment(&path);
            if used != module && !allowed.contains(used) {
                out.push(format!("{file}:{line}: `{path}`: the row of `{module}` does not allow `{used}`"));
            }
        }
    }
    out
}

/// Where the binary's `files` break the layer `table`. The binary may use every module, but
/// each `mdlc::` path must name a module with a row, and a `crate::` path must not reach one
/// of the `library` modules through the binary's own root (`crate::` there is `cli` and the
/// items of src/main.rs), where the first check would not see it.
fn binary_breaches(files: &[Source], library: &BTreeSet<String>, table: &Table) -> Vec<String> {
    let mut out = Vec::new();
    for (file, code) in files {
        for (line, path) in paths_from(code, "mdlc") {
            let used = first_segment(&path);
            if !table.contains_key(used) {
                out.push(format!("{file}:{line}: `{path}`: `{used}` has no row in docs/ARCHITECTURE.md's layer table"));
            }
        }
        for (line, path) in paths_from(code, "crate") {
            let used = first_segment(&path);
            if library.contains(used) {
                out.push(format!("{file}:{line}: `{path}`: the binary reaches the library's `{used}` through its own root, not as `mdlc::{used}`"));
            }
        }
    }
    out
}

/// docs/ARCHITECTURE.md's layer table: each module and the modules it may use.
fn layer_table() -> Table {
    let doc = std::fs::read_to_string(root().join("docs/ARCHITECTURE.md")).unwrap();
    let section = doc.split("\n## Layers\n").nth(1).expect("a Layers section").split("\n## ").next().unwrap();
    let mut table = Table::new();
    for row in section.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let names = |cell: &str| -> BTreeSet<String> { cell.split('`').skip(1).step_by(2).map(String::from).collect() };
        let module = names(cells[1]).into_iter().next().unwrap();
        assert!(table.insert(module.clone(), names(cells[2])).is_none(), "`{module}` is in the table twice");
    }
    table
}

fn names<const N: usize>(names: [&str; N]) -> BTreeSet<String> {
    names.into_iter().map(String::from).collect()
}

/// The reader of paths finds each leaf of a group, over lines, and nothing in comments or
/// literals or under another root.
#[test]
fn the_path_reader_reads_every_path_of_a_group_and_no_comment_or_literal() {
    let firsts = |src: &str| -> BTreeSet<String> { paths_from(&code_only(src), "crate").iter().map(|(_, p)| first_segment(p).to_string()).collect() };
    assert_eq!(firsts("use crate::{a, b::c};"), names(["a", "b"]));
    assert_eq!(firsts("use crate::a;\nfn f() { crate::b::g(); }"), names(["a", "b"]));
    let src = "use crate::{\n    a::x, // crate::comment\n    b::{self, c, d as e}, f,\n};\n\
               fn g<'t>(s: &'t str) { mycrate::h(); crate::i::j::<u8>(\"crate::text\", '\"', r#\"crate::raw\"#, 'k'); }\n\
               /* crate::block /* nested */ crate::still_comment */ use crate::l::*;\n";
    let expected = [(2, "crate::a::x"), (3, "crate::b"), (3, "crate::b::c"), (3, "crate::b::d"), (3, "crate::f"), (5, "crate::i::j"), (6, "crate::l::*")];
    assert_eq!(paths_from(&code_only(src), "crate"), expected.map(|(l, p)| (l, p.to_string())));
    assert_eq!(
        paths_from(&code_only("use mdlc::{vm::Engine, robot};"), "mdlc"),
        [(1, "mdlc::vm::Engine"), (1, "mdlc::robot")].map(|(l, p)| (l, p.to_string()))
    );
}

/// Each check of the layer table fails, with the file, the line and the path, on what it
/// forbids, and a module that is a directory is one module.
#[test]
fn the_layer_checks_fail_on_what_the_table_does_not_allow() {
    let table: Table = [("a", names([])), ("b", names(["a"]))].map(|(m, may)| (m.to_string(), may)).into_iter().collect();
    let file = |name: &str, src: &str| (name.to_string(), code_only(src));
    let library = [
        file("src/a.rs", "// crate::b is in a comment\nuse crate::{\n    a::x,\n    b::y,\n};"),
        file("src/b/mod.rs", "use crate::{a, b::z};"),
        file("src/b/z.rs", "use crate::b::y;"),
        file("src/c.rs", "use crate::a;"),
    ];
    let expected =
        ["src/a.rs:4: `crate::b::y`: the row of `a` does not allow `b`", "src/c.rs: the module `c` has no row in docs/ARCHITECTURE.md's layer table"];
    assert_eq!(library_breaches(&library, &table), expected);
    assert_eq!(module_uses(&library), [("a", names(["b"])), ("b", names(["a"])), ("c", names(["a"]))].map(|(m, u)| (m.to_string(), u)).into_iter().collect());
    let binary = [
        file("src/main.rs", "mod cli;\nuse mdlc::{a, c::X};\nfn main() { crate::cli::run(crate::Args::parse()) }"),
        file("src/cli/run.rs", "pub fn run() { crate::b::y(); mdlc::b::z() }"),
    ];
    let expected = [
        "src/main.rs:2: `mdlc::c::X`: `c` has no row in docs/ARCHITECTURE.md's layer table",
        "src/cli/run.rs:1: `crate::b::y`: the binary reaches the library's `b` through its own root, not as `mdlc::b`",
    ];
    assert_eq!(binary_breaches(&binary, &names(["a", "b", "c"]), &table), expected);
}

#[test]
fn every_module_uses_only_what_the_layer_table_allows_and_the_table_has_no_cycle() {
    let ((library, _), table) = (sources(), layer_table());
    let uses = module_uses(&library);
    let arrows: usize = uses.values().map(BTreeSet::len).sum();
    assert!(library.len() > 50 && arrows > 30, "read only {} files of the library, with {arrows} uses of one module by another", library.len());
    let breaches = library_breaches(&library, &table);
    assert!(breaches.is_empty(), "{} breach(es) of docs/ARCHITECTURE.md's layer table:\n{}", breaches.len(), breaches.join("\n"));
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

/// The binary may use every module, through `mdlc::` paths to modules of the layer table.
#[test]
fn the_binary_uses_the_library_as_mdlc_and_only_modules_of_the_layer_table() {
    let ((library, binary), table) = (sources(), layer_table());
    let modules: BTreeSet<String> = library.iter().map(|(file, _)| module_of(file).to_string()).chain(table.keys().cloned()).collect();
    let used = binary.iter().map(|(_, code)| paths_from(code, "mdlc").len()).sum::<usize>();
    assert!(binary.len() > 5 && used > 50, "read only {} files of the binary, with {used} `mdlc::` paths", binary.len());
    let breaches = binary_breaches(&binary, &modules, &table);
    assert!(breaches.is_empty(), "{} breach(es) of docs/ARCHITECTURE.md's layer table by the binary:\n{}", breaches.len(), breaches.join("\n"));
}

/// The code follows rustfmt.toml.
#[test]
fn the_code_is_formatted_as_rustfmt_toml_says() {
    let o = std::process::Command::new(env!("CARGO")).args(["fmt", "--check"]).current_dir(root()).output().expect("cargo fmt runs");
    assert!(o.status.success(), "the code is not formatted as rustfmt.toml says: run `cargo fmt`\n{}", String::from_utf8_lossy(&o.stdout));
}

/// Every file the README's commands name is in the project (or is one the commands make).
#[test]
fn the_readmes_commands_name_files_that_exist() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let made = ["kick_left.xml", "kick.mdlb", "side.xml", "kick.svg", "e2.svg", "k1.svg", "wave.svg"];
    let mut missing = Vec::new();
    for line in readme.lines().filter(|l| l.starts_with("mdlc ") || l.starts_with("    --")) {
        for word in line.split_whitespace().take_while(|w| *w != "#") {
            let path = word.trim_matches(|c| c == '`' || c == '\'' || c == '"');
            let named = [".xml", ".step", ".toml", ".mdlb"].iter().any(|e| path.ends_with(e));
            if named && !made.contains(&path) && !root().join(path).exists() {
                missing.push(format!("{path} (in `{line}`)"));
            }
        }
    }
    assert!(missing.is_empty(), "README.md names files that do not exist: {missing:?}");
}
