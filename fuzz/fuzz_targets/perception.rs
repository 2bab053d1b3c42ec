//! The perception parser on arbitrary bytes, for a T1 (rcssservermj) and a NAO (SimSpark): it
//! parses or refuses, never panics; a refused message leaves the perception cleared, an accepted
//! one holds only finite numbers; the one-pass reading and the token-by-token one agree. The
//! frame reader on the same bytes never panics either.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mdlc::net::frame::FrameReader;
use mdlc::net::perception::{Perception, PerceptionParser};
use mdlc::robot::Robot;
use std::sync::OnceLock;

fn parsers() -> &'static [PerceptionParser; 2] {
    static P: OnceLock<[PerceptionParser; 2]> = OnceLock::new();
    P.get_or_init(|| {
        let robot = |name| Robot::builtin(name).expect("built in");
        [PerceptionParser::new(&robot("t1"), "Recorder"), PerceptionParser::new(&robot("nao"), "Recorder")]
    })
}

fn finite(p: &Perception) -> bool {
    let all = |v: &[f64]| v.iter().all(|x| x.is_finite());
    p.time.iter().chain(&p.game_time).all(|x| x.is_finite())
        && [p.gyro, p.acc, p.pos].iter().flatten().all(|v| all(v))
        && p.quat.iter().all(|v| all(v))
        && p.joints.iter().all(|j| j.angle.iter().chain(&j.velocity).all(|x| x.is_finite()))
        && [p.touch.left, p.touch.right, p.touch.left_toe, p.touch.right_toe].iter().flatten().all(|x| x.is_finite())
        && [p.frp.left, p.frp.right, p.frp.left_toe, p.frp.right_toe].iter().flatten().all(|f| all(&f.c) && all(&f.f))
}

fuzz_target!(|data: &[u8]| {
    for parser in parsers() {
        let (mut p, mut general) = (parser.perception(), parser.perception());
        let r = parser.parse(data, &mut p);
        assert_eq!(r, parser.parse_general(data, &mut general), "the two readings disagree");
        assert_eq!(p, general, "the two readings disagree");
        match r {
            Ok(()) => assert!(finite(&p), "a non-finite value was accepted"),
            Err(e) => {
                assert!(e.offset <= data.len(), "error offset past the end");
                assert_eq!(p, parser.perception(), "a refused message left values behind");
            }
        }
    }
    let mut frames = FrameReader::new(data, 1 << 12);
    while let Ok(frame) = frames.read_frame() {
        let mut p = parsers()[0].perception();
        let _ = parsers()[0].parse(frame, &mut p);
    }
});
