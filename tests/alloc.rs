//! Nothing per cycle allocates once warm: reading a frame, parsing a perception and encoding an
//! action, for both servers, and applying a monitor diff, on messages from tests/data/recordings;
//! and a tick of the engine, on behaviors of every kind.
//! A separate test binary because it installs a counting global allocator; one test function, so
//! no other test thread allocates while it counts.

use mdlc::net::action::{ActionEncoder, PdTarget};
use mdlc::net::frame::{FrameReader, FrameWriter};
use mdlc::net::perception::PerceptionParser;
use mdlc::robot::Robot;
use std::io::Cursor;

#[path = "common/counting.rs"]
mod counting;
use counting::allocations_during;

fn server_messages(name: &str) -> Vec<String> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/recordings").join(name);
    std::fs::read_to_string(path)
        .expect("the recording is readable")
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|v| v["dir"] == "server")
        .map(|v| v["msg"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn a_warm_codec_allocates_nothing() {
    for (robot, file) in [("t1", "rcssservermj_t1_squat.jsonl"), ("nao", "simspark_nao_bend.jsonl")] {
        let robot = Robot::builtin(robot).unwrap();
        let msgs = server_messages(file);
        let parser = PerceptionParser::new(&robot, "Recorder");
        let mut p = parser.perception();
        let mut enc = ActionEncoder::new(&robot).unwrap();
        let n = robot.joints.len();
        let targets = vec![PdTarget { q: 11.5, dq: -3.25, kp: 150.0, kd: 3.0, tau: 0.0 }; n];
        let omega = vec![12.5; n];

        let mut w = FrameWriter::new(Vec::new());
        for m in &msgs {
            w.write_frame(m.as_bytes()).unwrap();
        }
        let stream = w.into_inner();
        let mut reader = FrameReader::new(Cursor::new(stream.as_slice()), 1 << 16);
        // Warm: the frame buffer grows to the largest message; the first cycle sizes the action.
        let largest = msgs.iter().map(String::len).max().unwrap();
        let warm = msgs.iter().position(|m| m.len() == largest).unwrap();
        for _ in 0..=warm {
            reader.read_frame().unwrap();
        }
        let _ = enc.rcssmj(&targets, None).is_ok() || enc.simspark(&omega, None).is_ok();
        let mut out = FrameWriter::new(Vec::with_capacity(1 << 16));
        out.write_frame(&[b'x'; 4096]).unwrap();
        out.get_mut().clear();

        let mut frames = 0;
        let count = allocations_during(|| {
            for m in &msgs {
                parser.parse(m.as_bytes(), &mut p).unwrap();
                assert!(p.time.is_some());
            }
            // Failing parses allocate nothing either.
            assert!(parser.parse(b"(HJ (n hj1) (ax nan))", &mut p).is_err());
            while let Ok(frame) = reader.read_frame() {
                parser.parse(frame, &mut p).unwrap();
                frames += 1;
            }
            for _ in 0..50 {
                let msg = match enc.protocol() {
                    mdlc::robot::Protocol::Rcssmj => enc.rcssmj(&targets, None).unwrap(),
                    mdlc::robot::Protocol::Simspark => enc.simspark(&omega, None).unwrap(),
                };
                out.write_frame(msg).unwrap();
                out.get_mut().clear();
            }
        });
        assert_eq!(frames, msgs.len() - warm - 1);
        assert_eq!(count, 0, "{file}: allocations in the warm loop");
    }

    // The monitor's scene tracker: once a full scene is learnt and one diff has sized the
    // buffers, every diff of the SimSpark monitor recording applies without allocating.
    let msgs = server_messages("simspark_monitor_nao_walk.jsonl");
    let mut tracker = mdlc::net::scene::SceneTracker::new(mdlc::robot::Protocol::Simspark);
    for m in &msgs[..3] {
        tracker.apply(m.as_bytes()).unwrap();
    }
    let count = allocations_during(|| {
        for m in &msgs[3..] {
            assert_eq!(tracker.apply(m.as_bytes()).unwrap(), mdlc::net::scene::FrameKind::Diff);
        }
        // Refused diffs allocate nothing either.
        assert!(tracker.apply(&msgs[3].as_bytes()[..2000]).is_err());
    });
    assert_eq!(count, 0, "monitor diffs: allocations once warm");

    // The engine: a tick allocates nothing, from the first on, through phase changes, a
    // preparation program and repetitions.
    let nao = Robot::builtin("nao").unwrap();
    let program = |file: &str| {
        let src = std::fs::read(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
        let checked = mdlc::driver::check(&src, &nao, &mdlc::driver::Options::default());
        mdlc::bc::load::verify(mdlc::bc::compile::compile(&checked.motion.unwrap(), &nao).unwrap()).unwrap()
    };
    let runs = [
        ("examples/nao/kick.xml", Some("examples/nao/example1.xml")),
        ("examples/nao/pfs_forward_walk.xml", None),
        ("examples/nao/bend_stretch.step", None),
        ("examples/nao/odw_forward.xml", None),
        ("tests/fixtures/odw/pass/steered.xml", None),
        ("tests/data/fcpcodebase/r0/Get_Up_Front.xml", None),
    ];
    for (main, prep) in runs {
        let config = mdlc::vm::Config { repeat: Some(2), ..mdlc::vm::Config::default() };
        let mut engine = mdlc::vm::Engine::new(program(main), prep.map(program), config);
        let sensors: Vec<mdlc::vm::Sensors> = (0..600)
            .map(|k| mdlc::vm::Sensors {
                time: k as f64 * mdlc::vm::CYCLE,
                joints: vec![(k % 7) as f64; nao.joints.len()],
                sensors: vec![0.5; nao.sensors.len()],
            })
            .collect();
        let count = allocations_during(|| {
            for s in &sensors {
                engine.tick(s);
            }
        });
        assert_eq!(count, 0, "{main}: allocations in the engine's ticks");
    }
}
