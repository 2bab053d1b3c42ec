//! `mdlc lsp` in a real editor: Neovim's built-in language server client, headless (Debian's
//! package, installed by scripts/setup-editors), runs tests/editor/nvim.lua on a file with two
//! errors and writes what it received; the test checks it as the editor has it.

use crate::lsp::TWO_ERRORS;
use crate::support::{root, Scratch};
use serde_json::Value;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// scripts/setup-editors (Neovim, Node.js and npm, xmllint), once per test run.
pub fn editors() {
    static SETUP: std::sync::Once = std::sync::Once::new();
    SETUP.call_once(|| {
        let out = Command::new("bash").arg(root().join("scripts/setup-editors")).output().expect("bash runs scripts/setup-editors");
        assert!(out.status.success(), "scripts/setup-editors failed: {}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    });
}

#[test]
fn neovim_receives_both_diagnostics_applies_the_quick_fix_hovers_and_completes() {
    editors();
    let scratch = Scratch::new("editor");
    let dir = &scratch.0;
    let (file, out) = (dir.join("kick.xml"), dir.join("received.json"));
    std::fs::write(&file, TWO_ERRORS).expect("write the behavior");
    let mut nvim = Command::new("nvim")
        .args(["--headless", "-u", "NONE", "-i", "NONE", "-n", "-c"])
        .arg(format!("luafile {}", root().join("tests/editor/nvim.lua").display()))
        .env("MDLC", env!("CARGO_BIN_EXE_mdlc"))
        .env("MDLC_FILE", &file)
        .env("MDLC_OUT", &out)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("nvim starts");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = nvim.try_wait().expect("wait for nvim") {
            break s;
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = nvim.kill();
            let _ = nvim.wait();
            panic!("nvim still running after 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let text = std::fs::read_to_string(&out).unwrap_or_default();
    eprintln!("nvim ({status}, {:.2} s) received: {text}", start.elapsed().as_secs_f64());
    let v: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("nvim wrote no session ({e}): `{text}`"));
    assert!(v["error"].is_null(), "the session failed in nvim: {}", v["error"]);

    // Both diagnostics, at their spans (0-based lines and UTF-16 columns, as Neovim has them).
    let d = v["diagnostics"].as_array().expect("diagnostics");
    let codes: Vec<&str> = d.iter().map(|d| d["code"].as_str().unwrap_or("")).collect();
    assert_eq!(codes, ["mdl::lower::unknown_joint", "mdl::check::joint_limit"], "{v}");
    let place = |d: &Value| (d["line"].as_u64(), d["col"].as_u64(), d["end_col"].as_u64());
    let line3 = TWO_ERRORS.lines().nth(3).unwrap();
    let line4 = TWO_ERRORS.lines().nth(4).unwrap();
    let col = |line: &str, needle: &str| line.find(needle).map(|c| c as u64);
    assert_eq!(place(&d[0]), (Some(3), col(line3, "&LAnkel1;"), col(line3, "&LAnkel1;").map(|c| c + 9)), "{v}");
    assert_eq!(place(&d[1]), (Some(4), col(line4, "43\""), col(line4, "43\"").map(|c| c + 2)), "{v}");
    assert_eq!(d[0]["severity"].as_u64(), Some(1), "an error, as Neovim ranks them");

    // The quick fix, applied by the editor: one diagnostic left.
    assert_eq!(v["fix"].as_str(), Some("replace with `&LAnkle1;`"), "{v}");
    assert_eq!(v["fixed_line"].as_str(), Some(r#"        <move id="&LAnkle1;" angle="15" />"#), "{v}");
    let after = v["after_fix"].as_array().expect("after the fix");
    assert_eq!(after.len(), 1, "{v}");
    assert_eq!(after[0]["code"].as_str(), Some("mdl::check::joint_limit"), "{v}");

    // Hover on the knee: its range; completion of `&LAnk`: the two ankle joints.
    let hover = v["hover"].as_str().unwrap_or("");
    assert!(hover.contains("**RKnee**") && hover.contains("range -130° to 1°"), "{v}");
    assert_eq!(v["completion"], serde_json::json!(["LAnkle1", "LAnkle2"]), "{v}");
}

/// Copies `from` into `to`, leaving out what npm and vsce make (`node_modules`, `.vsix`).
fn copy_sources(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).expect("a directory");
    for e in std::fs::read_dir(from).expect("editors/vscode").flatten() {
        let (path, name) = (e.path(), e.file_name());
        if name == "node_modules" || path.extension().is_some_and(|x| x == "vsix") {
            continue;
        }
        if path.is_dir() {
            copy_sources(&path, &to.join(&name));
        } else {
            std::fs::copy(&path, to.join(&name)).expect("copy a file");
        }
    }
}

#[test]
fn the_vscode_extension_is_packaged_by_vsce_with_its_client_and_grammar() {
    editors();
    let scratch = Scratch::new("vscode");
    let dir = &scratch.0;
    copy_sources(&root().join("editors/vscode"), dir);
    let run = |program: &str, args: &[&str]| {
        let out = Command::new(program).args(args).current_dir(dir).output().unwrap_or_else(|e| panic!("{program}: {e}"));
        assert!(out.status.success(), "{program} {args:?}: {}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    };
    // The versions package-lock.json pins, from the npm registry.
    run("npm", &["ci", "--no-audit", "--no-fund"]);
    run("npx", &["--no-install", "vsce", "package", "--out", "mdlc.vsix"]);
    let vsix = std::fs::read(dir.join("mdlc.vsix")).expect("vsce wrote mdlc.vsix");
    // A zip: its entries' names are stored as they are.
    let has = |name: &str| vsix.windows(name.len()).any(|w| w == name.as_bytes());
    for entry in
        ["extension/package.json", "extension/extension.js", "extension/syntaxes/step.tmLanguage.json", "extension/node_modules/vscode-languageclient/"]
    {
        assert!(has(entry), "mdlc.vsix has no {entry}");
    }
    assert!(!has("extension/node_modules/@vscode/vsce/"), "the packager is not in the package");
    // The grammar is JSON whose patterns name the step script's tokens.
    let grammar: Value = serde_json::from_str(&std::fs::read_to_string(root().join("editors/vscode/syntaxes/step.tmLanguage.json")).unwrap()).expect("JSON");
    assert_eq!(grammar["scopeName"], "source.mdlc-step");
}
