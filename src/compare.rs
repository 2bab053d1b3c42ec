//! Two runs of the same commands compared (`mdlc compare`): how far apart the joints and the
//! torso of one server's robot are from the other's, window by window. The model (rcssservermj)
//! is a development aid for SimSpark; this says where it predicts SimSpark and where not.

use crate::eval::{tilt, Pose, Track};

/// The two runs' differences over one window of time (`b` − `a`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Window {
    /// Its start and end, s since the runs' start.
    pub from_s: f64,
    pub to_s: f64,
    /// The RMS of the angle differences of the joints commanded in both, over its cycles, deg.
    pub joints_rms_deg: Option<f64>,
    /// The joint whose angles differ most (RMS) in it, and by how much, deg.
    pub worst_joint: Option<(usize, f64)>,
    /// The torso's mean height difference, m.
    pub height_m: Option<f64>,
    /// The mean difference of the torso's tilt from upright, deg.
    pub tilt_deg: Option<f64>,
    /// The torsos' mean distance in the ground plane, from where each run started, m.
    pub distance_m: Option<f64>,
}

/// `a` and `b` compared in windows of `window` s (the last one shorter), as long as both last.
/// Torso poses are paired with the other run's nearest in time (within a cycle and a half of
/// it), the ground distance taken from each run's first pose.
pub fn compare(a: &Track, b: &Track, window: f64) -> Vec<Window> {
    let cycles = a.angles.len().min(b.angles.len());
    let per = ((window / crate::vm::CYCLE).round() as usize).max(1);
    let origin = |t: &Track| t.torsos.first().map(|(_, p)| p.pos);
    let (oa, ob) = (origin(a), origin(b));
    let pairs: Vec<(f64, Pose, Pose)> = a
        .torsos
        .iter()
        .filter_map(|&(t, pa)| {
            let (tb, pb) = b.torsos.iter().min_by(|x, y| (x.0 - t).abs().total_cmp(&(y.0 - t).abs()))?;
            ((tb - t).abs() <= 1.5 * crate::vm::CYCLE).then_some((t, pa, *pb))
        })
        .collect();
    let mut out = Vec::new();
    let mut k = 0;
    while k < cycles {
        let end = (k + per).min(cycles);
        let (from_s, to_s) = (k as f64 * crate::vm::CYCLE, end as f64 * crate::vm::CYCLE);
        let joints = a.angles[k].len().min(b.angles[k].len());
        let mut per_joint = vec![(0.0, 0usize); joints];
        for c in k..end {
            for (j, acc) in per_joint.iter_mut().enumerate() {
                let on = |t: &Track| t.active.get(c).and_then(|x| x.get(j)).copied().unwrap_or(false);
                let d = b.angles[c].get(j).zip(a.angles[c].get(j)).map(|(x, y)| x - y);
                if let (true, true, Some(d)) = (on(a), on(b), d.filter(|d| d.is_finite())) {
                    acc.0 += d * d;
                    acc.1 += 1;
                }
            }
        }
        let (sum, n) = per_joint.iter().fold((0.0, 0), |(s, n), &(x, m)| (s + x, n + m));
        let worst = per_joint.iter().enumerate().filter(|(_, (_, m))| *m > 0).map(|(j, &(x, m))| (j, (x / m as f64).sqrt())).max_by(|x, y| x.1.total_cmp(&y.1));
        let here: Vec<&(f64, Pose, Pose)> = pairs.iter().filter(|(t, _, _)| *t >= from_s - 1e-9 && *t < to_s - 1e-9).collect();
        let mean = |f: &dyn Fn(&(f64, Pose, Pose)) -> f64| (!here.is_empty()).then(|| here.iter().map(|p| f(p)).sum::<f64>() / here.len() as f64);
        let distance = oa.zip(ob).and_then(|(oa, ob)| {
            mean(&|(_, pa, pb)| {
                let (dx, dy) = ((pb.pos[0] - ob[0]) - (pa.pos[0] - oa[0]), (pb.pos[1] - ob[1]) - (pa.pos[1] - oa[1]));
                dx.hypot(dy)
            })
        });
        out.push(Window {
            from_s,
            to_s,
            joints_rms_deg: (n > 0).then(|| (sum / n as f64).sqrt()),
            worst_joint: worst,
            height_m: mean(&|(_, pa, pb)| pb.pos[2] - pa.pos[2]),
            tilt_deg: mean(&|(_, pa, pb)| tilt(pb.quat) - tilt(pa.quat)),
            distance_m: distance,
        });
        k = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f64, z: f64) -> Pose {
        Pose { pos: [x, 0.0, z], quat: [1.0, 0.0, 0.0, 0.0] }
    }

    fn track(angle: impl Fn(usize) -> f64, x: impl Fn(f64) -> f64, cycles: usize) -> Track {
        Track {
            times: (0..cycles).map(|c| c as f64 * 0.02).collect(),
            angles: (0..cycles).map(|c| vec![angle(c), 7.0]).collect(),
            active: (0..cycles).map(|_| vec![true, false]).collect(),
            torsos: (0..cycles).step_by(2).map(|c| (c as f64 * 0.02, pose(x(c as f64 * 0.02), 0.35))).collect(),
        }
    }

    #[test]
    fn windows_give_the_rms_of_the_commanded_joints_and_the_torsos_apart() {
        // Joint 0 differs by 3° in the first 10 cycles and 4° in the next 5; joint 1 is never
        // commanded (its 7° in both would count as 0 anyway); b's torso walks 0.1 m/s faster.
        let a = track(|_| 10.0, |t| -2.0 + 0.5 * t, 15);
        let b = track(|c| if c < 10 { 13.0 } else { 14.0 }, |t| 1.0 + 0.6 * t, 15);
        let w = compare(&a, &b, 0.2);
        assert_eq!(w.len(), 2);
        assert_eq!((w[0].from_s, w[0].to_s), (0.0, 0.2));
        assert!((w[0].joints_rms_deg.unwrap() - 3.0).abs() < 1e-12 && (w[1].joints_rms_deg.unwrap() - 4.0).abs() < 1e-12);
        assert_eq!(w[0].worst_joint.map(|(j, _)| j), Some(0));
        assert_eq!(w[0].height_m, Some(0.0));
        // From each run's start: 0.1 m/s apart, at t = 0, 0.04, …, 0.16 s in the first window.
        assert!((w[0].distance_m.unwrap() - 0.1 * 0.08).abs() < 1e-9, "{w:?}");
        assert!((w[1].to_s - 0.3).abs() < 1e-12);
    }

    #[test]
    fn runs_of_different_lengths_are_compared_as_long_as_both_last() {
        let a = track(|_| 0.0, |_| 0.0, 30);
        let b = track(|_| 0.0, |_| 0.0, 12);
        let w = compare(&a, &b, 0.1);
        assert_eq!(w.len(), 3);
        assert_eq!(w.iter().map(|w| w.joints_rms_deg).collect::<Vec<_>>(), [Some(0.0); 3]);
        assert!(compare(&Track::default(), &b, 0.1).is_empty());
    }
}
