//! `mdlc run` and `mdlc trace` from the command line, without a server: what is refused before
//! any server starts (and in which order), and the per-joint table of `mdlc trace`. Snapshots of
//! the exit status, standard output and standard error.

use crate::support::shown;

/// A T1 behavior with an error (a target outside the knee's range) and a warning.
const T1_WITH_ERRORS: &[u8] = br#"<behavior name="bad" type="slot" robot="t1">
  <slot name="a" delta="500">
    <move id="LKnee" angle="170"/>
    <move id="RKnee" angle="20" kp="-1"/>
  </slot>
</behavior>
"#;

/// A NAO behavior with a warning only (a negative gain).
const NAO_WITH_A_WARNING: &[u8] = br#"<behavior name="warned" type="slot">
  <slot name="a" delta="500">
    <move id="9" angle="-60" kp="-1"/>
  </slot>
</behavior>
"#;

#[test]
fn a_file_with_errors_prints_them_and_exits_1_before_any_server_starts() {
    insta::assert_snapshot!(shown(&["run", "-"], Some(T1_WITH_ERRORS)));
}

#[test]
fn a_fatal_usage_error_comes_first_before_the_files_warnings() {
    // A managed SimSpark speaks its own protocol: said at once, exit 2, nothing about the file.
    insta::assert_snapshot!(shown(&["run", "-", "--robot", "nao", "--server", "simspark", "--protocol", "rcssmj"], Some(NAO_WITH_A_WARNING)));
}

#[test]
fn a_robot_without_pd_gains_is_refused_before_any_server_starts() {
    let src = br#"<behavior name="look" type="slot"><slot name="a" delta="500"><move id="HeadYaw" angle="20"/></slot></behavior>"#;
    insta::assert_snapshot!("no_pd_position", shown(&["run", "-", "--robot", "tests/fixtures/robots/no_pd.toml"], Some(src)));
    insta::assert_snapshot!("no_pd_velocity", shown(&["run", "-", "--robot", "tests/fixtures/robots/no_pd.toml", "--control", "velocity"], Some(src)));
}

#[test]
fn a_monitor_port_is_for_simspark_alone() {
    insta::assert_snapshot!("run_monitor_on_rcssservermj", shown(&["run", "examples/t1/squat.xml", "--monitor", "127.0.0.1:1"], None));
}

#[test]
fn joints_must_name_joints_of_the_robot_and_run_takes_them_only_with_plot() {
    insta::assert_snapshot!("trace_unknown_joint", shown(&["trace", "examples/t1/squat.xml", "--robot", "t1", "--joints", "LKnee,Knee"], None));
    insta::assert_snapshot!("run_joints_without_plot", shown(&["run", "examples/t1/squat.xml", "--joints", "LKnee"], None));
}

#[test]
fn trace_prints_a_table_per_commanded_joint() {
    insta::assert_snapshot!("trace_table_t1_squat", shown(&["trace", "examples/t1/squat.xml", "--robot", "t1"], None));
    insta::assert_snapshot!("trace_table_kick", shown(&["trace", "examples/nao/kick.xml"], None));
    insta::assert_snapshot!("trace_table_k1_arms", shown(&["trace", "tests/fixtures/fourier/pass/k1.xml", "--robot", "k1", "--duration", "2"], None));
    insta::assert_snapshot!("trace_table_chosen_joints", shown(&["trace", "examples/t1/squat.xml", "--robot", "t1", "--joints", "RKnee,q_llj4"], None));
}

#[test]
fn a_behavior_to_follow_a_gait_that_never_ends_is_refused_before_any_server_starts() {
    // The gait runs until stopped, so the stand would never start: said, exit 2.
    insta::assert_snapshot!("then_after_a_gait", shown(&["run", "examples/nao/odw_forward.xml", "--then", "examples/nao/stand.xml"], None));
    insta::assert_snapshot!(
        "eval_then_after_a_gait",
        shown(
            &[
                "eval",
                "examples/nao/odw_forward.xml",
                "--metric",
                "walk",
                "--then",
                "examples/nao/stand.xml",
                "--server",
                "127.0.0.1:1",
                "--monitor",
                "127.0.0.1:2"
            ],
            None
        )
    );
}

#[test]
fn compare_needs_a_robot_that_runs_on_both_servers() {
    insta::assert_snapshot!("compare_t1", shown(&["compare", "examples/t1/stand.xml", "--from", "rcssservermj"], None));
}

#[test]
fn several_behaviors_in_a_row_are_refused_where_one_would_never_start_or_the_ball_cannot_be_placed() {
    insta::assert_snapshot!("run_walk_then_kick_without_switch_after", shown(&["run", "examples/nao/pfs_forward_walk.xml", "examples/nao/kick.xml"], None));
    // The second of three never starts: named.
    insta::assert_snapshot!(
        "run_kick_walk_kick",
        shown(&["run", "examples/nao/kick.xml", "examples/nao/pfs_forward_walk.xml", "examples/nao/kick.xml", "--then", "examples/nao/stand.xml"], None)
    );
    insta::assert_snapshot!("run_ball_one_value", shown(&["run", "examples/nao/kick.xml", "--ball", "0.2"], None));
    insta::assert_snapshot!("run_ball_without_monitor", shown(&["run", "examples/nao/kick.xml", "--ball", "--server", "127.0.0.1:1"], None));
    insta::assert_snapshot!("run_switch_after_zero", shown(&["run", "examples/nao/kick.xml", "--switch-after", "0"], None));
}
