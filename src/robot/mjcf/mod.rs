//! Reading a MuJoCo model (MJCF, `robot.xml`) into a kinematic model: the body tree with each
//! body's pose in its parent, the hinge joints, sites, primitive geoms, and each body's mass and
//! centre of mass. [`super::kinematics`] computes poses, the centre of mass and inverse
//! kinematics from it.
//!
//! What is read, with MuJoCo's defaults and rules:
//! - `<compiler angle="degree|radian" eulerseq="…" inertiafromgeom="auto|true|false"
//!   autolimits="…">` (angle defaults to degrees, eulerseq to `xyz`);
//! - `<default>` classes (nested, inheriting), for `joint`, `geom` and `site` attributes, chosen
//!   by `class=` or the nearest `childclass=` of an enclosing body;
//! - `<worldbody>` with exactly one top-level body, the root (the torso); bodies with `name`,
//!   `pos` and one of `quat`, `axisangle`, `euler`, `xyaxes`, `zaxis`;
//! - `<joint>` of type `hinge` (`name`, `axis`, `pos`, `range`, `limited`, `ref`) and the free
//!   joint (`<freejoint/>` or `type="free"`, only on the root, which kinematics take as the
//!   reference frame anyway);
//! - mass: `<inertial mass pos>` where present (unless `inertiafromgeom="true"`), else the body's
//!   geoms: `mass=`, or `density` (default 1000) × volume for `sphere`, `capsule`, `cylinder`,
//!   `box` and `ellipsoid`, placed by `pos`/orientation or `fromto`; every geom counts, whether it
//!   collides or not (a geom that should not weigh anything says `density="0"`);
//! - `<site>` (`name`, `pos`, orientation).
//!
//! Everything else that does not move or weigh anything (assets, actuators, sensors, contact
//! pairs, cameras, lights) is skipped. What would change poses or masses but is not understood
//! is an error naming the element and its line: slide and ball joints, `<frame>`, `<include>`,
//! `<replicate>`, `<attach>`, `<composite>`, `<flexcomp>`, a mesh (or plane, height field) geom
//! that would carry mass in a body without `<inertial>`, several top-level bodies.

mod read;
#[cfg(test)]
mod tests;

use std::fmt;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Unit, Vector3};

use self::read::Reader;
use crate::span::Span;

/// A kinematic model read from MJCF.
#[derive(Clone, Debug)]
pub struct Model {
    /// `<mujoco model=…>`, empty if not given.
    pub name: String,
    /// The bodies, parents before children; `bodies[0]` is the root (the torso).
    pub bodies: Vec<Body>,
    /// The hinge joints in document order: the order of angle vectors.
    pub joints: Vec<Joint>,
    pub sites: Vec<Site>,
    /// Primitive geoms (meshes and other shapes are not kept).
    pub geoms: Vec<Geom>,
}

#[derive(Clone, Debug)]
pub struct Body {
    /// Empty for an unnamed body.
    pub name: String,
    /// `None` for the root.
    pub parent: Option<usize>,
    /// The body frame in its parent's frame (for the root: in the world) at zero joint angles.
    pub offset: Isometry3<f64>,
    /// Hinge joints of this body, in the order MuJoCo applies them.
    pub joints: Vec<usize>,
    /// kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Vector3<f64>,
}

#[derive(Clone, Debug)]
pub struct Joint {
    /// Empty for an unnamed joint.
    pub name: String,
    pub body: usize,
    /// Unit axis in the body frame.
    pub axis: Unit<Vector3<f64>>,
    /// Anchor in the body frame, m.
    pub pos: Vector3<f64>,
    /// Limits in radians, if the joint is limited.
    pub range: Option<(f64, f64)>,
    /// `ref` in radians: the angle at which the body has its `offset` pose (usually 0).
    pub reference: f64,
    /// Line of the `<joint>` element.
    pub line: usize,
}

impl Joint {
    /// The limits in degrees, if the joint is limited.
    pub fn range_deg(&self) -> Option<(f64, f64)> {
        self.range.map(|(lo, hi)| (lo.to_degrees(), hi.to_degrees()))
    }
}

#[derive(Clone, Debug)]
pub struct Site {
    pub name: String,
    pub body: usize,
    /// The site frame in its body's frame.
    pub offset: Isometry3<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Sphere,
    Capsule,
    Cylinder,
    Box,
    Ellipsoid,
}

#[derive(Clone, Debug)]
pub struct Geom {
    /// Empty for an unnamed geom.
    pub name: String,
    pub body: usize,
    pub shape: Shape,
    /// The geom frame in its body's frame (z along the axis of capsules and cylinders).
    pub offset: Isometry3<f64>,
    /// MuJoCo's `size` after `fromto`: radius / half-lengths, m; unused entries 0.
    pub size: [f64; 3],
    /// Mass this geom gives its body, kg (0 when the body has `<inertial>`).
    pub mass: f64,
}

impl Geom {
    /// The point of the geom farthest along `dir` (a unit vector in the geom's frame), in the
    /// geom's frame. Where a face or an edge is farthest, its centre.
    pub fn support_local(&self, dir: &Vector3<f64>) -> Vector3<f64> {
        const FLAT: f64 = 1e-9;
        let sign = |c: f64| {
            if c > FLAT {
                1.0
            } else if c < -FLAT {
                -1.0
            } else {
                0.0
            }
        };
        let [a, b, c] = self.size;
        match self.shape {
            Shape::Sphere => dir * a,
            Shape::Box => Vector3::new(sign(dir.x) * a, sign(dir.y) * b, sign(dir.z) * c),
            Shape::Ellipsoid => {
                let s = Vector3::new(a * dir.x, b * dir.y, c * dir.z);
                let n = s.norm();
                if n == 0.0 {
                    Vector3::zeros()
                } else {
                    Vector3::new(a * s.x, b * s.y, c * s.z) / n
                }
            }
            Shape::Capsule => Vector3::new(0.0, 0.0, sign(dir.z) * b) + dir * a,
            Shape::Cylinder => {
                let radial = Vector3::new(dir.x, dir.y, 0.0);
                let n = radial.norm();
                let rim = if n > FLAT { radial * (a / n) } else { Vector3::zeros() };
                rim + Vector3::new(0.0, 0.0, sign(dir.z) * b)
            }
        }
    }
}

/// What is wrong with an MJCF file, and where.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {message}{}", help_suffix(.help))]
pub struct MjcfError {
    pub message: String,
    /// Bytes in the file.
    pub span: Span,
    /// 1-based.
    pub line: usize,
    pub column: usize,
    pub help: Option<String>,
}

/// Why [`Model::load`] has no model: the file cannot be read, or what it says is not one.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: {reason}")]
    Read { path: PathBuf, reason: String },
    #[error("{path}:{}:{}: {}{}", .error.line, .error.column, .error.message, help_suffix(&.error.help))]
    Invalid { path: PathBuf, error: MjcfError },
}

/// An error's help, as its message ends with it: ` (help)`, or nothing.
fn help_suffix(help: &Option<String>) -> String {
    help.as_ref().map(|help| format!(" ({help})")).unwrap_or_default()
}

impl miette::Diagnostic for MjcfError {
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help.as_ref().map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        Some(Box::new(std::iter::once(miette::LabeledSpan::new_with_span(Some("here".into()), self.span))))
    }
}

impl Model {
    /// Reads an MJCF document.
    pub fn parse(src: &str) -> Result<Model, MjcfError> {
        Reader::new(src).read()
    }

    /// Reads an MJCF file; the error names the file and line.
    pub fn load(path: &Path) -> Result<Model, LoadError> {
        let src = std::fs::read_to_string(path).map_err(|e| LoadError::Read { path: path.to_path_buf(), reason: e.to_string() })?;
        Model::parse(&src).map_err(|error| LoadError::Invalid { path: path.to_path_buf(), error })
    }

    pub fn body(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| !b.name.is_empty() && b.name == name)
    }

    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| !j.name.is_empty() && j.name == name)
    }

    pub fn site(&self, name: &str) -> Option<usize> {
        self.sites.iter().position(|s| !s.name.is_empty() && s.name == name)
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}
