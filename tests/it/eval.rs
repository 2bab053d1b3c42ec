//! `mdlc eval`: every metric on the real rcssservermj with a known outcome (a standing robot
//! walks, sidesteps and turns at 0, an untouched ball travels 0 m, a robot placed lying has
//! fallen at once and does not stand up by standing still), and the usage errors. The real
//! SimSpark's are in simspark.rs.

use crate::support::{mdlc, one_server_at_a_time, server_executable, shown};
use serde_json::Value;

/// `mdlc eval ARGS --format json` on the managed server: its result object.
fn eval_json(args: &[&str]) -> Value {
    server_executable();
    let _one = one_server_at_a_time();
    let o = mdlc(&[&["eval"][..], args, &["--format", "json", "--jobs", "1"]].concat(), None);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "mdlc eval {args:?}: {stderr}");
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("not one JSON object ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

fn values(v: &Value) -> Vec<f64> {
    v["values"].as_array().expect("values").iter().map(|x| x.as_f64().expect("a number")).collect()
}

const STAND: &str = "examples/t1/stand.xml";

#[test]
fn a_standing_robot_walks_sidesteps_and_turns_at_zero() {
    for (metric, limit) in [("walk", 0.01), ("side", 0.01), ("turn", 0.5)] {
        let v = eval_json(&[STAND, "--metric", metric, "--runs", "2", "--duration", "5"]);
        assert_eq!((v["metric"].as_str(), v["runs"].as_u64(), v["falls"].as_u64()), (Some(metric), Some(2), Some(0)), "{v}");
        let got = values(&v);
        assert_eq!(got.len(), 2, "{v}");
        assert!(got.iter().all(|x| x.abs() < limit), "{metric}: {got:?}");
        // The window is from 2 s to the end, the runs' seeds 1 and 2.
        let d = &v["details"][1];
        assert_eq!((d["seed"].as_u64(), d["window_s"][0].as_f64()), (Some(2), Some(2.0)), "{v}");
        assert!(d["oscillation_deg_s"].as_f64().is_some_and(|o| o < 20.0), "{d}");
    }
}

#[test]
fn a_placed_ball_that_is_not_touched_travels_zero() {
    let v = eval_json(&[STAND, "--metric", "kick", "--runs", "1", "--duration", "2", "--ball", "1", "0"]);
    assert_eq!(v["unit"].as_str(), Some("m"));
    let got = values(&v);
    assert_eq!(got.len(), 1, "{v}");
    assert!(got[0] < 0.01, "{v}");
}

#[test]
fn a_robot_placed_lying_has_fallen_at_once_and_standing_still_does_not_get_it_up() {
    let v = eval_json(&[STAND, "--metric", "catch", "--start", "face-down", "--runs", "1", "--duration", "1"]);
    let got = values(&v);
    assert!(got.len() == 1 && got[0] <= 0.1, "{v}");
    assert_eq!(v["details"][0]["fell"]["how"].as_str(), Some("face"), "{v}");
    let v = eval_json(&[STAND, "--metric", "getup", "--start", "face-up", "--runs", "1", "--duration", "2"]);
    assert_eq!(values(&v), Vec::<f64>::new(), "{v}");
    assert_eq!(v["details"][0]["note"].as_str(), Some("the robot did not stand up"), "{v}");
    assert_eq!(v["mean"], Value::Null);
}

#[test]
fn the_nao_walks_forward_and_sideways_as_measured() {
    // docs/eval.md: 0.474 ± 0.002 m/s over 10 runs at the NAO file's gains; the corrected side
    // walk −0.138 m/s at kp 10 (SimSpark: 0.495 and 0.14).
    let v = eval_json(&["examples/nao/pfs_forward_walk.xml", "--metric", "walk", "--runs", "1", "--param", "kp=3"]);
    assert_eq!((v["robot"].as_str(), v["falls"].as_u64()), (Some("nao"), Some(0)), "{v}");
    assert!((0.42..0.53).contains(&values(&v)[0]), "{v}");
    let v = eval_json(&["examples/nao/side_walk_right.xml", "--metric", "side", "--runs", "1", "--param", "kp=10"]);
    assert_eq!(v["falls"].as_u64(), Some(0), "{v}");
    assert!((-0.16..-0.12).contains(&values(&v)[0]), "{v}");
}

#[test]
fn fcps_front_get_up_stands_the_nao_in_under_a_second() {
    // docs/eval.md: 0.92 ± 0.01 s over 4 runs, to FCP's crouched stance.
    let v = eval_json(&["tests/data/fcpcodebase/r0/Get_Up_Front.xml", "--metric", "getup", "--runs", "1", "--duration", "4"]);
    let got = values(&v);
    assert!(got.len() == 1 && (0.5..1.5).contains(&got[0]), "{v}");
    let h = &v["details"][0]["torso_height_m"];
    assert!(h["min"].as_f64().unwrap() < 0.2 && h["max"].as_f64().unwrap() > 0.27, "{v}");
}

#[test]
fn usage_errors_come_before_any_server_starts() {
    let walk = "examples/nao/pfs_forward_walk.xml";
    insta::assert_snapshot!("simspark_without_monitor", shown(&["eval", walk, "--metric", "walk", "--protocol", "simspark", "--server", "127.0.0.1:1"], None));
    insta::assert_snapshot!(
        "managed_server_and_protocol_disagree",
        shown(&["eval", walk, "--metric", "walk", "--server", "simspark", "--protocol", "rcssmj"], None)
    );
    insta::assert_snapshot!(
        "jobs_with_server",
        shown(&["eval", walk, "--metric", "walk", "--server", "127.0.0.1:1", "--monitor", "127.0.0.1:2", "--jobs", "2"], None)
    );
    insta::assert_snapshot!("server_without_monitor", shown(&["eval", walk, "--metric", "walk", "--server", "127.0.0.1:1"], None));
    insta::assert_snapshot!("no_metric", shown(&["eval", walk], None));
    insta::assert_snapshot!("bad_from", shown(&["eval", walk, "--metric", "walk", "--from", "-1"], None));
}
