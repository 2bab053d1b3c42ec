//! `mdlc optimize`: the usage errors (snapshots, no server starts), the write-back of found
//! values (a snapshot, checked clean), one small search on the real server with its record, its
//! write-back and a resume that asks for exactly what the uninterrupted search asked, and the same
//! jobs on a local Ray cluster (a head on 127.0.0.1 with 2 CPUs, started and stopped here by pid).
//! The algorithms themselves, their determinism and resume by replay are tested on analytic
//! objectives in `src/optimize/` (no server).

use crate::support::{mdlc, one_server_at_a_time, python_env, root, server_executable, shown};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SIDE: &str = "examples/nao/side_walk_left.xml";

/// The arguments of a small search: 2 s of side walk measured from 1 s, one run.
fn small(dir: &Path, budget: &str) -> Vec<String> {
    ["optimize", SIDE, "--metric", "side", "--algorithm", "hc", "--budget", budget, "--runs", "1", "--duration", "2", "--from", "1", "--jobs", "2", "--dir"]
        .iter()
        .map(|s| s.to_string())
        .chain([dir.to_string_lossy().into_owned()])
        .collect()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mdlc-it-optimize-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    d
}

fn run_ok(args: &[String]) -> String {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = mdlc(&a, None);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "mdlc {args:?}:\n{}\n{stderr}", String::from_utf8_lossy(&o.stdout));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// evals.csv's rows, sorted by evaluation (jobs finish in any order).
fn rows(dir: &Path) -> Vec<Vec<String>> {
    let text = fs::read_to_string(dir.join("evals.csv")).expect("evals.csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("eval,generation,seed,kp,kd,run1,falls,score"));
    let mut rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    rows.sort_by_key(|r| r[0].parse::<u64>().expect("an evaluation number"));
    rows
}

#[test]
fn usage_errors_are_reported_before_any_server_starts() {
    let side = |extra: &[&str]| shown(&[&["optimize", SIDE, "--metric", "side", "--algorithm", "hc"][..], extra].concat(), None);
    insta::assert_snapshot!("optimize_budget_zero", side(&["--budget", "0"]));
    insta::assert_snapshot!("optimize_bad_time", side(&["--time", "soon"]));
    insta::assert_snapshot!("optimize_no_range", side(&["--space", "tests/optimize/no_range.toml"]));
    insta::assert_snapshot!("optimize_space_typo", side(&["--space", "tests/optimize/typo.toml"]));
    insta::assert_snapshot!("optimize_space_not_toml", side(&["--space", "tests/optimize/not_toml.toml"]));
    insta::assert_snapshot!("optimize_space_outside", side(&["--space", "tests/optimize/outside.toml"]));
    insta::assert_snapshot!("optimize_space_missing", side(&["--space", "tests/optimize/missing.toml"]));
    insta::assert_snapshot!("optimize_dir_not_empty", side(&["--dir", "tests/optimize"]));
    insta::assert_snapshot!("optimize_ga_population", shown(&["optimize", SIDE, "--metric", "side", "--algorithm", "ga", "--population", "1"], None));
    insta::assert_snapshot!("optimize_fall_penalty", side(&["--fall-penalty", "-1"]));
    insta::assert_snapshot!("optimize_sigma_zero", side(&["--sigma", "0"]));
    insta::assert_snapshot!("optimize_two_servers_on_a_cluster", side(&["--server", "rcssservermj,simspark", "--cluster", "ray://127.0.0.1:1"]));
    insta::assert_snapshot!("optimize_nothing_to_search", shown(&["optimize", "examples/nao/example1.xml", "--metric", "kick", "--algorithm", "cmaes"], None));
    insta::assert_snapshot!("optimize_no_metric", shown(&["optimize", SIDE, "--algorithm", "hc"], None));
    insta::assert_snapshot!("optimize_resume_not_a_search", shown(&["optimize", "--resume", "tests/optimize"], None));
    insta::assert_snapshot!("optimize_resume_missing", shown(&["optimize", "--resume", "tests/optimize/no-such-search"], None));
    insta::assert_snapshot!("optimize_resume_with_metric", shown(&["optimize", "--resume", "tests/optimize", "--metric", "walk"], None));
    insta::assert_snapshot!("eval_params_not_json", shown(&["eval", SIDE, "--metric", "side", "--params", "{kp: 3}"], None));
    insta::assert_snapshot!("eval_params_twice", shown(&["eval", SIDE, "--metric", "side", "--param", "kp=3", "--params", "{\"kp\": 4}"], None));
    insta::assert_snapshot!("eval_params_unknown", shown(&["eval", SIDE, "--metric", "side", "--params", "{\"kq\": 4}"], None));
    // None of them made a search directory.
    assert!(!root().join("side_walk_left.optimize").exists());
}

#[test]
fn found_values_are_written_into_the_text_and_check_clean() {
    let src = fs::read_to_string(root().join(SIDE)).unwrap();
    let provenance = ["Parameters found by mdlc optimize for examples/nao/side_walk_left.xml.".to_string(), "Measured: score -0.05 (a test).".to_string()];
    let out = mdlc::optimize::writeback::write_back(&src, &[("kp".into(), 4.318_750_000_000_001), ("kd".into(), 0.0)], &provenance).unwrap();
    insta::assert_snapshot!("optimize_write_back", out);
    let robot = mdlc::target::default_robot();
    let (checked, _) = mdlc::driver::check_for(out.as_bytes(), None, &mdlc::driver::Options::default());
    assert!(!checked.diags.iter().any(|d| d.is_error()), "{:?}", checked.diags);
    let params = mdlc::driver::preview(out.as_bytes(), Some(&robot), &mdlc::driver::Options::default()).params.unwrap();
    let value = |n: &str| params.iter().find(|p| p.name == n).and_then(|p| p.value);
    assert_eq!((value("kp"), value("kd"), value("T")), (Some(4.318_750_000_000_001), Some(0.0), Some(0.4)));
    // Only the two values and the header's text differ from the source.
    let changed: Vec<&str> = out.lines().filter(|l| !src.lines().any(|s| s == *l)).collect();
    assert_eq!(
        changed,
        [
            "  Parameters found by mdlc optimize for examples/nao/side_walk_left.xml.",
            "  Measured: score -0.05 (a test).",
            "    <param name=\"kp\" value=\"4.318750000000001\" min=\"0\" max=\"30\" />",
            "    <param name=\"kd\" value=\"0\" min=\"0\" max=\"2\" />",
        ]
    );
    assert_eq!(out.lines().count(), src.lines().count() + 4);
}

/// The values `--out` wrote, by parameter.
fn written(path: &Path, name: &str) -> f64 {
    let text = fs::read_to_string(path).unwrap();
    let params = mdlc::driver::preview(text.as_bytes(), None, &mdlc::driver::Options::default()).params.unwrap();
    params.iter().find(|p| p.name == name).and_then(|p| p.value).unwrap()
}

#[test]
fn a_small_search_on_the_real_server_records_resumes_and_writes_back() {
    server_executable();
    let _one = one_server_at_a_time();
    let whole = scratch("whole");
    let out = whole.with_extension("xml");
    let mut args = small(&whole, "4");
    args.extend(["--out".to_string(), out.to_string_lossy().into_owned()]);
    let stdout = run_ok(&args);
    let all = rows(&whole);
    assert_eq!(all.iter().map(|r| r[0].as_str()).collect::<Vec<_>>(), ["0", "1", "2", "3"], "every evaluation once");
    // The first candidate is the file's values; every row measured its run, with the score it says.
    assert_eq!((all[0][3].as_str(), all[0][4].as_str()), ("12", "0.1"));
    for r in &all {
        let (v, score): (f64, f64) = (r[5].parse().unwrap(), r[7].parse().unwrap());
        assert_eq!(score, -v + if r[6] == "1" { 1.0 } else { 0.0 }, "{r:?}");
    }
    let state: serde_json::Value = serde_json::from_str(&fs::read_to_string(whole.join("state.json")).unwrap()).unwrap();
    let best = all.iter().min_by(|a, b| a[7].parse::<f64>().unwrap().total_cmp(&b[7].parse().unwrap())).unwrap();
    assert_eq!(state["best"]["eval"].to_string(), best[0]);
    assert_eq!(state["evaluations"], 4);
    // The written-back file checks clean and holds the best values.
    let check = mdlc(&["check", &out.to_string_lossy()], None);
    assert_eq!(check.status.code(), Some(0), "{}", String::from_utf8_lossy(&check.stderr));
    assert_eq!((written(&out, "kp"), written(&out, "kd")), (best[3].parse().unwrap(), best[4].parse().unwrap()));
    assert!(fs::read_to_string(&out).unwrap().contains("Algorithm: hill climbing (hc: 20 neighbours, step 0.1), seed 1, budget 4 evaluations"));
    assert!(fs::read_to_string(whole.join("fitness.svg")).is_err(), "no generation is complete: no figure yet");
    // Numbered as evals.csv numbers it; the figure not promised before it is drawn.
    assert!(stdout.contains(&format!("best: evaluation {} (generation 0; numbered as in evals.csv, from 0)", best[0])), "{stdout}");
    assert!(stdout.contains(": evals.csv, state.json\n"), "{stdout}");

    // Stopped after 2, resumed to 4: the same candidates with the same seeds, none twice. (The
    // values themselves repeat only up to the server's warm start, docs/eval.md.)
    let cut = scratch("cut");
    run_ok(&small(&cut, "2"));
    assert_eq!(rows(&cut).len(), 2);
    // The search's --jobs 2 is kept: not said again.
    let settings: serde_json::Value = serde_json::from_str(&fs::read_to_string(cut.join("settings.json")).unwrap()).unwrap();
    assert_eq!(settings["job"]["jobs"], 2, "{settings}");
    let o = mdlc(&["optimize", "--resume", &cut.to_string_lossy(), "--budget", "4"], None);
    let (resumed, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success() && resumed.contains("4 evaluations, 0 generations complete"), "{resumed}{err}");
    assert!(err.contains("2 at once"), "{err}");
    // Off a terminal, a line as soon as the first evaluation is in.
    assert!(err.contains("optimize: generation 0, 3/4 evaluations"), "{err}");
    let again = rows(&cut);
    let key = |rows: &[Vec<String>]| rows.iter().map(|r| r[..5].to_vec()).collect::<Vec<_>>();
    assert_eq!(key(&again), key(&all));
    for d in [&whole, &cut] {
        let _ = fs::remove_dir_all(d);
    }
    let _ = fs::remove_file(&out);
}

#[test]
fn on_simspark_k_servers_search_resume_and_write_back_alike() {
    crate::support::simspark();
    let _one = one_server_at_a_time();
    let cut = scratch("simspark");
    let out = cut.with_extension("xml");
    let mut first = small(&cut, "2");
    first.extend(["--server".to_string(), "simspark".into()]);
    let said = run_ok(&first);
    assert_eq!(rows(&cut).len(), 2, "{said}");
    let settings = fs::read_to_string(cut.join("settings.json")).unwrap();
    assert!(settings.contains("\"servers\": [\n      \"simspark\"\n    ]"), "{settings}");
    // Resumed, the search goes on on SimSpark (its settings say so), two servers at once.
    let resume = ["optimize", "--resume", &cut.to_string_lossy(), "--budget", "4", "--jobs", "2", "--out", &out.to_string_lossy()].map(String::from);
    let resumed = run_ok(&resume);
    assert!(resumed.contains("4 evaluations, 0 generations complete"), "{resumed}");
    let all = rows(&cut);
    assert_eq!(all.iter().map(|r| r[0].as_str()).collect::<Vec<_>>(), ["0", "1", "2", "3"]);
    // A side walk on SimSpark moves (the left walk at its file's gains: 0.152 m/s, docs/eval.md).
    assert!(all.iter().any(|r| r[5].parse::<f64>().unwrap() > 0.05), "{all:?}");
    let text = fs::read_to_string(&out).unwrap();
    assert!(text.contains("Measured on simspark: score"), "{text}");
    assert_eq!(mdlc(&["check", &out.to_string_lossy()], None).status.code(), Some(0));
    let _ = fs::remove_dir_all(&cut);
    let _ = fs::remove_file(&out);
}

#[test]
fn a_candidate_scored_on_both_servers_counts_the_runs_of_both_at_its_worst() {
    crate::support::simspark();
    server_executable();
    let _one = one_server_at_a_time();
    let cut = scratch("both");
    let out = cut.with_extension("xml");
    let mut args = small(&cut, "2");
    args.extend(["--server", "rcssservermj,simspark", "--out", &out.to_string_lossy()].map(String::from));
    let said = run_ok(&args);
    let text = fs::read_to_string(cut.join("evals.csv")).expect("evals.csv");
    let mut lines = text.lines();
    // One run on each server: run1 on rcssservermj, run2 on SimSpark.
    assert_eq!(lines.next(), Some("eval,generation,seed,kp,kd,run1,run2,falls,score"), "{said}");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|c| c.parse().expect("a number")).collect()).collect();
    assert_eq!(rows.len(), 2, "{text}");
    for r in &rows {
        let (on_model, on_simspark, falls, score) = (r[5], r[6], r[7], r[8]);
        // The two servers' side walks differ (0.167 and 0.152 m/s at the file's gains over 12 s).
        assert!(on_model > 0.05 && on_simspark > 0.05 && on_model != on_simspark, "{text}");
        assert_eq!((falls, score), (0.0, -on_model.min(on_simspark)), "{text}");
    }
    let written = fs::read_to_string(&out).unwrap();
    assert!(written.contains("Measured on rcssservermj and simspark (the runs of both): score"), "{written}");
    let _ = fs::remove_dir_all(&cut);
    let _ = fs::remove_file(&out);
}

/// A free loopback port.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// Every descendant of `pid` (from /proc), children first.
fn descendants(pid: u32) -> Vec<u32> {
    let mut out = Vec::new();
    let Ok(tasks) = fs::read_dir(format!("/proc/{pid}/task")) else { return out };
    for t in tasks.flatten() {
        let children = fs::read_to_string(t.path().join("children")).unwrap_or_default();
        for c in children.split_whitespace().filter_map(|c| c.parse::<u32>().ok()) {
            out.push(c);
            out.extend(descendants(c));
        }
    }
    out
}

/// A Ray head on 127.0.0.1 that this test started: stopped by its pid (and, if it lingers, its
/// processes by theirs).
struct RayHead {
    child: Child,
    temp: PathBuf,
}

impl RayHead {
    fn start(gcs: u16, client: u16) -> RayHead {
        let venv = python_env();
        // Short: Ray's socket paths must fit in 107 bytes.
        let temp = PathBuf::from(format!("/tmp/mdlc-ray-{}", std::process::id()));
        let _ = fs::remove_dir_all(&temp);
        fs::create_dir_all(&temp).unwrap();
        let log = fs::File::create(temp.join("head.log")).unwrap();
        let child = Command::new(venv.join("bin/ray"))
            .args(["start", "--head", "--block", "--node-ip-address", "127.0.0.1", "--num-cpus", "2", "--include-dashboard", "false", "--disable-usage-stats"])
            .args(["--port", &gcs.to_string(), "--ray-client-server-port", &client.to_string(), "--temp-dir"])
            .arg(&temp)
            // Ray's single-machine mode: every address it advertises is the loopback one.
            .env("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
            .stdin(Stdio::null())
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .expect("ray starts");
        RayHead { child, temp }
    }

    fn wait_ready(&mut self, client: u16) {
        let t0 = Instant::now();
        while std::net::TcpStream::connect(("127.0.0.1", client)).is_err() {
            if let Ok(Some(status)) = self.child.try_wait() {
                panic!("the Ray head ended ({status}): {}", fs::read_to_string(self.temp.join("head.log")).unwrap_or_default());
            }
            assert!(t0.elapsed() < Duration::from_secs(120), "the Ray head did not listen within 120 s");
            std::thread::sleep(Duration::from_millis(250));
        }
    }
}

impl Drop for RayHead {
    fn drop(&mut self) {
        let pid = self.child.id();
        let family = descendants(pid);
        // SAFETY: kill(2) has no memory-safety preconditions; the pid is our own child's.
        unsafe { libc::kill(pid as i32, libc::SIGTERM) };
        let t0 = Instant::now();
        while self.child.try_wait().ok().flatten().is_none() && t0.elapsed() < Duration::from_secs(45) {
            std::thread::sleep(Duration::from_millis(200));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        for p in family {
            if Path::new(&format!("/proc/{p}")).exists() {
                // SAFETY: as above; a process the head we started started.
                unsafe { libc::kill(p as i32, libc::SIGKILL) };
            }
        }
        let _ = fs::remove_dir_all(&self.temp);
    }
}

#[test]
fn on_a_ray_cluster_the_same_jobs_run_as_tasks() {
    server_executable();
    let _one = one_server_at_a_time();
    let (gcs, client) = (free_port(), free_port());
    let mut head = RayHead::start(gcs, client);
    head.wait_ready(client);
    let dir = scratch("ray");
    let mut args = small(&dir, "2");
    args.extend(["--cluster".to_string(), format!("ray://127.0.0.1:{client}")]);
    let stdout = run_ok(&args);
    drop(head);
    let r = rows(&dir);
    assert_eq!(r.iter().map(|r| r[0].as_str()).collect::<Vec<_>>(), ["0", "1"]);
    // The same candidates and seeds as on local servers (hill climbing's first generation does
    // not depend on scores), each measured.
    assert_eq!((r[0][3].as_str(), r[0][4].as_str()), ("12", "0.1"));
    assert!(r.iter().all(|row| row[5].parse::<f64>().is_ok()), "{r:?}");
    assert!(stdout.contains("2 evaluations, 0 generations complete"), "{stdout}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_param_holds_its_value_through_the_search_and_the_json_result_says_what_was_found() {
    server_executable();
    let _one = one_server_at_a_time();
    let dir = scratch("param");
    let mut args = small(&dir, "3");
    args.extend(["--param", "kd=0.2", "--format", "json"].map(String::from));
    let v: serde_json::Value = serde_json::from_str(&run_ok(&args)).expect("one JSON object");
    assert_eq!(
        (v["metric"].as_str(), v["algorithm"].as_str(), v["evaluations"].as_u64(), v["ended"].as_str()),
        (Some("side"), Some("hc"), Some(3), Some("budget")),
        "{v}"
    );
    let best = &v["best"];
    // kd is held, kp searched: every evaluation ran with kd 0.2, and the record searches kp alone.
    assert_eq!(best["values"]["kd"].as_f64(), Some(0.2), "{v}");
    assert!(best["values"]["kp"].as_f64().is_some_and(|kp| (0.0..=30.0).contains(&kp)), "{v}");
    assert_eq!(best["runs"].as_array().map(Vec::len), Some(1), "{v}");
    let header = fs::read_to_string(dir.join("evals.csv")).unwrap();
    assert!(header.starts_with("eval,generation,seed,kp,run1,falls,score\n"), "{header}");
    let _ = fs::remove_dir_all(&dir);
    // A name the file does not have is refused before anything runs.
    let o = mdlc(&["optimize", SIDE, "--metric", "side", "--algorithm", "hc", "--param", "kq=1"], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--param"), "{}", String::from_utf8_lossy(&o.stderr));
}
