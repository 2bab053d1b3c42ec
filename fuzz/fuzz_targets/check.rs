//! The whole pipeline of `mdlc check` (detect, parse, lower, check) on arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mdlc::driver::{self, Options};
use mdlc::robot::Robot;

fuzz_target!(|data: &[u8]| {
    thread_local! {
        static NAO: Robot = Robot::builtin("nao").expect("built in");
    }
    NAO.with(|robot| {
        let checked = driver::check(data, robot, &Options::default());
        assert!(checked.diags.iter().all(|d| d.code != mdlc::diag::INTERNAL));
        let _ = mdlc::diag::render_human("fuzz", &checked.src, &checked.diags, Default::default());
    });
});
