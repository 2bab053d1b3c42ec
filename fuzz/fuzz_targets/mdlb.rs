//! The `.mdlb` loader on arbitrary bytes, for the NAO: it refuses or loads, never panics, and a
//! program it loads encodes to a file that loads again to the same program. Half the inputs are
//! taken as whole files (their checksum recomputed, so that mutations get past it), half as
//! bodies, wrapped in a valid header for the NAO and compressed, so that the fuzzer reaches the
//! decoder and the verifier and not only the inflater.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mdlc::bc::encode::{crc32, encode, seal, FLAG_FCP_STEP, FLAG_SOURCES, HEADER_LEN};
use mdlc::bc::load::load;
use mdlc::robot::Robot;
use std::sync::OnceLock;

fn nao() -> &'static (Robot, u64) {
    static NAO: OnceLock<(Robot, u64)> = OnceLock::new();
    NAO.get_or_init(|| {
        let robot = Robot::builtin("nao").expect("built in");
        let joints = mdlc::bc::program::joint_table(&robot);
        let sensors: Vec<String> = robot.sensors.iter().map(|s| s.name.clone()).collect();
        let digest = mdlc::bc::program::digest(&joints, &sensors);
        (robot, digest)
    })
}

/// `bytes` and their CRC-32.
fn sealed(mut bytes: Vec<u8>) -> Vec<u8> {
    let crc = crc32(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes
}

fuzz_target!(|data: &[u8]| {
    let (robot, digest) = nao();
    let Some((&mode, rest)) = data.split_first() else { return };
    let file = if mode & 1 == 0 && rest.len() >= HEADER_LEN + 4 {
        sealed(rest[..rest.len() - 4].to_vec())
    } else {
        let flags = if mode & 2 != 0 { FLAG_SOURCES } else { 0 } | if mode & 4 != 0 { FLAG_FCP_STEP } else { 0 };
        seal(flags, "nao", *digest, rest)
    };
    if let Ok(v) = load(&file, robot) {
        let again = load(&encode(v.program(), false), robot).expect("a loaded program encodes to a loadable file");
        assert_eq!(again, v);
    }
});
