//! The replay page in a real browser: headless Chromium driven through ChromeDriver (Debian's
//! `chromium` and `chromium-driver`, installed by scripts/setup-browser), over WebDriver on a
//! loopback port. Each page is made by the commands a user types (`mdlc run --view`, `mdlc
//! eval --record`, `mdlc trace --record`, `mdlc view`) on the real servers; the test holds the
//! robot the page draws to mdlc's forward kinematics of the record (`Record::bodies_at`), and
//! keeps a screenshot of each page in target/viewer-screenshots/.

use crate::support::{mdlc, one_server_at_a_time, python_env, root, simspark, Scratch};
use mdlc::view::Record;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Installs Chromium and ChromeDriver once if they are missing (as `.ci/run` does first), so
/// that `cargo test` works on a fresh machine; fails, never skips, when that is impossible.
fn setup_browser() {
    static SETUP: std::sync::Once = std::sync::Once::new();
    SETUP.call_once(|| {
        let out = Command::new("bash").arg(root().join("scripts/setup-browser")).output().expect("bash runs scripts/setup-browser");
        assert!(out.status.success(), "scripts/setup-browser failed ({}): {}", out.status, String::from_utf8_lossy(&out.stderr));
    });
}

/// A ChromeDriver this test started (on a free loopback port), with one headless Chromium
/// session; both end when it is dropped (the session first, then the driver, by its pid).
struct Browser {
    driver: Child,
    base: String,
    session: String,
    _profile: Scratch,
}

impl Browser {
    fn start(name: &str) -> Browser {
        setup_browser();
        let mut driver = Command::new("chromedriver")
            .args(["--port=0", "--allowed-ips=127.0.0.1"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        // "ChromeDriver was started successfully on port 40123."
        let mut lines = BufReader::new(driver.stdout.take().expect("piped")).lines();
        let port = lines
            .by_ref()
            .take(20)
            .map_while(Result::ok)
            .find_map(|l| l.split("started successfully on port ").nth(1).map(|p| p.trim_end_matches('.').trim().to_string()))
            .expect("chromedriver says its port");
        // Its later output is not read; a thread drains it so that it never blocks on a full pipe.
        std::thread::spawn(move || lines.for_each(drop));
        let base = format!("http://127.0.0.1:{port}");
        let profile = Scratch::new(&format!("chromium-{name}"));
        let caps = json!({ "capabilities": { "alwaysMatch": {
            "browserName": "chrome",
            "goog:loggingPrefs": { "browser": "ALL" },
            "goog:chromeOptions": {
                "binary": "/usr/bin/chromium",
                // As the machine's notes say: without the background-networking flags Chromium
                // tries hosts a closed network refuses.
                "args": ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                         "--disable-background-networking", "--disable-component-update", "--disable-sync",
                         "--window-size=1400,900", format!("--user-data-dir={}", profile.0.display())]
            }
        }}});
        let mut browser = Browser { driver, base, session: String::new(), _profile: profile };
        let started = Instant::now();
        let answer = loop {
            match ureq::post(&format!("{}/session", browser.base)).send_json(&caps) {
                Ok(mut r) => break r.body_mut().read_json::<Value>().expect("a session as JSON"),
                Err(e) if started.elapsed() < Duration::from_secs(20) => {
                    let _ = e;
                    std::thread::sleep(Duration::from_millis(100));
                }
                Err(e) => panic!("no Chromium session: {e}"),
            }
        };
        browser.session = answer["value"]["sessionId"].as_str().expect("a session id").to_string();
        browser
    }

    fn url(&self, rest: &str) -> String {
        format!("{}/session/{}/{rest}", self.base, self.session)
    }

    fn post(&self, rest: &str, body: Value) -> Value {
        let mut r = ureq::post(&self.url(rest)).config().http_status_as_error(false).build().send_json(&body).unwrap_or_else(|e| panic!("{rest}: {e}"));
        let v: Value = r.body_mut().read_json().expect("WebDriver answers JSON");
        assert!(v["value"].get("error").is_none(), "{rest}: {v}");
        v["value"].clone()
    }

    fn open(&self, page: &Path) {
        self.post("url", json!({ "url": format!("file://{}", page.display()) }));
    }

    /// The value of `body` run as a function in the page.
    fn eval(&self, body: &str) -> Value {
        self.post("execute/sync", json!({ "script": body, "args": [] }))
    }

    /// Waits until the page says it is ready (or has failed), at most 10 s.
    fn wait_ready(&self) {
        let started = Instant::now();
        while self.eval("return !!(window.mdlcView && (window.mdlcView.ready || window.mdlcView.error));") != json!(true) {
            assert!(started.elapsed() < Duration::from_secs(10), "the page never became ready");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The browser's console since the last call: level and message.
    fn console(&self) -> Vec<(String, String)> {
        let logs = self.post("se/log", json!({ "type": "browser" }));
        logs.as_array()
            .into_iter()
            .flatten()
            .map(|e| (e["level"].as_str().unwrap_or("").to_string(), e["message"].as_str().unwrap_or("").to_string()))
            .collect()
    }

    /// Keys typed into the element `css` selects (WebDriver key codes: "\u{E010}" is End).
    fn type_into(&self, css: &str, keys: &str) {
        let element = self.post("element", json!({ "using": "css selector", "value": css }));
        let id = element.as_object().and_then(|o| o.values().next()).and_then(Value::as_str).expect("an element id").to_string();
        self.post(&format!("element/{id}/value"), json!({ "text": keys }));
    }

    fn screenshot(&self, name: &str) -> PathBuf {
        use base64::Engine;
        let png = self.post_get("screenshot");
        let bytes = base64::engine::general_purpose::STANDARD.decode(png.as_str().expect("base64 text")).expect("a PNG in base64");
        assert!(bytes.starts_with(b"\x89PNG"), "not a PNG");
        let dir = root().join("target/viewer-screenshots");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("{name}.png"));
        std::fs::write(&path, bytes).unwrap();
        path
    }

    fn post_get(&self, rest: &str) -> Value {
        let mut r = ureq::get(&self.url(rest)).call().unwrap_or_else(|e| panic!("{rest}: {e}"));
        r.body_mut().read_json::<Value>().expect("WebDriver answers JSON")["value"].clone()
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if !self.session.is_empty() {
            let _ = ureq::delete(&format!("{}/session/{}", self.base, self.session)).call();
        }
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

/// What the page draws at its current frame: each body's world position, by its own kinematics.
fn drawn(b: &Browser) -> Vec<(String, [f64; 3])> {
    let bodies = b.eval("return window.mdlcView.bodies();");
    bodies
        .as_array()
        .expect("bodies() is a list")
        .iter()
        .map(|x| {
            let p: Vec<f64> = x["pos"].as_array().unwrap().iter().map(|c| c.as_f64().unwrap()).collect();
            (x["name"].as_str().unwrap().to_string(), [p[0], p[1], p[2]])
        })
        .collect()
}

/// The page's robot at its current frame is where mdlc's forward kinematics puts it (to 1 µm),
/// every body; returns the frame.
fn assert_posed_as_fk(b: &Browser, record: &Record) -> usize {
    let frame = b.eval("return window.mdlcView.frame();").as_u64().expect("frame() is a number") as usize;
    let expected = record.bodies_at(frame).expect("the record poses its model");
    let shown = drawn(b);
    assert_eq!(shown.len(), expected.len(), "bodies drawn");
    for ((name, p), (want_name, q)) in shown.iter().zip(&expected) {
        assert_eq!(name, want_name);
        let d = (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>().sqrt();
        assert!(d < 1e-6, "frame {frame}: `{name}` drawn at {p:?}, forward kinematics puts it at {q:?}");
    }
    frame
}

/// Seeks to `t` s and checks the pose there; returns the frame.
fn seek_and_check(b: &Browser, record: &Record, t: f64) -> usize {
    b.eval(&format!("window.mdlcView.seek({t}); return null;"));
    let frame = assert_posed_as_fk(b, record);
    let at = record.frames.t[frame];
    assert!(at <= t + 1e-9 && record.frames.t.get(frame + 1).is_none_or(|&next| next > t), "seek({t}) went to frame {frame} at {at} s");
    frame
}

/// The errors and warnings among the console's messages.
fn troubles(console: &[(String, String)]) -> Vec<&(String, String)> {
    console.iter().filter(|(level, _)| level == "SEVERE" || level == "WARNING").collect()
}

/// Opens `page`, checks that it loads without a console error, that the robot at 0 s and 1 s
/// is where forward kinematics puts it (and moved between the two), and that the scrubber moves it; keeps a screenshot
/// (taken at `shot_at` s).
fn check_page(page: &Path, record: &Record, name: &str, shot_at: f64) {
    let b = Browser::start(name);
    b.open(page);
    b.wait_ready();
    assert_eq!(b.eval("return window.mdlcView.error;"), Value::Null, "{name}: the page says it cannot show the record");
    assert_eq!(b.eval("return window.mdlcView.frames;").as_u64(), Some(record.frames.t.len() as u64));
    let f0 = seek_and_check(&b, record, 0.0);
    let f1 = seek_and_check(&b, record, 1.0);
    assert_ne!(record.bodies_at(f0), record.bodies_at(f1), "{name}: the robot moved between 0 and 1 s");
    // The torso is drawn inside the canvas.
    let xy = b.eval("return window.mdlcView.screen('torso');");
    let size = b.eval("const c = document.querySelector('canvas'); const r = c.getBoundingClientRect(); return [r.width, r.height];");
    let (x, y, w, h) = (xy[0].as_f64().unwrap(), xy[1].as_f64().unwrap(), size[0].as_f64().unwrap(), size[1].as_f64().unwrap());
    assert!((0.0..w).contains(&x) && (0.0..h).contains(&y), "{name}: the torso is drawn at ({x}, {y}), outside the {w}×{h} canvas");
    // The scrubber, by the keyboard: End goes to the last frame, Home to the first, → one on.
    b.type_into("#scrubber", "\u{E010}");
    assert_eq!(assert_posed_as_fk(&b, record), record.frames.t.len() - 1, "{name}: End on the scrubber");
    b.type_into("#scrubber", "\u{E011}\u{E014}");
    assert_eq!(assert_posed_as_fk(&b, record), 1, "{name}: Home then → on the scrubber");
    b.eval(&format!("window.mdlcView.seek({shot_at}); return null;"));
    b.screenshot(name);
    let console = b.console();
    assert!(troubles(&console).is_empty(), "{name}: the console says {:?}", troubles(&console));
}

fn run_ok(args: &[&str]) -> String {
    let out = mdlc(args, None);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "mdlc {}: {err}", args.join(" "));
    err
}

#[test]
fn the_console_check_sees_an_error_a_page_logs() {
    // The check of every page below can fail: a page that logs an error is caught.
    let dir = Scratch::new("viewer-console");
    let page = dir.0.join("bad.html");
    std::fs::write(&page, "<!doctype html><title>bad</title><script>console.error('broken on purpose'); undefined_function();</script>").unwrap();
    let b = Browser::start("console");
    b.open(&page);
    let console = b.console();
    let said: Vec<&str> = troubles(&console).iter().map(|(_, m)| m.as_str()).collect();
    assert!(said.iter().any(|m| m.contains("broken on purpose")), "{console:?}");
    assert!(said.iter().any(|m| m.contains("undefined_function")), "{console:?}");
}

#[test]
fn the_kick_on_rcssservermj_is_drawn_where_forward_kinematics_puts_it() {
    python_env();
    let dir = Scratch::new("viewer-kick");
    let (json, html) = (dir.0.join("kick.json"), dir.0.join("kick.html"));
    {
        let _one = one_server_at_a_time();
        // The issue's command, with the record kept to hold the page to.
        run_ok(&["run", "examples/nao/kick.xml", "--ball", "0.17", "-0.055", "--view", html.to_str().unwrap(), "--record", json.to_str().unwrap()]);
    }
    let record = Record::read(json.to_str().unwrap()).unwrap();
    assert!(record.frames.ball.as_ref().is_some_and(|b| b.iter().flatten().count() > 100), "the ball is in the record");
    // The ball is followed after the kick ends: the record goes on beyond the behavior.
    assert!(record.frames.t.last().unwrap() > &3.0);
    assert!(record.events.iter().any(|e| e.kind == mdlc::view::EventKind::Phase));
    check_page(&html, &record, "kick-rcssservermj", 1.0);
}

#[test]
fn the_kick_on_simspark_is_drawn_where_forward_kinematics_puts_it() {
    simspark();
    let dir = Scratch::new("viewer-kick-simspark");
    let (json, html) = (dir.0.join("kick.json"), dir.0.join("kick.html"));
    {
        let _one = one_server_at_a_time();
        run_ok(&["run", "examples/nao/kick_simspark.xml", "--server", "simspark", "--ball", "--record", json.to_str().unwrap()]);
    }
    run_ok(&["view", json.to_str().unwrap(), "-o", html.to_str().unwrap()]);
    let record = Record::read(json.to_str().unwrap()).unwrap();
    assert_eq!(record.server, "simspark");
    // SimSpark's ground truth, from the monitor, for (nearly) every frame.
    assert!(record.frames.torso.iter().filter(|p| p.is_none()).count() <= 2, "torso poses missing");
    check_page(&html, &record, "kick-simspark", 1.0);
}

#[test]
fn the_page_of_a_12_s_walk_is_under_2_mb_and_opens_in_under_a_second() {
    python_env();
    let dir = Scratch::new("viewer-walk");
    let (json, html) = (dir.0.join("walk.json"), dir.0.join("walk.html"));
    {
        let _one = one_server_at_a_time();
        run_ok(&[
            "run",
            "examples/nao/pfs_forward_walk.xml",
            "--duration",
            "12",
            "--at",
            "-6",
            "0",
            "0",
            "--record",
            json.to_str().unwrap(),
            "--view",
            html.to_str().unwrap(),
        ]);
    }
    let size = std::fs::metadata(&html).unwrap().len();
    assert!(size < 2 << 20, "the page is {size} bytes");
    let record = Record::read(json.to_str().unwrap()).unwrap();
    assert!(record.frames.t.len() >= 600, "{} frames", record.frames.t.len());
    // Walked: the torso went over a metre.
    let (first, last) = (record.frames.torso.iter().find_map(|p| *p).unwrap(), record.frames.torso.iter().rev().find_map(|p| *p).unwrap());
    let walked = (last[0] - first[0]).hypot(last[1] - first[1]);
    assert!(walked > 1.0, "walked {walked} m");
    check_page(&html, &record, "walk-rcssservermj", 6.0);
    // Opening it: from the navigation's start to the first frame drawn, in a fresh browser.
    let b = Browser::start("walk-timing");
    b.open(&html);
    b.wait_ready();
    let ms = b.eval("return window.mdlcView.loadMs;").as_f64().expect("loadMs");
    assert!(ms < 1000.0, "the page took {ms:.0} ms to show its first frame");
    eprintln!("the 12 s walk's page: {size} bytes, first frame after {ms:.0} ms");
}

#[test]
fn eval_records_every_run_and_its_worst_runs_page_shows() {
    python_env();
    let dir = Scratch::new("viewer-eval");
    let (runs, html) = (dir.0.join("runs"), dir.0.join("worst.html"));
    let err = {
        let _one = one_server_at_a_time();
        run_ok(&[
            "eval",
            "examples/nao/pfs_forward_walk.xml",
            "--metric",
            "walk",
            "--runs",
            "2",
            "--jobs",
            "1",
            "--duration",
            "3",
            "--record",
            runs.to_str().unwrap(),
            "--view",
            html.to_str().unwrap(),
        ])
    };
    assert!(err.contains("wrote 2 records into"), "{err}");
    let worst = err.split("the worst run's: ").nth(1).and_then(|r| r.split_whitespace().next()).expect("the worst run is named");
    let record = Record::read(runs.join(worst).to_str().unwrap()).unwrap();
    assert_eq!(record.producer, mdlc::view::Producer::Eval);
    assert!(record.frames.targets.is_some());
    for run in ["run-01.json", "run-02.json"] {
        Record::read(runs.join(run).to_str().unwrap()).unwrap();
    }
    check_page(&html, &record, "eval-walk-worst", 2.0);
}

#[test]
fn traces_of_the_nao_and_the_t1_on_the_ideal_plant_are_drawn_where_forward_kinematics_puts_them() {
    let dir = Scratch::new("viewer-trace");
    let (json, html) = (dir.0.join("trace.json"), dir.0.join("trace.html"));
    run_ok(&["trace", "examples/nao/kick.xml", "--record", json.to_str().unwrap(), "--view", html.to_str().unwrap()]);
    let record = Record::read(json.to_str().unwrap()).unwrap();
    assert_eq!(record.server, "ideal plant");
    check_page(&html, &record, "kick-ideal-plant", 1.0);
    // The T1's model is rcssservermj's own, read where the project's environment installed it.
    python_env();
    run_ok(&["trace", "examples/t1/squat.xml", "--record", json.to_str().unwrap(), "--view", html.to_str().unwrap()]);
    let record = Record::read(json.to_str().unwrap()).unwrap();
    assert!(record.model.as_ref().is_some_and(|m| m.bodies.len() > 20), "the T1's model is in its record");
    check_page(&html, &record, "squat-t1-ideal-plant", 1.0);
}

#[test]
fn a_page_whose_record_is_damaged_says_so_without_a_script_error() {
    let dir = Scratch::new("viewer-damaged");
    let (json, html) = (dir.0.join("trace.json"), dir.0.join("trace.html"));
    run_ok(&["trace", "examples/nao/kick.xml", "--duration", "0.5", "--record", json.to_str().unwrap(), "--view", html.to_str().unwrap()]);
    let page = std::fs::read_to_string(&html).unwrap();
    let start = page.find(r#"id="mdlc-record">"#).unwrap() + r#"id="mdlc-record">"#.len();
    let end = start + page[start..].find("</script>").unwrap();
    for (name, damaged) in
        [("not-json", "{\"format\": "), ("not-a-record", "{\"format\": \"svg\", \"version\": 1}"), ("newer", "{\"format\": \"mdlc-record\", \"version\": 99}")]
    {
        let path = dir.0.join(format!("{name}.html"));
        std::fs::write(&path, format!("{}{damaged}{}", &page[..start], &page[end..])).unwrap();
        let b = Browser::start(name);
        b.open(&path);
        b.wait_ready();
        let error = b.eval("return window.mdlcView.error;");
        assert!(error.as_str().is_some_and(|e| !e.is_empty()), "{name}: {error}");
        let shown = b.eval("return document.body.innerText;").as_str().unwrap_or("").to_string();
        assert!(shown.contains(error.as_str().unwrap()), "{name}: the page does not show its error: {shown}");
        let console = b.console();
        assert!(console.iter().all(|(level, m)| level != "SEVERE" || !m.contains("Uncaught")), "{name}: {console:?}");
    }
}

#[test]
fn view_refuses_what_is_not_a_record() {
    let dir = Scratch::new("viewer-cli");
    let garbage = dir.0.join("garbage.json");
    std::fs::write(&garbage, "{\"format\": \"svg\"}").unwrap();
    let cases: Vec<Vec<String>> = vec![
        vec!["view".into(), dir.0.display().to_string()],
        vec!["view".into(), garbage.display().to_string()],
        vec!["view".into(), dir.0.join("missing.json").display().to_string()],
        vec!["view".into(), garbage.display().to_string(), "-o".into(), "page.svg".into()],
        vec!["run".into(), "examples/nao/kick.xml".into(), "--view".into(), "kick.svg".into()],
        vec!["trace".into(), "examples/nao/kick.xml".into(), "--record".into(), "kick.txt".into()],
    ];
    let mut shown = String::new();
    for args in &cases {
        let out = mdlc(&args.iter().map(String::as_str).collect::<Vec<_>>(), None);
        let text = String::from_utf8_lossy(&out.stderr).replace(&dir.0.display().to_string(), "DIR");
        shown.push_str(&format!("$ mdlc {}\nexit: {:?}\n{text}\n", args.join(" ").replace(&dir.0.display().to_string(), "DIR"), out.status.code()));
    }
    insta::assert_snapshot!(shown);
}
