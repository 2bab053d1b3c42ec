//! The interpreter against native Rust on the same formulas, in the same run (issue 3's targets:
//! E4 within 2x of native, one whole tick of the PFS walk with PID for all 22 joints under
//! 1.5 µs). Every input changes every iteration, in the VM and in the baseline alike, so neither
//! can be folded away.
//!
//! - E1 `30 + |gyro.x|`
//! - E2 `-9.6*sin(2*pi/0.4*t) - 50 - sin(4*pi/0.4*t)`
//! - E3 `(1 - 2^4)*5`
//! - E4 twelve variables, three positional parameters, the time and a sensor
//! - tick: `Engine::tick` on examples/nao/pfs_forward_walk.xml (Table 7.11), 12 oscillators,
//!   clamps and the PID of all 22 NAO joints, against a hand-written native walk + PID.

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use mdlc::bc::{compile::compile, load::verify};
use mdlc::driver::{self, Options};
use mdlc::robot::{Robot, SensorDecl};
use mdlc::vm::{Config, Engine, Sensors, CYCLE};
use std::f64::consts::PI;
use std::hint::black_box;

const E1: &str = "30 + |gyro.x|";
const E2: &str = "-9.6*sin(2*pi/0.4*t) - 50 - sin(4*pi/0.4*t)";
const E3: &str = "(1 - 2^4)*5";
const E4: &str = "a*sin(w*t+p1)+b*sin(2*w*t+p2)+c*sin(3*w*t+p3)+d*cos(w*t)+e*|gyro.x|-f/(1+g^2)+h*t*t-i+j*k-l";

/// Letters E4 reads as sensors, in sensor order after the NAO's own.
const LETTERS: [&str; 13] = ["a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "k", "l", "w"];

/// The NAO with one extra sensor per letter of E4.
fn robot() -> Robot {
    let mut r = Robot::builtin("nao").expect("the built-in NAO");
    for l in LETTERS {
        let mirror = r.sensors.len() as u32;
        r.sensors.push(SensorDecl { name: l.into(), unit: String::new(), min: -10.0, max: 10.0, doc: String::new(), mirror, mirror_sign: 1.0 });
    }
    r
}

/// Inputs that change every iteration: time, every sensor, every parameter.
struct Inputs {
    n: u64,
    t: f64,
    sensors: Vec<f64>,
    params: [f64; 3],
}

impl Inputs {
    fn new(sensors: usize) -> Inputs {
        Inputs { n: 0, t: 0.0, sensors: vec![0.0; sensors], params: [0.0; 3] }
    }

    fn next(&mut self) {
        self.n += 1;
        let x = (self.n % 1024) as f64 * 1e-3;
        self.t = x;
        for (k, s) in self.sensors.iter_mut().enumerate() {
            *s = x + k as f64 * 0.01;
        }
        self.params = [x, 0.5 * x, 0.25 * x];
    }
}

/// `text` on the interpreter, its inputs changing every iteration.
fn interpreted(group: &mut BenchmarkGroup<WallTime>, name: &str, text: &str, robot: &Robot, input: &mut Inputs) {
    let mut vm = mdlc::driver::expression(text, robot).unwrap_or_else(|e| panic!("{name}: {e}"));
    group.bench_function(format!("{name}/vm"), |bench| {
        bench.iter(|| {
            input.next();
            black_box(vm.eval(input.t, &input.sensors, &input.params))
        })
    });
}

fn expressions(c: &mut Criterion) {
    let robot = robot();
    let gyro = robot.sensors.iter().position(|s| s.name == "gyro.x").unwrap();
    let letter = |l: &str| robot.sensors.iter().position(|s| s.name == l).unwrap();
    let [a, b, cc, d, e, f, g, h, i, j, k, l, w] = LETTERS.map(letter);
    let mut group = c.benchmark_group("expr");

    let mut input = Inputs::new(robot.sensors.len());
    interpreted(&mut group, "E1", E1, &robot, &mut input);
    group.bench_function("E1/native", |bench| {
        bench.iter(|| {
            input.next();
            let s = black_box(&input.sensors);
            black_box(30.0 + s[gyro].abs())
        })
    });

    interpreted(&mut group, "E2", E2, &robot, &mut input);
    group.bench_function("E2/native", |bench| {
        bench.iter(|| {
            input.next();
            let t = black_box(input.t);
            black_box(-9.6 * (2.0 * PI / 0.4 * t).sin() - 50.0 - (4.0 * PI / 0.4 * t).sin())
        })
    });

    interpreted(&mut group, "E3", E3, &robot, &mut input);
    group.bench_function("E3/native", |bench| {
        bench.iter(|| {
            input.next();
            // What rustc makes of the constant formula: the folded value, as the compiler's is.
            black_box((1.0 - 2f64.powi(4)) * 5.0)
        })
    });

    interpreted(&mut group, "E4", E4, &robot, &mut input);
    group.bench_function("E4/native", |bench| {
        bench.iter(|| {
            input.next();
            let (s, p, t) = (black_box(&input.sensors), black_box(&input.params), black_box(input.t));
            black_box(
                s[a] * (s[w] * t + p[0]).sin()
                    + s[b] * (2.0 * s[w] * t + p[1]).sin()
                    + s[cc] * (3.0 * s[w] * t + p[2]).sin()
                    + s[d] * (s[w] * t).cos()
                    + s[e] * s[gyro].abs()
                    - s[f] / (1.0 + s[g].powf(2.0))
                    + s[h] * t * t
                    - s[i]
                    + s[j] * s[k]
                    - s[l],
            )
        })
    });
    group.finish();
}

/// The PFS walk's parameters (Table 7.11) in the order of examples/nao/pfs_forward_walk.xml.
const T: f64 = 0.3711045452651;
const AMP: [f64; 6] = [57.1841664300830, 5.6445494158487, 57.1211279163714, 39.6205376170462, 46.6315429218987, 3.7946795761163];
const PHI: [f64; 6] = [2.9594374142694, -2.2855532147247, 0.0886662311291, -1.8292118427537, 1.7640169998412, -1.2066624249361];
const ALPHA: [f64; 6] = [-88.4624498858096, 3.6390431719035, 35.9535879997734, -39.9481259274544, 28.5095204716035, -2.9360040558212];

/// Native walk: per oscillator (joint id, parameter set, half a period behind?), as the file has them.
fn oscillators(robot: &Robot) -> Vec<(usize, usize, bool)> {
    let id = |n: &str| robot.joint_by_name(n).expect("a NAO joint").id as usize;
    vec![
        (id("LShoulder1"), 0, false),
        (id("RShoulder1"), 0, true),
        (id("LThigh1"), 1, false),
        (id("RThigh1"), 1, false),
        (id("LThigh2"), 2, false),
        (id("RThigh2"), 2, true),
        (id("LKnee"), 3, false),
        (id("RKnee"), 3, true),
        (id("LAnkle1"), 4, false),
        (id("RAnkle1"), 4, true),
        (id("LAnkle2"), 5, false),
        (id("RAnkle2"), 5, false),
    ]
}

/// The native counterpart of one engine tick: targets and analytic velocities of the 12
/// oscillators at s = t + T, clamped to the joint ranges, then eq. 5.8 with anti-windup for all
/// 22 joints.
struct NativeWalk {
    osc: Vec<(usize, usize, bool)>,
    limits: Vec<(f64, f64, f64)>,
    gains: [f64; 3],
    target: Vec<f64>,
    velocity: Vec<f64>,
    command: Vec<f64>,
    integral: Vec<f64>,
    prev: Vec<f64>,
    started: bool,
}

impl NativeWalk {
    fn tick(&mut self, time: f64, measured: &[f64]) {
        let s = time + CYCLE;
        let omega = 2.0 * PI / T;
        for &(j, k, behind) in &self.osc {
            let phase = PHI[k] + if behind { PI } else { 0.0 };
            let x = omega * s + phase;
            let (lo, hi, _) = self.limits[j];
            let pos = AMP[k] * x.sin() + ALPHA[k];
            self.velocity[j] = if pos < lo || pos > hi { 0.0 } else { AMP[k] * omega * x.cos() };
            self.target[j] = pos.clamp(lo, hi);
        }
        let [kp, ki, kd] = self.gains;
        for (j, &q) in measured.iter().enumerate().take(self.limits.len()) {
            let limit = self.limits[j].2.to_radians();
            let e = (self.target[j] - q).to_radians();
            let d = if self.started { (e - self.prev[j]) / CYCLE } else { 0.0 };
            let pd = kp * e + kd * d;
            let mut integral = self.integral[j] + CYCLE * e;
            let trial = pd + ki * integral;
            if (trial > limit && e > 0.0) || (trial < -limit && e < 0.0) {
                integral = self.integral[j];
            }
            self.integral[j] = integral;
            self.prev[j] = e;
            self.command[j] = (pd + ki * integral).to_degrees().clamp(-self.limits[j].2, self.limits[j].2);
        }
        self.started = true;
    }
}

fn tick(c: &mut Criterion) {
    let robot = Robot::builtin("nao").expect("the built-in NAO");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/nao/pfs_forward_walk.xml");
    let checked = driver::check(&std::fs::read(path).expect("the PFS walk"), &robot, &Options::default());
    let motion = checked.motion.expect("the PFS walk lowers");
    let program = verify(compile(&motion, &robot).expect("compiles")).expect("verifies");
    let mut engine = Engine::new(program, None, Config::default());
    let joints = robot.joints.len();
    let mut sensors = Sensors { time: 0.0, joints: vec![0.0; joints], sensors: vec![0.0; robot.sensors.len()] };
    let mut n = 0u64;
    let mut group = c.benchmark_group("tick");
    group.bench_function("pfs_walk_22_pid/vm", |bench| {
        bench.iter(|| {
            n += 1;
            sensors.time = n as f64 * CYCLE;
            for (k, q) in sensors.joints.iter_mut().enumerate() {
                *q = ((n + k as u64) % 64) as f64 * 0.5;
            }
            black_box(engine.tick(black_box(&sensors)));
        })
    });
    let mut native = NativeWalk {
        osc: oscillators(&robot),
        limits: robot.joints.iter().map(|j| (j.min, j.max, j.max_speed)).collect(),
        gains: [robot.default_gains.kp, robot.default_gains.ki, robot.default_gains.kd],
        target: vec![0.0; joints],
        velocity: vec![0.0; joints],
        command: vec![0.0; joints],
        integral: vec![0.0; joints],
        prev: vec![0.0; joints],
        started: false,
    };
    group.bench_function("pfs_walk_22_pid/native", |bench| {
        bench.iter(|| {
            n += 1;
            sensors.time = n as f64 * CYCLE;
            for (k, q) in sensors.joints.iter_mut().enumerate() {
                *q = ((n + k as u64) % 64) as f64 * 0.5;
            }
            native.tick(black_box(sensors.time), black_box(&sensors.joints));
            black_box(&native.command);
        })
    });
    group.finish();
}

criterion_group!(benches, expressions, tick);
criterion_main!(benches);
