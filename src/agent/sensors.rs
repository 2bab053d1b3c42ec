//! The engine's sensors read from a perception: where each of the robot's sensors comes from.

use super::RunError;
use crate::net::{Feet, Perception};
use crate::robot::Robot;

/// Where each of the robot's sensors comes from in a perception.
#[derive(Clone, Copy, Debug)]
pub(super) enum Source {
    Gyro(usize),
    Acc(usize),
    Pos(usize),
    /// Foot force (z) on SimSpark, touch on rcssservermj; 0 without contact.
    Foot(FootName),
}

#[derive(Clone, Copy, Debug)]
pub(super) enum FootName {
    Left,
    Right,
    LeftToe,
    RightToe,
}

pub(super) fn sources(robot: &Robot) -> Result<Vec<Source>, RunError> {
    let axis = |c: &str| match c {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        _ => None,
    };
    robot
        .sensors
        .iter()
        .map(|s| {
            let (group, part) = s.name.split_once('.').unwrap_or((&s.name, ""));
            let source = match group {
                "gyro" => axis(part).map(Source::Gyro),
                "acc" => axis(part).map(Source::Acc),
                "pos" => axis(part).map(Source::Pos),
                "frp" | "touch" => match part {
                    "lf" => Some(Source::Foot(FootName::Left)),
                    "rf" => Some(Source::Foot(FootName::Right)),
                    "lf1" => Some(Source::Foot(FootName::LeftToe)),
                    "rf1" => Some(Source::Foot(FootName::RightToe)),
                    _ => None,
                },
                _ => None,
            };
            source.ok_or_else(|| {
                RunError::Setup(format!(
                    "robot `{}` declares sensor `{}`, which no server perception supplies (known: gyro.x|y|z, acc.x|y|z, pos.x|y|z, frp.lf|rf|lf1|rf1, touch.lf|rf)",
                    robot.name, s.name
                ))
            })
        })
        .collect()
}

/// Updates the sensor values present in `p`; absent ones keep their last value (0 at first).
pub(super) fn read_sensors(p: &Perception, sources: &[Source], out: &mut [f64]) {
    for (v, s) in out.iter_mut().zip(sources) {
        let value = match *s {
            Source::Gyro(k) => p.gyro.map(|g| g[k]),
            Source::Acc(k) => p.acc.map(|a| a[k]),
            Source::Pos(k) => p.pos.map(|a| a[k]),
            // SimSpark sends FRP only while in contact: absent is 0 N.
            Source::Foot(f) => Some(foot(&p.touch, f).unwrap_or_else(|| foot(&p.frp, f).map_or(0.0, |r| r.f[2]))),
        };
        if let Some(x) = value.filter(|x| x.is_finite()) {
            *v = x;
        }
    }
}

pub(super) fn foot<T: Copy>(feet: &Feet<T>, f: FootName) -> T {
    match f {
        FootName::Left => feet.left,
        FootName::Right => feet.right,
        FootName::LeftToe => feet.left_toe,
        FootName::RightToe => feet.right_toe,
    }
}
