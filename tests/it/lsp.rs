//! `mdlc lsp`, the binary, driven over its standard input and output by a client of the
//! Language Server Protocol written here (Content-Length framing, JSON-RPC): what an editor
//! receives for a file with two errors, a quick fix, hover, completion, go to definition and the
//! outline. tests/it/editor.rs drives it from a real editor, Neovim.

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::Duration;

/// A behavior with two errors: an entity that is no joint (`LAnkel1`, a typo of `LAnkle1`) and
/// a knee target outside the knee's range.
pub const TWO_ERRORS: &str = r#"<behavior name="k" type="slot">
    <param name="lift" value="-43" min="-60" max="0" />
    <slot name="lift" delta="300">
        <move id="&LAnkel1;" angle="15" />
        <move id="&RKnee;" angle="43" />
        <move id="&LKnee;" angle="$lift - |gyro.x| / 100" />
    </slot>
</behavior>
"#;

struct Client {
    child: Child,
    stdin: ChildStdin,
    messages: Receiver<Value>,
    next_id: i64,
}

impl Drop for Client {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn read_message(r: &mut impl BufRead) -> Option<Value> {
    let mut length = None;
    loop {
        let mut line = String::new();
        if r.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(n) = line.strip_prefix("Content-Length: ") {
            length = n.parse::<usize>().ok();
        }
    }
    let mut body = vec![0; length?];
    r.read_exact(&mut body).ok()?;
    serde_json::from_slice(&body).ok()
}

impl Client {
    fn start(args: &[&str]) -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mdlc"))
            .arg("lsp")
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("mdlc lsp starts");
        let stdin = child.stdin.take().expect("stdin");
        let mut stdout = BufReader::new(child.stdout.take().expect("stdout"));
        let (tx, messages) = mpsc::channel();
        std::thread::spawn(move || {
            while let Some(m) = read_message(&mut stdout) {
                if tx.send(m).is_err() {
                    return;
                }
            }
        });
        let mut c = Client { child, stdin, messages, next_id: 1 };
        let init = c.request("initialize", json!({ "processId": null, "rootUri": null, "capabilities": {} }));
        assert!(init["capabilities"]["hoverProvider"].as_bool() == Some(true), "{init}");
        c.notify("initialized", json!({}));
        c
    }

    fn send(&mut self, v: Value) {
        let body = v.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).expect("write to mdlc lsp");
        self.stdin.flush().expect("flush");
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    fn next(&self) -> Value {
        self.messages.recv_timeout(Duration::from_secs(10)).expect("a message from mdlc lsp within 10 s")
    }

    fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }));
        loop {
            let m = self.next();
            if m["id"] == json!(id) {
                assert!(m["error"].is_null(), "{method}: {m}");
                return m["result"].clone();
            }
        }
    }

    /// The next diagnostics published.
    fn diagnostics(&self) -> Vec<Value> {
        loop {
            let m = self.next();
            if m["method"] == "textDocument/publishDiagnostics" {
                return m["params"]["diagnostics"].as_array().cloned().unwrap_or_default();
            }
        }
    }
}

const URI: &str = "file:///tmp/kick.xml";

fn at(text: &str, needle: &str, plus: usize) -> Value {
    let offset = text.find(needle).unwrap_or_else(|| panic!("`{needle}`")) + plus;
    let line = text[..offset].matches('\n').count();
    let character = offset - text[..offset].rfind('\n').map_or(0, |i| i + 1);
    json!({ "line": line, "character": character })
}

fn position(text: &str, needle: &str, plus: usize) -> Value {
    json!({ "textDocument": { "uri": URI }, "position": at(text, needle, plus) })
}

/// The text with an LSP text edit applied (one line, ASCII).
fn apply(text: &str, edit: &Value) -> String {
    let offset = |p: &Value| {
        let line = p["line"].as_u64().unwrap() as usize;
        let start: usize = text.split_inclusive('\n').take(line).map(str::len).sum();
        start + p["character"].as_u64().unwrap() as usize
    };
    let (a, b) = (offset(&edit["range"]["start"]), offset(&edit["range"]["end"]));
    format!("{}{}{}", &text[..a], edit["newText"].as_str().unwrap(), &text[b..])
}

#[test]
fn an_editor_gets_both_diagnostics_a_quick_fix_hover_completion_definition_and_the_outline() {
    let mut c = Client::start(&[]);
    c.notify("textDocument/didOpen", json!({ "textDocument": { "uri": URI, "languageId": "xml", "version": 1, "text": TWO_ERRORS } }));
    let diags = c.diagnostics();
    let codes: Vec<&str> = diags.iter().map(|d| d["code"].as_str().unwrap()).collect();
    assert_eq!(codes, ["mdl::lower::unknown_joint", "mdl::check::joint_limit"], "{diags:?}");
    // At their spans: the entity, the angle's value.
    assert_eq!(diags[0]["range"]["start"], at(TWO_ERRORS, "&LAnkel1;", 0));
    assert_eq!(diags[0]["range"]["end"], at(TWO_ERRORS, "&LAnkel1;", "&LAnkel1;".len()));
    assert_eq!(diags[1]["range"]["start"], at(TWO_ERRORS, "angle=\"43\"", 7));
    assert!(diags[0]["message"].as_str().unwrap().contains("did you mean `LAnkle1`?"), "{}", diags[0]);
    assert_eq!((diags[0]["severity"].as_u64(), diags[0]["source"].as_str()), (Some(1), Some("mdlc")));

    // The quick fix of the first: `&LAnkle1;`.
    let actions =
        c.request("textDocument/codeAction", json!({ "textDocument": { "uri": URI }, "range": diags[0]["range"], "context": { "diagnostics": [diags[0]] } }));
    let actions = actions.as_array().expect("actions");
    assert_eq!(actions.len(), 1, "{actions:?}");
    assert_eq!((actions[0]["title"].as_str(), actions[0]["kind"].as_str()), (Some("replace with `&LAnkle1;`"), Some("quickfix")));
    let edit = &actions[0]["edit"]["changes"][URI][0];
    let fixed = apply(TWO_ERRORS, edit);
    assert!(fixed.contains(r#"<move id="&LAnkle1;" angle="15" />"#), "{fixed}");
    c.notify("textDocument/didChange", json!({ "textDocument": { "uri": URI, "version": 2 }, "contentChanges": [{ "text": fixed }] }));
    let diags = c.diagnostics();
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0]["code"], "mdl::check::joint_limit");

    // Hover on a joint: its range; on a sensor: its unit; on a parameter: its value and range.
    let hover = |c: &mut Client, needle: &str, plus: usize| {
        c.request("textDocument/hover", position(&fixed, needle, plus))["contents"]["value"].as_str().unwrap_or("").to_string()
    };
    let knee = hover(&mut c, "&RKnee;", 2);
    assert!(knee.contains("**RKnee**") && knee.contains("range -130° to 1°"), "{knee}");
    assert!(hover(&mut c, "gyro.x", 1).contains("deg/s"), "the gyro's unit");
    let lift = hover(&mut c, "$lift", 2);
    assert!(lift.contains("$lift") && lift.contains("-43") && lift.contains("range -60 to 0"), "{lift}");

    // Completion of `&LAnk`: LAnkle1 and LAnkle2, as entities.
    let typing = fixed.replace(r#"<move id="&RKnee;" angle="43" />"#, r#"<move id="&LAnk"#);
    c.notify("textDocument/didChange", json!({ "textDocument": { "uri": URI, "version": 3 }, "contentChanges": [{ "text": typing }] }));
    let _ = c.diagnostics();
    let items = c.request("textDocument/completion", position(&typing, "&LAnk\n", "&LAnk".len()));
    let labels: Vec<&str> = items.as_array().expect("items").iter().map(|i| i["label"].as_str().unwrap()).collect();
    assert_eq!(labels, ["LAnkle1", "LAnkle2"], "{items}");
    assert_eq!(items[0]["textEdit"]["newText"], "LAnkle1;");

    // Go to definition: `$lift` to its `<param name="lift">`.
    c.notify("textDocument/didChange", json!({ "textDocument": { "uri": URI, "version": 4 }, "contentChanges": [{ "text": fixed }] }));
    let _ = c.diagnostics();
    let def = c.request("textDocument/definition", position(&fixed, "$lift", 1));
    assert_eq!(def["range"]["start"], at(&fixed, "lift\" value", 0), "{def}");

    // The outline: the parameter, the slot and its three moves.
    let symbols = c.request("textDocument/documentSymbol", json!({ "textDocument": { "uri": URI } }));
    let names: Vec<&str> = symbols.as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["$lift", "lift"], "{symbols}");
    let moves: Vec<&str> = symbols[1]["children"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(moves, ["LAnkle1", "RKnee", "LKnee"]);

    // Shut down: the server exits 0.
    let _ = c.request("shutdown", Value::Null);
    c.notify("exit", Value::Null);
    let status = c.child.wait().expect("mdlc lsp exits");
    assert_eq!(status.code(), Some(0));
}

#[test]
fn a_step_script_is_checked_against_the_robot_the_editor_names_and_closing_clears_it() {
    let mut c = Client::start(&["--robot", "t1"]);
    let uri = "file:///tmp/wave.step";
    // The T1 has 23 joints: j30 is none of them.
    c.notify("textDocument/didOpen", json!({ "textDocument": { "uri": uri, "languageId": "mdlc-step", "version": 1, "text": "j30 10 2\n" } }));
    let diags = c.diagnostics();
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert!(diags[0]["message"].as_str().unwrap().contains("t1"), "{}", diags[0]);
    c.notify("textDocument/didClose", json!({ "textDocument": { "uri": uri } }));
    assert!(c.diagnostics().is_empty(), "closing a file clears its diagnostics");
}

#[test]
fn a_joint_entity_goes_to_its_declaration_in_the_file_or_in_the_entity_file_its_doctype_names() {
    let scratch = crate::support::Scratch::new("lsp-definition");
    let dir = &scratch.0;
    let ent = mdlc::robot::Robot::builtin("nao").unwrap().entities();
    std::fs::write(dir.join("nao.ent"), &ent).unwrap();
    let mut c = Client::start(&[]);
    let text =
        "<!DOCTYPE behavior SYSTEM \"nao.ent\">\n<behavior type=\"slot\">\n  <slot delta=\"100\"><move id=\"&LKnee;\" angle=\"-10\"/></slot>\n</behavior>\n";
    let uri = format!("file://{}/kick.xml", dir.display());
    c.notify("textDocument/didOpen", serde_json::json!({ "textDocument": { "uri": uri, "languageId": "xml", "version": 1, "text": text } }));
    assert!(c.diagnostics().is_empty(), "a file naming its entity file checks clean");
    let offset = text.find("&LKnee;").unwrap() + 2;
    let line = text[..offset].matches('\n').count();
    let character = offset - text[..offset].rfind('\n').unwrap() - 1;
    let def = c.request("textDocument/definition", serde_json::json!({ "textDocument": { "uri": uri }, "position": { "line": line, "character": character } }));
    assert!(def["uri"].as_str().unwrap().ends_with("/nao.ent"), "{def}");
    let decl_line = ent.lines().position(|l| l.starts_with("<!ENTITY LKnee ")).unwrap();
    assert_eq!(def["range"]["start"], serde_json::json!({ "line": decl_line, "character": 9 }), "{def}");
    // Declared in the file itself: there.
    let own =
        "<!DOCTYPE behavior [<!ENTITY LKnee \"9\">]>\n<behavior type=\"slot\"><slot delta=\"100\"><move id=\"&LKnee;\" angle=\"-10\"/></slot></behavior>\n";
    let uri2 = format!("file://{}/own.xml", dir.display());
    c.notify("textDocument/didOpen", serde_json::json!({ "textDocument": { "uri": uri2, "languageId": "xml", "version": 1, "text": own } }));
    let _ = c.diagnostics();
    let at = own.find("&LKnee;\"").unwrap() + 2;
    let def = c.request(
        "textDocument/definition",
        serde_json::json!({ "textDocument": { "uri": uri2 }, "position": { "line": 1, "character": at - own.find('\n').unwrap() - 1 } }),
    );
    assert_eq!((def["uri"].as_str(), def["range"]["start"].clone()), (Some(uri2.as_str()), serde_json::json!({ "line": 0, "character": 29 })), "{def}");
}
