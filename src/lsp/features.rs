//! What the language server answers about a document: diagnostics, hover, completion, go to
//! definition, quick fixes and the outline. Each takes a [`Document`] and editor positions and
//! gives `lsp_types` values; nothing here does I/O.

use super::doc::Document;
use super::find::{self, Item};
use crate::diag::{Diag, Severity};
use crate::ir::Func;
use crate::robot::Joint;
use crate::syntax::ast::{File, Sequence};
use crate::syntax::xml::schema;
use lsp_types as lsp;

/// The document's diagnostics, as `mdlc check` gives them: code, message, primary span, help,
/// and the other labels as related places.
pub fn diagnostics(doc: &Document, uri: &lsp::Uri) -> Vec<lsp::Diagnostic> {
    doc.checked.diags.iter().map(|d| diagnostic(doc, uri, d)).collect()
}

fn diagnostic(doc: &Document, uri: &lsp::Uri, d: &Diag) -> lsp::Diagnostic {
    let mut message = d.message.clone();
    let primary = &d.labels[0].message;
    if !primary.is_empty() {
        message.push_str(&format!(": {primary}"));
    }
    if let Some(help) = &d.help {
        message.push_str(&format!("\nhelp: {help}"));
    }
    let related: Vec<lsp::DiagnosticRelatedInformation> = d.labels[1..]
        .iter()
        .map(|l| lsp::DiagnosticRelatedInformation { location: lsp::Location { uri: uri.clone(), range: doc.range(l.span) }, message: l.message.clone() })
        .collect();
    lsp::Diagnostic {
        range: doc.range(d.span()),
        severity: Some(match d.severity {
            Severity::Error => lsp::DiagnosticSeverity::ERROR,
            Severity::Warning => lsp::DiagnosticSeverity::WARNING,
        }),
        code: Some(lsp::NumberOrString::String(d.code.to_string())),
        source: Some("mdlc".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..lsp::Diagnostic::default()
    }
}

fn markdown(value: String) -> lsp::Hover {
    lsp::Hover { contents: lsp::HoverContents::Markup(lsp::MarkupContent { kind: lsp::MarkupKind::Markdown, value }), range: None }
}

/// What the name under the cursor is: a joint's id, range, speed and mirror; a sensor's unit and
/// range; a parameter's value and range; a function's arguments; a diagnostic code's entry.
pub fn hover(doc: &Document, at: lsp::Position) -> Option<lsp::Hover> {
    let offset = doc.offset(at);
    let robot = &doc.robot;
    if let Some((span, item)) = doc.checked.file.as_ref().and_then(|f| find::at(f, offset)) {
        let text = match item {
            Item::Joint { name, id, .. } => {
                let joint = match (&name, id) {
                    (Some(n), _) => robot.joint_by_name(n),
                    (None, Some(id)) => robot.joints.get(id as usize),
                    (None, None) => None,
                }?;
                joint_text(robot, joint)
            }
            Item::Var(name) => var_text(doc, &name)?,
            Item::Param(name) => param_text(doc, &name)?,
            Item::Function(name) => {
                let f = Func::from_name(&name)?;
                format!("**{}** — a function of {} argument{} (docs/language.md, ArithExpression)", f.name(), f.arity(), if f.arity() == 1 { "" } else { "s" })
            }
        };
        return Some(lsp::Hover { range: Some(doc.range(span)), ..markdown(text) });
    }
    // A diagnostic code, as in `<!-- mdlc: allow(joint_limit) -->`.
    let (start, end) = word_at(&doc.text, offset, |c| c.is_ascii_alphanumeric() || c == '_' || c == ':');
    let word = &doc.text[start..end];
    let code = crate::lint::code(word).ok()?;
    let entry = crate::explain::entry(code)?;
    Some(lsp::Hover { range: Some(doc.range(crate::span::Span::new(start, end))), ..markdown(entry.to_string()) })
}

fn joint_text(robot: &crate::robot::Robot, j: &Joint) -> String {
    let mirror = robot.joints.get(j.mirror as usize).map_or_else(String::new, |m| {
        if m.id == j.id {
            "; its own mirror".to_string()
        } else {
            format!("; mirror `{}`{}", m.name, if j.mirror_sign < 0.0 { ", sign turned" } else { "" })
        }
    });
    let fcp = j.fcp_id.map_or_else(String::new, |id| format!(", FCP id {id}"));
    format!(
        "**{}** — joint {} of `{}`\n\nrange {}° to {}°, at most {}°/s{mirror}\n\nperceptor `{}`, effector `{}`{fcp}",
        j.name, j.id, robot.name, j.min, j.max, j.max_speed, j.perceptor, j.effector
    )
}

fn var_text(doc: &Document, name: &str) -> Option<String> {
    let robot = &doc.robot;
    if name == crate::vocab::TIME {
        return Some("**t** — the time since the phase started, s".into());
    }
    if let Some(j) = name.strip_prefix(crate::vocab::JOINT_PREFIX).and_then(|n| robot.joint_by_name(n)) {
        return Some(format!("**{name}** — the measured angle of `{}`, °\n\n{}", j.name, joint_text(robot, j)));
    }
    let s = robot.sensors.iter().find(|s| s.name == name)?;
    Some(format!("**{}** — a sensor of `{}`, {} (from {} to {})\n\n{}", s.name, robot.name, s.unit, s.min, s.max, s.doc))
}

fn param_text(doc: &Document, name: &str) -> Option<String> {
    let p = doc.checked.motion.as_ref()?.params.iter().find(|p| p.name == name)?;
    let value = p.value.map_or_else(|| "no value (give one with --param)".to_string(), |v| format!("= {v}"));
    let range = p.range.map_or_else(String::new, |(lo, hi)| format!(", range {lo} to {hi}"));
    Some(format!("**${name}** {value}{range}"))
}

/// The bytes around `offset` that `word` accepts.
fn word_at(text: &str, offset: usize, word: impl Fn(char) -> bool) -> (usize, usize) {
    let offset = offset.min(text.len());
    let start = text[..offset].char_indices().rev().take_while(|&(_, c)| word(c)).last().map_or(offset, |(i, _)| i);
    let end = text[offset..].char_indices().find(|&(_, c)| !word(c)).map_or(text.len(), |(i, _)| offset + i);
    (start, end)
}

/// The elements of the XML languages and their attributes, from the readers' own lists (the
/// root's: both dialects').
const ELEMENTS: &[(&str, &[&[&str]])] = &[
    ("behavior", &[&schema::ROOT, &schema::FCP_ROOT]),
    ("param", &[&schema::PARAM]),
    ("slot", &[&schema::SLOT]),
    ("move", &[&schema::MOVE]),
    ("fourier", &[&schema::FOURIER]),
    ("sine", &[&schema::SINE]),
    ("delta", &[]),
    ("walk", &[&schema::WALK]),
];

/// The attributes of `element`, each once.
fn attributes(element: &str) -> Vec<&'static str> {
    let mut all: Vec<&str> = Vec::new();
    for &a in ELEMENTS.iter().filter(|(e, _)| *e == element).flat_map(|(_, lists)| lists.iter().copied().flatten()) {
        if !all.contains(&a) {
            all.push(a);
        }
    }
    all
}

/// The elements `parent` holds (`None`: the file, which holds the root), in a behavior of type
/// `kind` (`slot`, `fourier`, `odw`; none: FCP's slot dialect), as the readers take them.
fn children(parent: Option<&str>, kind: Option<&str>) -> &'static [&'static str] {
    match (parent, kind) {
        (None, _) => &["behavior"],
        (Some("behavior"), Some("fourier")) => &schema::FOURIER_BEHAVIOR_HOLDS,
        (Some("behavior"), Some("odw")) => &schema::ODW_BEHAVIOR_HOLDS,
        (Some("behavior"), _) => &schema::SLOT_BEHAVIOR_HOLDS,
        (Some("slot"), _) => &schema::SLOT_HOLDS,
        (Some("fourier"), _) => &schema::FOURIER_HOLDS,
        _ => &[],
    }
}

/// The element open at the end of `before`, and the root's `type`: start and end tags counted,
/// comments, declarations and empty elements skipped.
fn open_element(before: &str) -> (Option<String>, Option<String>) {
    let mut stack: Vec<String> = Vec::new();
    let mut kind = None;
    let mut rest = before;
    while let Some(i) = rest.find('<') {
        rest = &rest[i..];
        if rest.starts_with("<!--") {
            let Some(end) = rest.find("-->") else { break };
            rest = &rest[end + 3..];
            continue;
        }
        let Some(end) = rest.find('>') else { break };
        let tag = &rest[1..end];
        rest = &rest[end + 1..];
        if tag.starts_with('!') || tag.starts_with('?') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            if stack.last().is_some_and(|open| open == name.trim()) {
                stack.pop();
            }
            continue;
        }
        let name: String = tag.chars().take_while(|c| !c.is_whitespace() && *c != '/').collect();
        if stack.is_empty() {
            kind = tag.split_once("type=\"").and_then(|(_, r)| r.split_once('"')).map(|(t, _)| t.to_string());
        }
        if !tag.ends_with('/') {
            stack.push(name);
        }
    }
    (stack.pop(), kind)
}

/// Attributes whose value names a joint.
const JOINT_ATTRIBUTES: &[&str] = &["id", "joint"];
/// Attributes whose value is a word, not an expression (every other one is an ArithExpression).
const WORD_ATTRIBUTES: &[&str] = &["name", "type", "robot", "mirror", "auto_head", "description", "lead"];

/// Completion where the cursor is: joint entities after `&`, joint names in an `id` or `joint`
/// value, element names after `<`, attribute names in a tag, and in an expression (an
/// attribute's value, or a step script's line) the variables, functions and parameters.
pub fn complete(doc: &Document, at: lsp::Position) -> Vec<lsp::CompletionItem> {
    let offset = doc.offset(at);
    let text = &doc.text[..offset];
    let robot = &doc.robot;
    let (start, _) = word_at(&doc.text, offset, |c| c.is_ascii_alphanumeric() || c == '_' || c == '.');
    let typed = &doc.text[start..offset];
    let edit = |label: String, insert: String, kind: lsp::CompletionItemKind, detail: String| lsp::CompletionItem {
        label,
        kind: Some(kind),
        detail: Some(detail),
        text_edit: Some(lsp::CompletionTextEdit::Edit(lsp::TextEdit { range: doc.range(crate::span::Span::new(start, offset)), new_text: insert })),
        ..lsp::CompletionItem::default()
    };
    let joints = |entity: bool| -> Vec<lsp::CompletionItem> {
        robot
            .joints
            .iter()
            .filter(|j| j.name.starts_with(typed))
            .map(|j| {
                let insert = if entity && !doc.text[offset..].starts_with(';') { format!("{};", j.name) } else { j.name.clone() };
                edit(j.name.clone(), insert, lsp::CompletionItemKind::FIELD, format!("joint {}: {}° to {}°", j.id, j.min, j.max))
            })
            .collect()
    };
    let before = &text[..start];
    if before.ends_with('&') {
        return joints(true);
    }
    if before.ends_with('$') {
        return declared_params(doc)
            .into_iter()
            .filter(|(name, _)| name.starts_with(typed))
            .map(|(name, value)| edit(name.clone(), name, lsp::CompletionItemKind::VARIABLE, value.map_or_else(String::new, |v| format!("= {v}"))))
            .collect();
    }
    let xml = doc.checked.file.as_ref().map_or_else(|| doc.text.trim_start().starts_with('<'), |f| !matches!(f, File::Step(_)));
    if xml {
        match xml_context(before) {
            XmlContext::ElementName => {
                let (parent, kind) = open_element(&before[..before.rfind('<').unwrap_or(0)]);
                return children(parent.as_deref(), kind.as_deref())
                    .iter()
                    .filter(|e| e.starts_with(typed))
                    .map(|e| {
                        edit(e.to_string(), e.to_string(), lsp::CompletionItemKind::CLASS, format!("element of <{}>", parent.as_deref().unwrap_or("the file")))
                    })
                    .collect();
            }
            XmlContext::AttributeName(element) => {
                return attributes(&element)
                    .iter()
                    .filter(|a| a.starts_with(typed))
                    .map(|a| edit(a.to_string(), format!("{a}=\"\""), lsp::CompletionItemKind::PROPERTY, format!("attribute of <{element}>")))
                    .collect();
            }
            XmlContext::Value(attribute) if JOINT_ATTRIBUTES.contains(&attribute.as_str()) => return joints(false),
            XmlContext::Value(attribute) if WORD_ATTRIBUTES.contains(&attribute.as_str()) => return Vec::new(),
            XmlContext::Value(_) => {}
            XmlContext::Other => return Vec::new(),
        }
    }
    // An expression: variables, functions, `pi`.
    let mut items = Vec::new();
    let mut add = |name: String, kind: lsp::CompletionItemKind, detail: String| {
        if name.starts_with(typed) {
            items.push(edit(name.clone(), name, kind, detail));
        }
    };
    add(crate::vocab::TIME.into(), lsp::CompletionItemKind::VARIABLE, "time since the phase started, s".into());
    add("pi".into(), lsp::CompletionItemKind::CONSTANT, "π".into());
    for s in &robot.sensors {
        add(s.name.clone(), lsp::CompletionItemKind::VARIABLE, format!("sensor, {}", s.unit));
    }
    for j in &robot.joints {
        add(format!("{}{}", crate::vocab::JOINT_PREFIX, j.name), lsp::CompletionItemKind::VARIABLE, format!("measured angle of {}, °", j.name));
    }
    for f in Func::ALL {
        add(f.name().into(), lsp::CompletionItemKind::FUNCTION, format!("function of {} argument(s)", f.arity()));
    }
    items
}

/// The parameters and their values: the check's, else (a file being typed does not read) those
/// a `<param name="...">` declares in the text.
fn declared_params(doc: &Document) -> Vec<(String, Option<f64>)> {
    if let Some(m) = &doc.checked.motion {
        return m.params.iter().map(|p| (p.name.clone(), p.value)).collect();
    }
    let mut out = Vec::new();
    for (i, _) in doc.text.match_indices("<param") {
        let tag = &doc.text[i..doc.text[i..].find('>').map_or(doc.text.len(), |e| i + e)];
        if let Some(rest) = tag.split_once("name=\"").map(|(_, r)| r) {
            if let Some((name, _)) = rest.split_once('"') {
                out.push((name.to_string(), None));
            }
        }
    }
    out
}

enum XmlContext {
    /// Just after `<`.
    ElementName,
    /// Inside the start tag of this element, between attributes.
    AttributeName(String),
    /// Inside the quoted value of this attribute.
    Value(String),
    /// Text, a comment, or a closing tag.
    Other,
}

/// Where in the XML `before` (the text up to the cursor, without the word being typed) ends.
fn xml_context(before: &str) -> XmlContext {
    // Inside a comment, nothing is markup.
    if before.rfind("<!--").is_some_and(|c| before.rfind("-->").is_none_or(|e| e < c)) {
        return XmlContext::Other;
    }
    let Some(open) = before.rfind('<') else { return XmlContext::Other };
    if before[open..].contains('>') || before[open..].starts_with("<!") || before[open..].starts_with("</") || before[open..].starts_with("<?") {
        return XmlContext::Other;
    }
    let tag = &before[open + 1..];
    if tag.is_empty() {
        return XmlContext::ElementName;
    }
    let element: String = tag.chars().take_while(|c| !c.is_whitespace()).collect();
    if element.len() == tag.len() {
        // Still typing the element's name.
        return XmlContext::ElementName;
    }
    // Inside a value when an odd number of quotes follow the name.
    let rest = &tag[element.len()..];
    let quotes = rest.matches('"').count();
    if quotes % 2 == 1 {
        let q = rest.rfind('"').unwrap_or(0);
        let name = rest[..q].trim_end().trim_end_matches('=').trim_end();
        let attribute: String = name.chars().rev().take_while(|c| !c.is_whitespace()).collect::<Vec<_>>().into_iter().rev().collect();
        return XmlContext::Value(attribute);
    }
    XmlContext::AttributeName(element)
}

/// Go to definition: a parameter's use to its `<param>`; a joint entity to its `<!ENTITY>`, in
/// the file's own DOCTYPE or in the robot's entity file the DOCTYPE names (`SYSTEM "nao.ent"`,
/// resolved next to the document; `dir` is the document's directory).
pub fn definition(doc: &Document, uri: &lsp::Uri, dir: Option<&std::path::Path>, at: lsp::Position) -> Option<lsp::Location> {
    let file = doc.checked.file.as_ref()?;
    let here = |span| Some(lsp::Location { uri: uri.clone(), range: doc.range(span) });
    match find::at(file, doc.offset(at))? {
        (_, Item::Param(name)) => find::param_decl(file, &name).and_then(here),
        (_, Item::Joint { name: Some(name), entity: true, .. }) => {
            let decl = format!("<!ENTITY {name} ");
            if let Some(i) = doc.text.find(&decl) {
                return here(crate::span::Span::new(i + 9, i + 9 + name.len()));
            }
            // `<!DOCTYPE behavior SYSTEM "PATH.ent">`: that file, next to the document.
            let system = doc.text.find("SYSTEM")?;
            let quoted = doc.text[system + 6..].trim_start();
            let q = quoted.chars().next().filter(|&c| c == '"' || c == '\'')?;
            let path = &quoted[1..quoted[1..].find(q)? + 1];
            let path = dir?.join(path);
            let text = std::fs::read_to_string(&path).ok()?;
            let i = text.find(&decl)?;
            let line = text[..i].matches('\n').count() as u32;
            let character = (i - text[..i].rfind('\n').map_or(0, |n| n + 1) + 9) as u32;
            let range = lsp::Range { start: lsp::Position { line, character }, end: lsp::Position { line, character: character + name.len() as u32 } };
            let uri = format!("file://{}", path.canonicalize().ok()?.display()).parse().ok()?;
            Some(lsp::Location { uri, range })
        }
        _ => None,
    }
}

/// The quick fixes of the diagnostics that touch `range`: each a diagnostic's suggestion.
pub fn code_actions(doc: &Document, uri: &lsp::Uri, range: lsp::Range) -> Vec<lsp::CodeAction> {
    let want = doc.span(range);
    doc.checked
        .diags
        .iter()
        .filter_map(|d| d.fix.as_ref().map(|f| (d, f)))
        .filter(|(d, _)| d.span().start <= want.end && want.start <= d.span().end)
        .map(|(d, f)| {
            let edit = lsp::TextEdit { range: doc.range(f.span), new_text: f.replacement.clone() };
            lsp::CodeAction {
                title: format!("replace with `{}`", f.replacement),
                kind: Some(lsp::CodeActionKind::QUICKFIX),
                diagnostics: Some(vec![diagnostic(doc, uri, d)]),
                edit: Some(lsp::WorkspaceEdit { changes: Some([(uri.clone(), vec![edit])].into_iter().collect()), ..lsp::WorkspaceEdit::default() }),
                is_preferred: Some(true),
                ..lsp::CodeAction::default()
            }
        })
        .collect()
}

/// The outline: parameters, slots and their moves, Fourier joints, walks, a step script's
/// sequences.
#[allow(deprecated)] // `DocumentSymbol::deprecated` must be written to build one.
pub fn symbols(doc: &Document) -> Vec<lsp::DocumentSymbol> {
    let Some(file) = doc.checked.file.as_ref() else { return Vec::new() };
    let symbol =
        |name: String, detail: Option<String>, kind: lsp::SymbolKind, span: crate::span::Span, children: Vec<lsp::DocumentSymbol>| lsp::DocumentSymbol {
            name,
            detail,
            kind,
            tags: None,
            deprecated: None,
            range: doc.range(span),
            selection_range: doc.range(span),
            children: (!children.is_empty()).then_some(children),
        };
    let params = |ps: &[crate::syntax::ast::ParamDecl]| -> Vec<lsp::DocumentSymbol> {
        ps.iter().map(|p| symbol(format!("${}", p.name), None, lsp::SymbolKind::VARIABLE, p.span, Vec::new())).collect()
    };
    let joint = |j: &crate::syntax::ast::JointRef| j.entity.clone().unwrap_or_else(|| j.text.clone());
    match file {
        File::Step(s) => s
            .sequences
            .iter()
            .enumerate()
            .map(|(k, seq)| match seq {
                Sequence::Wait { span, .. } => symbol(format!("sequence {}: wait", k + 1), None, lsp::SymbolKind::EVENT, *span, Vec::new()),
                Sequence::Moves { moves, span, .. } => {
                    let ids: Vec<String> = moves.iter().map(|m| format!("j{}", m.joint)).collect();
                    symbol(format!("sequence {}", k + 1), Some(ids.join(" ")), lsp::SymbolKind::FUNCTION, *span, Vec::new())
                }
            })
            .collect(),
        File::Slot(b) => {
            let mut out = params(&b.params);
            for (k, slot) in b.slots.iter().enumerate() {
                let moves = slot.moves.iter().map(|m| symbol(joint(&m.joint), None, lsp::SymbolKind::FIELD, m.span, Vec::new())).collect();
                let name = slot.name.clone().unwrap_or_else(|| format!("slot {}", k + 1));
                out.push(symbol(name, Some("slot".into()), lsp::SymbolKind::FUNCTION, slot.span, moves));
            }
            out
        }
        File::Fourier(b) => {
            let mut out = params(&b.params);
            for fj in &b.joints {
                let detail = format!("{} term{}", fj.sines.len(), if fj.sines.len() == 1 { "" } else { "s" });
                out.push(symbol(joint(&fj.joint), Some(detail), lsp::SymbolKind::FIELD, fj.span, Vec::new()));
            }
            out
        }
        File::Odw(b) => {
            let mut out = params(&b.params);
            for (k, w) in b.walks.iter().enumerate() {
                out.push(symbol(format!("walk {}", k + 1), None, lsp::SymbolKind::FUNCTION, w.span, Vec::new()));
            }
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(text: &str) -> Vec<String> {
        let doc = Document::new("a.xml", 0, text.to_string(), None);
        complete(&doc, doc.position(text.len())).into_iter().map(|i| i.label).collect()
    }

    #[test]
    fn completion_offers_what_fits_where_the_cursor_is() {
        let head = "<behavior type=\"slot\"><param name=\"gain\" value=\"1\"/><slot delta=\"100\">";
        assert_eq!(labels(&format!("{head}<move id=\"&RAnk")), ["RAnkle1", "RAnkle2"]);
        assert_eq!(labels(&format!("{head}<move id=\"RAnk")), ["RAnkle1", "RAnkle2"]);
        assert_eq!(labels(&format!("{head}<mo")), ["move"]);
        // Where the schema allows them: a slot holds moves, a slot behavior's root slots and
        // parameters, a Fourier joint its terms, the file its root.
        assert_eq!(labels(&format!("{head}<move id=\"&LKnee;\" angle=\"0\"/></slot><")), ["slot", "param"]);
        assert_eq!(labels("<behavior type=\"fourier\"><fourier joint=\"&LKnee;\"><"), ["sine", "delta"]);
        assert_eq!(labels("<!-- a <kick> --><"), ["behavior"]);
        assert_eq!(labels(&format!("{head}<move p")), ["phasei", "phasef"]);
        assert_eq!(labels(&format!("{head}<move id=\"&LKnee;\" angle=\"$g")), ["gain"]);
        assert_eq!(labels(&format!("{head}<move id=\"&LKnee;\" angle=\"gyro.")), ["gyro.x", "gyro.y", "gyro.z"]);
        assert_eq!(labels(&format!("{head}<move id=\"&LKnee;\" angle=\"si")), ["sin"]);
        assert!(labels("<behavior type=\"sl").is_empty(), "a word attribute has no expression names");
        assert!(labels("<!-- a comment <mo").is_empty());
    }

    #[test]
    fn every_element_and_attribute_offered_is_one_a_reader_takes() {
        // Each element of the table with all its attributes, in a file of its language: no
        // unknown element or attribute.
        let files = [
            r#"<behavior name="a" type="slot" robot="nao" mirror="false"><param name="p" value="1" min="0" max="2"/><slot name="s" delta="100"><move id="&LKnee;" angle="0" phasei="0" phasef="1" kp="1" ki="0" kd="0"/></slot></behavior>"#,
            r#"<behavior name="a" type="fourier" robot="nao" mirror="false"><delta>1</delta><fourier joint="&LKnee;" kp="1" ki="0" kd="0"><sine amplitude="1" period="1" phase="0" offset="-10"/></fourier></behavior>"#,
            r#"<behavior name="a" type="odw" robot="nao"><walk ar="0" ap="0" ay="0" psi="0" vshort="0" oshort="0" vload="0" vswing="0" oswing="0" phase="0" lead="left" kp="1" ki="0" kd="0"/></behavior>"#,
            r#"<behavior description="a" auto_head="1"><slot delta="0.1"><move id="0" angle="0"/></slot></behavior>"#,
        ];
        for text in files {
            let doc = Document::new("a.xml", 0, text.to_string(), None);
            let unknown: Vec<&Diag> = doc.checked.diags.iter().filter(|d| d.code.contains("unknown_element") || d.code.contains("unknown_attribute")).collect();
            assert!(unknown.is_empty(), "{text}: {unknown:?}");
        }
        let written: String = files.concat();
        for (element, _) in ELEMENTS {
            assert!(written.contains(&format!("<{element}")), "<{element}> is in no file above");
            for a in attributes(element) {
                assert!(written.contains(&format!(" {a}=\"")), "`{a}` of <{element}> is in no file above");
            }
        }
    }

    #[test]
    fn every_request_at_every_place_of_every_example_and_corpus_file_answers_without_panicking() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut stack = vec![root.join("examples"), root.join("tests/data/fcpcodebase"), root.join("tests/fixtures")];
        let mut files = 0;
        while let Some(dir) = stack.pop() {
            for e in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
                let path = e.path();
                if path.is_dir() {
                    stack.push(path);
                    continue;
                }
                let Some(name) = path.file_name().and_then(|n| n.to_str()).filter(|n| n.ends_with(".xml") || n.ends_with(".step")) else { continue };
                let Ok(text) = std::fs::read_to_string(&path) else { continue };
                files += 1;
                let doc = Document::new(name, 0, text.clone(), None);
                let uri: lsp::Uri = "file:///x".parse().expect("a URI");
                let _ = (diagnostics(&doc, &uri), symbols(&doc));
                for offset in (0..=text.len()).step_by(17).filter(|&o| text.is_char_boundary(o)) {
                    let at = doc.position(offset);
                    let _ = (hover(&doc, at), complete(&doc, at), definition(&doc, &uri, None, at));
                    let _ = code_actions(&doc, &uri, lsp::Range { start: at, end: doc.position((offset + 40).min(text.len())) });
                }
            }
        }
        assert!(files > 100, "{files} files");
    }
}
