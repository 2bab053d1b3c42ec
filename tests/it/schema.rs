//! docs/schema/*.xsd: every XML example, every FCPCodebase corpus file and every XML pass fixture
//! validates against the schema of its language (with the Python `xmlschema` package of the project's environment, scripts/validate-xsd), and obviously wrong structure
//! does not.

use crate::support::*;
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

fn schema(name: &str) -> PathBuf {
    root().join("docs/schema").join(name)
}

/// The schema of a file's language, told by the root's `type` as mdlc does.
fn schema_for(src: &str) -> PathBuf {
    let (root, _) = mdlc::syntax::xml::parse(src);
    match root.as_ref().and_then(|r| r.attr("type")).map(|a| a.value.text.trim().to_string()).as_deref() {
        Some("fourier") => schema("fourier.xsd"),
        Some("slot") => schema("slot.xsd"),
        Some("odw") => schema("odw.xsd"),
        _ => schema("fcp.xsd"),
    }
}

/// The document with the NAO entity names declared, which mdlc builds in: in a new DOCTYPE after
/// the XML declaration, or at the end of the file's own internal subset (so that the file's own
/// declarations, coming first, win).
fn with_nao_entities(src: &str) -> String {
    let src = src.strip_prefix('\u{feff}').unwrap_or(src);
    // The entities mdlc builds in are the NAO's joint names, by id (docs/language.md; the robot
    // tests pin them to the seed's list).
    let decls: String = nao().joints.iter().map(|j| format!("<!ENTITY {} \"{:2}\">", j.name, j.id)).collect();
    let Some(doctype) = src.find("<!DOCTYPE") else {
        let at = if src.starts_with("<?xml") { src.find("?>").map_or(0, |i| i + 2) } else { 0 };
        return format!("{}<!DOCTYPE behavior [{decls}]>{}", &src[..at], &src[at..]);
    };
    let rest = &src[doctype..];
    let open = rest.find('[').filter(|&i| rest.find('>').is_none_or(|gt| i < gt));
    match open {
        Some(open) => {
            let close = rest[open..]
                .match_indices(']')
                .map(|(i, _)| open + i)
                .find(|&i| rest[i + 1..].trim_start().starts_with('>'))
                .expect("the DOCTYPE's internal subset is closed");
            format!("{}{decls}{}", &src[..doctype + close], &src[doctype + close..])
        }
        None => {
            let gt = rest.find('>').expect("the DOCTYPE is closed");
            format!("{} [{decls}]{}", &src[..doctype + gt], &src[doctype + gt..])
        }
    }
}

/// Validates each `(xsd, doc)` with the Python `xmlschema` package of the project's environment
/// (scripts/validate-xsd); per document, the validator's reasons when it is not valid.
fn validate(cases: &[(PathBuf, String)]) -> Vec<Result<(), String>> {
    let python = python_env().join("bin/python");
    let input: Vec<serde_json::Value> = cases.iter().map(|(xsd, doc)| serde_json::json!({"schema": xsd.to_string_lossy(), "doc": doc})).collect();
    let mut child = Command::new(&python)
        .arg(root().join("scripts/validate-xsd"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python.display()));
    let json = serde_json::to_vec(&input).expect("the cases serialise");
    child.stdin.take().expect("stdin is piped").write_all(&json).expect("the validator reads the cases");
    let out = child.wait_with_output().expect("the validator runs");
    assert!(out.status.success(), "scripts/validate-xsd failed: {}", String::from_utf8_lossy(&out.stderr));
    let results: Vec<Option<String>> = serde_json::from_slice(&out.stdout).expect("the validator writes a JSON array");
    assert_eq!(results.len(), cases.len(), "one result per document");
    results.into_iter().map(|r| r.map_or(Ok(()), Err)).collect()
}

#[test]
fn every_xml_example_corpus_file_and_pass_fixture_validates_against_its_schema() {
    let examples = files(&root().join("examples"), &["xml"]);
    let fcp = files(&corpus(), &["xml"]);
    let fixtures: Vec<PathBuf> = files(&root().join("tests/fixtures"), &["xml"]).into_iter().filter(|p| rel(p).contains("/pass/")).collect();
    assert!(examples.len() >= 6 && fcp.len() >= 19 && fixtures.len() >= 15, "too few files found");
    let paths: Vec<&PathBuf> = examples.iter().chain(&fcp).chain(&fixtures).collect();
    let cases: Vec<(PathBuf, String)> = paths
        .iter()
        .map(|path| {
            let src = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
            (schema_for(&src), with_nao_entities(&src))
        })
        .collect();
    let mut failures = Vec::new();
    for ((path, (xsd, _)), result) in paths.iter().zip(&cases).zip(validate(&cases)) {
        if let Err(report) = result {
            failures.push(format!("{} against {}:\n{report}", rel(path), rel(xsd)));
        }
    }
    assert!(failures.is_empty(), "{} file(s) do not validate:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn each_schema_rejects_obviously_wrong_structure() {
    let slot = |body: &str| format!(r#"<behavior name="b" type="slot">{body}</behavior>"#);
    let fourier = |body: &str| format!(r#"<behavior name="b" type="fourier">{body}</behavior>"#);
    let fcp = |body: &str| format!(r#"<behavior description="d" auto_head="0">{body}</behavior>"#);
    let cases = [
        ("slot.xsd", slot(r#"<slot name="s"><move id="8" angle="-60"/></slot>"#), "a slot without `delta`"),
        ("slot.xsd", slot(r#"<slot delta="200"><move id="8"/></slot>"#), "a move without `angle`"),
        ("slot.xsd", slot(r#"<slot delta="200"><move angle="-60"/></slot>"#), "a move without `id`"),
        ("slot.xsd", slot(r#"<slot delta="200"><move id="8" angle="-60" angel="3"/></slot>"#), "an unknown attribute"),
        ("slot.xsd", slot(r#"<slot delta="200"><mov id="8" angle="-60"/></slot>"#), "an unknown element"),
        ("slot.xsd", slot(r#"<slot delta="200"><move id="8" angle="-60">bend</move></slot>"#), "text in a move"),
        ("slot.xsd", slot(r#"<slot delta="200"><move id="8" angle="-60°"/></slot>"#), "a degree sign in an expression"),
        ("slot.xsd", slot(r#"<slot delta="200"><move id="8" angle="  "/></slot>"#), "a blank expression"),
        ("slot.xsd", slot(r#"<slot delta="200"><move id="L Knee" angle="-60"/></slot>"#), "a joint name with a blank"),
        ("slot.xsd", slot(r#"<param name="2x" value="1"/><slot delta="200"/>"#), "a parameter name starting with a digit"),
        ("slot.xsd", slot(r#"<slot delta="200"/><param name="x" value="1"/>"#), "a parameter after the slots"),
        ("slot.xsd", slot(""), "no slot"),
        ("slot.xsd", r#"<behavior type="slots"><slot delta="200"/></behavior>"#.to_string(), "an unknown type"),
        ("slot.xsd", fourier(r#"<fourier joint="8"><sine amplitude="1" period="1"/></fourier>"#), "a Fourier file"),
        ("fourier.xsd", fourier(r#"<fourier joint="8"><sine amplitude="1"/></fourier>"#), "a sine without `period`"),
        ("fourier.xsd", fourier(r#"<fourier joint="8"><sine period="1"/></fourier>"#), "a sine without `amplitude`"),
        ("fourier.xsd", fourier(r#"<fourier joint="8"/>"#), "an oscillator without terms"),
        ("fourier.xsd", fourier(r#"<fourier joint="8"><sine amplitude="1" period="1"/><delta>1</delta></fourier>"#), "`<delta>` after the terms"),
        ("fourier.xsd", fourier(r#"<delta>1</delta><delta>2</delta><fourier joint="8"><sine amplitude="1" period="1"/></fourier>"#), "two deltas"),
        ("fourier.xsd", fourier(r#"<slot delta="200"/>"#), "a slot in a Fourier file"),
        ("fourier.xsd", slot(r#"<slot delta="200"/>"#), "a slot file"),
        ("fcp.xsd", r#"<behavior description="d"><slot delta="0.2"/></behavior>"#.to_string(), "no `auto_head`"),
        ("fcp.xsd", r#"<behavior description="d" auto_head="true"><slot delta="0.2"/></behavior>"#.to_string(), "`auto_head` not 0 or 1"),
        ("fcp.xsd", fcp(r#"<slot delta="0.2"><move id="24" angle="10"/></slot>"#), "an FCP id beyond 23"),
        ("fcp.xsd", fcp(r#"<slot delta="0.2"><move id="8" angle="10" kp="2"/></slot>"#), "a gain in the FCP dialect"),
        ("fcp.xsd", fcp(r#"<slot delta="0.2"><move id="8" angle="-60 + 5"/></slot>"#), "an expression the FCP runtime cannot read"),
        ("fcp.xsd", fcp(r#"<slot><move id="8" angle="10"/></slot>"#), "a slot without `delta`"),
        ("fcp.xsd", slot(r#"<slot delta="200"><move id="8" angle="-60"/></slot>"#), "a seed slot file"),
    ];
    let docs: Vec<(PathBuf, String)> = cases.iter().map(|(xsd, doc, _)| (schema(xsd), doc.clone())).collect();
    let mut accepted = Vec::new();
    for ((xsd, doc, why), result) in cases.iter().zip(validate(&docs)) {
        if result.is_ok() {
            accepted.push(format!("{xsd} accepts {why}: {doc}"));
        }
    }
    assert!(accepted.is_empty(), "{} wrong document(s) accepted:\n{}", accepted.len(), accepted.join("\n"));
}

#[test]
fn the_nao_entities_are_declared_where_a_file_has_no_dtd_and_added_to_its_own() {
    let plain = with_nao_entities(r#"<?xml version="1.0"?><behavior/>"#);
    assert!(plain.starts_with(r#"<?xml version="1.0"?><!DOCTYPE behavior [<!ENTITY Head1 " 0">"#), "{plain}");
    assert!(plain.ends_with(r#"<!ENTITY RElbow "21">]><behavior/>"#), "{plain}");
    let own = with_nao_entities(r#"<!DOCTYPE b [ <!ENTITY LKnee " 9"> ]><b/>"#);
    assert!(own.starts_with(r#"<!DOCTYPE b [ <!ENTITY LKnee " 9"> <!ENTITY Head1"#), "{own}");
    assert!(own.ends_with(r#"<!ENTITY RElbow "21">]><b/>"#), "{own}");
    let bare = with_nao_entities("<!DOCTYPE b><b/>");
    assert!(bare.starts_with("<!DOCTYPE b [<!ENTITY Head1") && bare.ends_with("\"21\">]><b/>"), "{bare}");
}

/// docs/schema/ROBOT.ent as `mdlc robot ROBOT --entities` writes it.
#[test]
fn the_shipped_entity_files_are_what_mdlc_writes() {
    for name in ["nao", "t1", "k1"] {
        let shipped = std::fs::read_to_string(schema(&format!("{name}.ent"))).expect("docs/schema/ROBOT.ent");
        let robot = mdlc::robot::Robot::builtin(name).expect("built in");
        assert_eq!(shipped, robot.entities(), "docs/schema/{name}.ent is stale: mdlc robot {name} --entities > docs/schema/{name}.ent");
    }
}

/// `xmllint` (libxml2, what XML editors are built on; Debian's libxml2-utils, installed by
/// scripts/setup-editors) validates every XML example against its schema, its joint entities read
/// from the entity file its DOCTYPE names; without that DOCTYPE it cannot (an undefined entity).
#[test]
fn xmllint_validates_every_example_through_the_entity_file_its_doctype_names() {
    crate::editor::editors();
    let lint = |file: &std::path::Path, xsd: &std::path::Path| {
        Command::new("xmllint").args(["--noout", "--loaddtd", "--noent", "--schema"]).arg(xsd).arg(file).output().expect("xmllint runs")
    };
    let examples = files(&root().join("examples"), &["xml"]);
    assert!(examples.len() >= 30, "{}", examples.len());
    for file in &examples {
        let src = std::fs::read_to_string(file).expect("readable");
        let out = lint(file, &schema_for(&src));
        assert!(out.status.success(), "{}: {}", file.display(), String::from_utf8_lossy(&out.stderr));
    }
    // The kick without its DOCTYPE: xmllint knows no `&LThigh1;`.
    let kick = std::fs::read_to_string(root().join("examples/nao/kick.xml")).unwrap();
    assert!(kick.contains("<!DOCTYPE behavior SYSTEM \"../../docs/schema/nao.ent\">"));
    let bare = std::env::temp_dir().join(format!("mdlc-schema-{}-kick.xml", std::process::id()));
    std::fs::write(&bare, kick.replace("<!DOCTYPE behavior SYSTEM \"../../docs/schema/nao.ent\">\n", "")).unwrap();
    let out = lint(&bare, &schema("slot.xsd"));
    let _ = std::fs::remove_file(&bare);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("Entity 'LThigh1' not defined"), "{}", String::from_utf8_lossy(&out.stderr));
}
