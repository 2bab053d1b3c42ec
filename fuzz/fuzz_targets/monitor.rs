//! The monitor scene trackers of both servers on arbitrary bytes: a frame is applied whole or
//! refused, never panics; a refused frame leaves the tracked scene as it was, an accepted one
//! holds only finite positions and directions. Each dialect is tried fresh and after learning a
//! small full scene, so the bytes are also read as a diff against a known structure.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mdlc::net::scene::{Scene, SceneTracker};
use mdlc::robot::Protocol;

const SIMSPARK_FULL: &[u8] = b"((time 0)(play_mode 0))(RSG 0 1)((nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0.042 1)(nd StaticMesh (load models/soccerball.obj)))(nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)(nd TRF (SLT 0 -1 0 0 1 0 0 0 0 0 1 0 -3 1 0.38 1)(nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)(nd StaticMesh (load models/naobody0.obj) (resetMaterials matNum2 matLeft))))))";
const RCSSMJ_FULL: &[u8] = b"((RSMP 1 0)((gt 1 0)1.00)((sg 1 0)full(nd TRF(SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)(nd DSC(ball)(nd TRF(SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0.11 1)))(nd DSC(agent A 1)(nd TRF(SLT 1 0 0 0 0 1 0 0 0 0 1 0 -2 1 0.67 1)(nd)))))((gs 1 0)(time 0)(play_mode 0)(team_left A)(team_right B)))";

fn finite(s: &Scene) -> bool {
    s.ball.iter().flatten().chain(s.robots.iter().flat_map(|r| r.pos.iter().chain(&r.forward).chain(&r.left).chain(&r.up))).all(|v| v.is_finite())
        && s.sim_time.iter().chain(&s.play_time).all(|v| v.is_finite())
}

fuzz_target!(|data: &[u8]| {
    for (dialect, full) in [(Protocol::Simspark, SIMSPARK_FULL), (Protocol::Rcssmj, RCSSMJ_FULL)] {
        let fresh = SceneTracker::new(dialect);
        let mut learnt = SceneTracker::new(dialect);
        learnt.apply(full).expect("the seed scene is good");
        for mut t in [fresh, learnt] {
            let before = t.scene().clone();
            match t.apply(data) {
                Ok(_) => assert!(finite(t.scene()), "a non-finite pose was accepted"),
                Err(e) => {
                    assert!(e.offset <= data.len(), "error offset past the end");
                    assert_eq!(t.scene(), &before, "a refused frame changed the scene");
                }
            }
        }
    }
});
