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

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};

use crate::span::Span;
use crate::syntax::xml::{self, Element};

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

// ---------------------------------------------------------------------------------------------

const DEFAULT_DENSITY: f64 = 1000.0;

#[derive(Clone, Copy, PartialEq)]
enum InertiaFromGeom {
    False,
    True,
    Auto,
}

/// Attribute values of one element kind in one default class, with where they were written.
type Attrs = HashMap<String, (String, Span)>;

#[derive(Clone, Default)]
struct Class {
    joint: Attrs,
    geom: Attrs,
    site: Attrs,
}

#[derive(Clone, Copy)]
enum Kind {
    Joint,
    Geom,
    Site,
}

struct Reader<'s> {
    src: &'s str,
    degrees: bool,
    eulerseq: [u8; 3],
    inertia: InertiaFromGeom,
    autolimits: bool,
    classes: HashMap<String, Class>,
    model: Model,
}

/// An element with its default class, for looking up attributes.
struct El<'a> {
    el: &'a Element,
    class: Option<&'a Attrs>,
}

impl<'a> El<'a> {
    fn get(&self, name: &str) -> Option<(&'a str, Span)> {
        if let Some(a) = self.el.attr(name) {
            return Some((a.value.text.as_str(), a.value_span));
        }
        self.class.and_then(|c| c.get(name)).map(|(v, s)| (v.as_str(), *s))
    }
}

impl<'s> Reader<'s> {
    fn new(src: &'s str) -> Reader<'s> {
        Reader {
            src,
            degrees: true,
            eulerseq: *b"xyz",
            inertia: InertiaFromGeom::Auto,
            autolimits: true,
            classes: HashMap::new(),
            model: Model { name: String::new(), bodies: Vec::new(), joints: Vec::new(), sites: Vec::new(), geoms: Vec::new() },
        }
    }

    fn err(&self, span: Span, message: impl Into<String>) -> MjcfError {
        let (line, column) = crate::diag::line_col(self.src, span.start.min(self.src.len()));
        MjcfError { message: message.into(), span, line, column, help: None }
    }

    fn err_help(&self, span: Span, message: impl Into<String>, help: impl Into<String>) -> MjcfError {
        MjcfError { help: Some(help.into()), ..self.err(span, message) }
    }

    fn read(mut self) -> Result<Model, MjcfError> {
        let (root, diags) = xml::parse(self.src);
        if let Some(d) = diags.iter().find(|d| d.is_error()) {
            let mut e = self.err(d.span(), d.message.clone());
            e.help = d.help.clone();
            return Err(e);
        }
        let Some(root) = root else {
            return Err(self.err(Span::point(0), "no root element"));
        };
        if root.name != "mujoco" {
            return Err(self.err(root.name_span, format!("the root element is `<{}>`, not `<mujoco>`", root.name)));
        }
        if let Some(a) = root.attr("model") {
            self.model.name = a.value.text.clone();
        }
        // The compiler settings apply to the whole file, wherever the element stands.
        for c in root.children.iter().filter(|c| c.name == "compiler") {
            self.compiler(c)?;
        }
        self.classes.insert("main".into(), Class::default());
        for d in root.children.iter().filter(|c| c.name == "default") {
            let name = d.attr("class").map_or("main", |a| a.value.text.as_str()).to_string();
            self.default(d, name, None)?;
        }
        let mut top: Vec<&Element> = Vec::new();
        for c in &root.children {
            match c.name.as_str() {
                "include" => return Err(self.unsupported(c, "include the other file's content in robot.xml")),
                "worldbody" => {
                    for w in &c.children {
                        match w.name.as_str() {
                            "body" => top.push(w),
                            "frame" | "replicate" | "attach" | "composite" | "flexcomp" | "include" => {
                                return Err(self.unsupported(w, "write the bodies out"));
                            }
                            _ => {}
                        }
                    }
                }
                _ => {}
            }
        }
        match top.as_slice() {
            [] => Err(self.err(root.name_span, "the model has no body in `<worldbody>`")),
            [body] => {
                self.body(body, None, "main")?;
                Ok(self.model)
            }
            [_, second, ..] => Err(self.err_help(
                second.name_span,
                "a second top-level body: a robot model has one root body (the torso)",
                "put every other body inside the root body",
            )),
        }
    }

    fn unsupported(&self, el: &Element, help: &str) -> MjcfError {
        self.err_help(el.name_span, format!("`<{}>` is not supported for kinematics", el.name), help)
    }

    fn compiler(&mut self, c: &Element) -> Result<(), MjcfError> {
        if let Some(a) = c.attr("angle") {
            self.degrees = match a.value.text.as_str() {
                "degree" => true,
                "radian" => false,
                other => return Err(self.err(a.value_span, format!("angle must be `degree` or `radian`, not `{other}`"))),
            };
        }
        if let Some(a) = c.attr("eulerseq") {
            let s = a.value.text.as_bytes();
            if s.len() != 3 || !s.iter().all(|b| b"xyzXYZ".contains(b)) {
                return Err(self.err(a.value_span, "eulerseq must be three of `x y z X Y Z`"));
            }
            self.eulerseq = [s[0], s[1], s[2]];
        }
        if let Some(a) = c.attr("inertiafromgeom") {
            self.inertia = match a.value.text.as_str() {
                "false" => InertiaFromGeom::False,
                "true" => InertiaFromGeom::True,
                "auto" => InertiaFromGeom::Auto,
                other => return Err(self.err(a.value_span, format!("inertiafromgeom must be `false`, `true` or `auto`, not `{other}`"))),
            };
        }
        if let Some(a) = c.attr("autolimits") {
            self.autolimits = self.boolean(a.value.text.as_str(), a.value_span)?;
        }
        Ok(())
    }

    fn boolean(&self, text: &str, span: Span) -> Result<bool, MjcfError> {
        match text {
            "true" => Ok(true),
            "false" => Ok(false),
            other => Err(self.err(span, format!("expected `true` or `false`, not `{other}`"))),
        }
    }

    fn default(&mut self, d: &Element, name: String, parent: Option<&str>) -> Result<(), MjcfError> {
        if parent.is_some() && self.classes.contains_key(&name) {
            return Err(self.err(d.name_span, format!("default class `{name}` is defined twice")));
        }
        let mut class = match parent {
            Some(p) => self.classes[p].clone(),
            None => self.classes.remove(&name).unwrap_or_default(),
        };
        for c in &d.children {
            let attrs = match c.name.as_str() {
                "joint" => &mut class.joint,
                "geom" => &mut class.geom,
                "site" => &mut class.site,
                _ => continue,
            };
            for a in &c.attrs {
                attrs.insert(a.name.clone(), (a.value.text.clone(), a.value_span));
            }
        }
        self.classes.insert(name.clone(), class);
        for c in d.children.iter().filter(|c| c.name == "default") {
            let Some(a) = c.attr("class") else {
                return Err(self.err(c.name_span, "a nested `<default>` needs a `class`"));
            };
            self.default(c, a.value.text.clone(), Some(&name))?;
        }
        Ok(())
    }

    fn class<'a>(&'a self, el: &'a Element, childclass: &str, kind: Kind) -> Result<El<'a>, MjcfError> {
        let name = el.attr("class").map_or(childclass, |a| a.value.text.as_str());
        let Some(class) = self.classes.get(name) else {
            let span = el.attr("class").map_or(el.name_span, |a| a.value_span);
            return Err(self.err(span, format!("unknown default class `{name}`")));
        };
        let attrs = match kind {
            Kind::Joint => &class.joint,
            Kind::Geom => &class.geom,
            Kind::Site => &class.site,
        };
        Ok(El { el, class: Some(attrs) })
    }

    fn numbers(&self, (text, span): (&str, Span), what: &str, counts: &[usize]) -> Result<Vec<f64>, MjcfError> {
        let mut out = Vec::new();
        for word in text.split_ascii_whitespace() {
            match word.parse::<f64>() {
                Ok(v) if v.is_finite() => out.push(v),
                _ => return Err(self.err(span, format!("`{word}` in {what} is not a finite number"))),
            }
        }
        if !counts.contains(&out.len()) {
            let want = counts.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(" or ");
            return Err(self.err(span, format!("{what} needs {want} numbers, found {}", out.len())));
        }
        Ok(out)
    }

    fn vec3(&self, el: &El, name: &str, default: Vector3<f64>) -> Result<Vector3<f64>, MjcfError> {
        match el.get(name) {
            Some(v) => {
                let n = self.numbers(v, name, &[3])?;
                Ok(Vector3::new(n[0], n[1], n[2]))
            }
            None => Ok(default),
        }
    }

    fn scalar(&self, el: &El, name: &str) -> Result<Option<f64>, MjcfError> {
        el.get(name).map(|v| self.numbers(v, name, &[1]).map(|n| n[0])).transpose()
    }

    fn angle(&self, a: f64) -> f64 {
        if self.degrees {
            a.to_radians()
        } else {
            a
        }
    }

    /// `quat`, `axisangle`, `euler`, `xyaxes` or `zaxis`; identity if none.
    fn orientation(&self, el: &El) -> Result<UnitQuaternion<f64>, MjcfError> {
        let given: Vec<(&str, (&str, Span))> =
            ["quat", "axisangle", "euler", "xyaxes", "zaxis"].into_iter().filter_map(|n| el.get(n).map(|v| (n, v))).collect();
        let Some(&(name, value)) = given.first() else {
            return Ok(UnitQuaternion::identity());
        };
        if let Some(&(other, (_, span))) = given.get(1) {
            return Err(self.err(span, format!("`{other}` and `{name}` both give the orientation: write one")));
        }
        let bad = |what: &str| self.err(value.1, format!("{name} {what}"));
        match name {
            "quat" => {
                let q = self.numbers(value, name, &[4])?;
                let q = Quaternion::new(q[0], q[1], q[2], q[3]);
                if q.norm() < 1e-12 {
                    return Err(bad("is zero"));
                }
                Ok(UnitQuaternion::from_quaternion(q))
            }
            "axisangle" => {
                let n = self.numbers(value, name, &[4])?;
                let axis = Unit::try_new(Vector3::new(n[0], n[1], n[2]), 1e-12).ok_or_else(|| bad("has a zero axis"))?;
                Ok(UnitQuaternion::from_axis_angle(&axis, self.angle(n[3])))
            }
            "euler" => {
                let n = self.numbers(value, name, &[3])?;
                let mut q = UnitQuaternion::identity();
                for (i, &c) in self.eulerseq.iter().enumerate() {
                    let axis = match c.to_ascii_lowercase() {
                        b'x' => Vector3::x_axis(),
                        b'y' => Vector3::y_axis(),
                        _ => Vector3::z_axis(),
                    };
                    let r = UnitQuaternion::from_axis_angle(&axis, self.angle(n[i]));
                    // Lower case: about the rotated (moving) axes; upper case: the fixed ones.
                    q = if c.is_ascii_lowercase() { q * r } else { r * q };
                }
                Ok(q)
            }
            "xyaxes" => {
                let n = self.numbers(value, name, &[6])?;
                let x = Vector3::new(n[0], n[1], n[2]);
                let y = Vector3::new(n[3], n[4], n[5]);
                let x = Unit::try_new(x, 1e-12).ok_or_else(|| bad("has a zero x axis"))?;
                let y = Unit::try_new(y - x.into_inner() * x.dot(&y), 1e-12).ok_or_else(|| bad("has a y axis parallel to x"))?;
                let z = x.cross(&y);
                let m = nalgebra::Matrix3::from_columns(&[x.into_inner(), y.into_inner(), z]);
                Ok(UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(m)))
            }
            _ => {
                let n = self.numbers(value, name, &[3])?;
                let z = Vector3::new(n[0], n[1], n[2]);
                if z.norm() < 1e-12 {
                    return Err(bad("is zero"));
                }
                Ok(rotation_from_z(&z))
            }
        }
    }

    fn line(&self, span: Span) -> usize {
        crate::diag::line_col(self.src, span.start.min(self.src.len())).0
    }

    fn body(&mut self, el: &Element, parent: Option<usize>, childclass: &str) -> Result<(), MjcfError> {
        let id = self.model.bodies.len();
        let name_attr = el.attr("name");
        let name = name_attr.map_or(String::new(), |a| a.value.text.clone());
        if let Some(a) = name_attr.filter(|_| !name.is_empty() && self.model.body(&name).is_some()) {
            return Err(self.err(a.value_span, format!("body `{name}` is defined twice")));
        }
        let childclass = el.attr("childclass").map_or(childclass, |a| a.value.text.as_str()).to_string();
        if !self.classes.contains_key(&childclass) {
            return Err(self.err(el.attr("childclass").map_or(el.name_span, |a| a.value_span), format!("unknown default class `{childclass}`")));
        }
        let plain = El { el, class: None };
        let pos = self.vec3(&plain, "pos", Vector3::zeros())?;
        let rot = self.orientation(&plain)?;
        self.model.bodies.push(Body {
            name,
            parent,
            offset: Isometry3::from_parts(Translation3::from(pos), rot),
            joints: Vec::new(),
            mass: 0.0,
            com: Vector3::zeros(),
        });
        let mut inertial: Option<(f64, Vector3<f64>)> = None;
        // Mass and first moment of the geoms, in the body frame.
        let mut geom_mass = 0.0;
        let mut geom_moment = Vector3::zeros();
        let mut mass_geoms: Vec<&Element> = Vec::new();
        for c in &el.children {
            match c.name.as_str() {
                "inertial" => {
                    let e = El { el: c, class: None };
                    let mass = self.scalar(&e, "mass")?.ok_or_else(|| self.err(c.name_span, "`<inertial>` needs `mass`"))?;
                    if mass < 0.0 {
                        let at = c.attr("mass").map_or(c.name_span, |a| a.value_span);
                        return Err(self.err(at, "mass must not be negative"));
                    }
                    let pos = e.get("pos").ok_or_else(|| self.err(c.name_span, "`<inertial>` needs `pos`"))?;
                    let p = self.numbers(pos, "pos", &[3])?;
                    inertial = Some((mass, Vector3::new(p[0], p[1], p[2])));
                }
                "joint" => self.joint(c, id, parent.is_none(), &childclass)?,
                "freejoint" if parent.is_some() => {
                    return Err(self.err(c.name_span, "a free joint is allowed only on the root body"));
                }
                "geom" => mass_geoms.push(c),
                "site" => {
                    let e = self.class(c, &childclass, Kind::Site)?;
                    let name = e.get("name").map_or(String::new(), |(v, _)| v.to_string());
                    let pos = self.vec3(&e, "pos", Vector3::zeros())?;
                    let rot = self.orientation(&e)?;
                    if !name.is_empty() && self.model.site(&name).is_some() {
                        return Err(self.err(c.name_span, format!("site `{name}` is defined twice")));
                    }
                    self.model.sites.push(Site { name, body: id, offset: Isometry3::from_parts(Translation3::from(pos), rot) });
                }
                "frame" | "replicate" | "attach" | "composite" | "flexcomp" | "include" => {
                    return Err(self.unsupported(c, "write the bodies, joints and geoms out"));
                }
                _ => {}
            }
        }
        let use_geoms = match self.inertia {
            InertiaFromGeom::True => true,
            InertiaFromGeom::False => false,
            InertiaFromGeom::Auto => inertial.is_none(),
        };
        for c in mass_geoms {
            if let Some((mass, center)) = self.geom(c, id, &childclass, use_geoms)? {
                geom_mass += mass;
                geom_moment += center * mass;
            }
        }
        let (mass, com) = if use_geoms {
            (geom_mass, if geom_mass > 0.0 { geom_moment / geom_mass } else { Vector3::zeros() })
        } else {
            inertial.unwrap_or((0.0, Vector3::zeros()))
        };
        let body = &mut self.model.bodies[id];
        body.mass = mass;
        body.com = com;
        for c in el.children.iter().filter(|c| c.name == "body") {
            self.body(c, Some(id), &childclass)?;
        }
        Ok(())
    }

    fn joint(&mut self, c: &Element, body: usize, root: bool, childclass: &str) -> Result<(), MjcfError> {
        let e = self.class(c, childclass, Kind::Joint)?;
        let kind = e.get("type").map_or("hinge", |(v, _)| v);
        match kind {
            "hinge" => {}
            "free" if root => return Ok(()),
            "free" => return Err(self.err(c.name_span, "a free joint is allowed only on the root body")),
            other => {
                let span = e.get("type").map_or(c.name_span, |(_, s)| s);
                return Err(self.err_help(
                    span,
                    format!("joint type `{other}` is not supported for kinematics"),
                    "only hinge joints and the root's free joint are read",
                ));
            }
        }
        let name = e.get("name").map_or(String::new(), |(v, _)| v.to_string());
        if !name.is_empty() && self.model.joint(&name).is_some() {
            return Err(self.err(c.name_span, format!("joint `{name}` is defined twice")));
        }
        let axis = self.vec3(&e, "axis", Vector3::z())?;
        let axis = Unit::try_new(axis, 1e-12).ok_or_else(|| self.err(e.get("axis").map_or(c.name_span, |(_, s)| s), "the joint axis is zero"))?;
        let pos = self.vec3(&e, "pos", Vector3::zeros())?;
        let range = match e.get("range") {
            Some(v) => {
                let n = self.numbers(v, "range", &[2])?;
                Some((self.angle(n[0]), self.angle(n[1]), v.1))
            }
            None => None,
        };
        let limited = match e.get("limited") {
            Some(("auto", _)) | None => self.autolimits && range.is_some(),
            Some((v, span)) => self.boolean(v, span)?,
        };
        let range = match range {
            Some((lo, hi, span)) if limited => {
                if lo > hi {
                    return Err(self.err(span, "the range's lower limit is above its upper limit"));
                }
                Some((lo, hi))
            }
            None if limited => return Err(self.err(c.name_span, "a limited joint needs a `range`")),
            _ => None,
        };
        let reference = self.scalar(&e, "ref")?.map_or(0.0, |r| self.angle(r));
        let id = self.model.joints.len();
        self.model.joints.push(Joint { name, body, axis, pos, range, reference, line: self.line(c.name_span) });
        self.model.bodies[body].joints.push(id);
        Ok(())
    }

    /// Reads a geom; returns its mass and centre in the body frame if it weighs (`counts`).
    fn geom(&mut self, c: &Element, body: usize, childclass: &str, counts: bool) -> Result<Option<(f64, Vector3<f64>)>, MjcfError> {
        let e = self.class(c, childclass, Kind::Geom)?;
        let name = e.get("name").map_or(String::new(), |(v, _)| v.to_string());
        let kind = e.get("type").map_or("sphere", |(v, _)| v);
        let shape = match kind {
            "sphere" => Some(Shape::Sphere),
            "capsule" => Some(Shape::Capsule),
            "cylinder" => Some(Shape::Cylinder),
            "box" => Some(Shape::Box),
            "ellipsoid" => Some(Shape::Ellipsoid),
            "mesh" | "plane" | "hfield" | "sdf" => None,
            other => {
                let span = e.get("type").map_or(c.name_span, |(_, s)| s);
                return Err(self.err(span, format!("unknown geom type `{other}`")));
            }
        };
        let mass_attr = self.scalar(&e, "mass")?;
        let density = self.scalar(&e, "density")?.unwrap_or(DEFAULT_DENSITY);
        if mass_attr.is_some_and(|m| m < 0.0) || density < 0.0 {
            return Err(self.err(c.name_span, "a geom's mass and density must not be negative"));
        }
        let Some(shape) = shape else {
            let weighs = mass_attr.map_or(density > 0.0, |m| m > 0.0);
            if counts && weighs {
                let what = if name.is_empty() { format!("a `{kind}` geom") } else { format!("`{kind}` geom `{name}`") };
                return Err(self.err_help(
                    c.name_span,
                    format!("{what} would give its body mass, which is not computed here"),
                    "give the body an `<inertial mass=… pos=…>`, or the geom `density=\"0\"` if it weighs nothing",
                ));
            }
            return Ok(None);
        };
        let size_needed: &[usize] = match (shape, e.get("fromto").is_some()) {
            (Shape::Sphere, _) => &[1, 2, 3],
            (Shape::Capsule | Shape::Cylinder, true) => &[1, 2, 3],
            (Shape::Capsule | Shape::Cylinder, false) => &[2, 3],
            (Shape::Box | Shape::Ellipsoid, true) => &[2, 3],
            (Shape::Box | Shape::Ellipsoid, false) => &[3],
        };
        let size_attr = e.get("size").ok_or_else(|| self.err(c.name_span, format!("a `{kind}` geom needs `size`")))?;
        let n = self.numbers(size_attr, "size", size_needed)?;
        let mut size = [0.0; 3];
        size[..n.len()].copy_from_slice(&n);
        if size.iter().any(|&s| s < 0.0) || size[0] <= 0.0 {
            return Err(self.err(size_attr.1, "sizes must be positive"));
        }
        let offset = match e.get("fromto") {
            Some(v) => {
                let f = self.numbers(v, "fromto", &[6])?;
                let a = Vector3::new(f[0], f[1], f[2]);
                let b = Vector3::new(f[3], f[4], f[5]);
                let d = b - a;
                if d.norm() < 1e-12 {
                    return Err(self.err(v.1, "fromto has the same start and end"));
                }
                if shape == Shape::Sphere {
                    return Err(self.err(v.1, "a sphere cannot be given by `fromto`"));
                }
                let half = d.norm() / 2.0;
                match shape {
                    Shape::Capsule | Shape::Cylinder => size[1] = half,
                    _ => size[2] = half,
                }
                Isometry3::from_parts(Translation3::from((a + b) / 2.0), rotation_from_z(&d))
            }
            None => Isometry3::from_parts(Translation3::from(self.vec3(&e, "pos", Vector3::zeros())?), self.orientation(&e)?),
        };
        let [a, b, cc] = size;
        let pi = std::f64::consts::PI;
        let volume = match shape {
            Shape::Sphere => 4.0 / 3.0 * pi * a * a * a,
            Shape::Capsule => pi * a * a * 2.0 * b + 4.0 / 3.0 * pi * a * a * a,
            Shape::Cylinder => pi * a * a * 2.0 * b,
            Shape::Box => 8.0 * a * b * cc,
            Shape::Ellipsoid => 4.0 / 3.0 * pi * a * b * cc,
        };
        let mass = if counts { mass_attr.unwrap_or(density * volume) } else { 0.0 };
        let center = offset.translation.vector;
        self.model.geoms.push(Geom { name, body, shape, offset, size, mass });
        Ok(counts.then_some((mass, center)))
    }
}

/// The rotation taking +z to `z` by the shortest arc (a half turn about x for −z).
fn rotation_from_z(z: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::z(), z).unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn parse(src: &str) -> Model {
        Model::parse(src).unwrap_or_else(|e| panic!("{e}"))
    }

    fn error(src: &str) -> MjcfError {
        match Model::parse(src) {
            Ok(_) => panic!("parsed without error"),
            Err(e) => e,
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn reads_bodies_joints_and_sites_in_order_with_degrees_by_default() {
        let m = parse(
            r#"<mujoco model="leg">
  <worldbody>
    <body name="torso" pos="0 0 1">
      <freejoint name="root"/>
      <geom type="box" size="0.1 0.1 0.1" mass="2"/>
      <body name="thigh" pos="0 0.1 -0.1">
        <joint name="hip" axis="0 2 0" pos="0 0 0.05" range="-90 45"/>
        <geom type="sphere" size="0.05" mass="1" pos="0 0 -0.1"/>
        <site name="knee" pos="0 0 -0.3"/>
      </body>
    </body>
  </worldbody>
</mujoco>"#,
        );
        assert_eq!(m.name, "leg");
        assert_eq!(m.bodies.iter().map(|b| b.name.as_str()).collect::<Vec<_>>(), ["torso", "thigh"]);
        assert_eq!(m.bodies[1].parent, Some(0));
        assert_eq!(m.bodies[0].offset.translation.vector, Vector3::new(0.0, 0.0, 1.0));
        assert_eq!(m.joints.len(), 1, "the free joint is not a hinge");
        let hip = &m.joints[0];
        assert_eq!((hip.name.as_str(), hip.body, hip.line), ("hip", 1, 7));
        assert_eq!(hip.axis.into_inner(), Vector3::y(), "axes are normalised");
        assert_eq!(hip.pos, Vector3::new(0.0, 0.0, 0.05));
        let (lo, hi) = hip.range_deg().unwrap();
        assert!(close(lo, -90.0) && close(hi, 45.0));
        assert!(close(hip.range.unwrap().0, -PI / 2.0));
        assert_eq!(m.sites[0].name, "knee");
        assert_eq!(m.sites[0].body, 1);
        assert!(close(m.total_mass(), 3.0));
        assert_eq!(m.bodies[1].com, Vector3::new(0.0, 0.0, -0.1));
    }

    #[test]
    fn radians_eulerseq_and_every_orientation_form() {
        let m = parse(
            r#"<mujoco>
  <compiler angle="radian" eulerseq="zyx"/>
  <worldbody>
    <body name="r">
      <body name="q" quat="0 0 0 2"/>
      <body name="aa" axisangle="0 0 1 1.5707963267948966"/>
      <body name="eu" euler="0.3 0.2 0.1"/>
      <body name="xy" xyaxes="0 1 0 -1 0 0"/>
      <body name="za" zaxis="1 0 0"/>
    </body>
  </worldbody>
</mujoco>"#,
        );
        let rot = |name: &str| m.bodies[m.body(name).unwrap()].offset.rotation;
        let angle = |a: UnitQuaternion<f64>, b: UnitQuaternion<f64>| a.angle_to(&b);
        let z = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a);
        let y = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a);
        let x = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a);
        assert!(angle(rot("q"), z(PI)) < 1e-12);
        assert!(angle(rot("aa"), z(PI / 2.0)) < 1e-12);
        // Lower case: intrinsic, each rotation about the axes already turned.
        assert!(angle(rot("eu"), z(0.3) * y(0.2) * x(0.1)) < 1e-12);
        assert!(angle(rot("xy"), z(PI / 2.0)) < 1e-12);
        assert!(angle(rot("za"), y(PI / 2.0)) < 1e-12);
    }

    #[test]
    fn extrinsic_euler_axes_multiply_from_the_left() {
        let m = parse(r#"<mujoco><compiler eulerseq="XYZ"/><worldbody><body name="r" euler="10 20 30"/></worldbody></mujoco>"#);
        let q = |axis: Unit<Vector3<f64>>, deg: f64| UnitQuaternion::from_axis_angle(&axis, f64::to_radians(deg));
        let want = q(Vector3::z_axis(), 30.0) * q(Vector3::y_axis(), 20.0) * q(Vector3::x_axis(), 10.0);
        assert!(m.bodies[0].offset.rotation.angle_to(&want) < 1e-12);
    }

    #[test]
    fn masses_from_density_and_volume_for_each_shape() {
        let m = parse(
            r#"<mujoco>
  <worldbody>
    <body name="r">
      <body name="sphere"><geom type="sphere" size="0.1"/></body>
      <body name="box"><geom type="box" size="0.1 0.2 0.3" density="500" pos="1 2 3"/></body>
      <body name="capsule"><geom type="capsule" size="0.1 0.2"/></body>
      <body name="cylinder"><geom type="cylinder" fromto="0 0 0 0 0 0.4" size="0.1"/></body>
      <body name="ellipsoid"><geom type="ellipsoid" size="0.1 0.2 0.3"/></body>
      <body name="two">
        <geom type="sphere" size="0.1" mass="1" pos="0 0 0"/>
        <geom type="capsule" fromto="1 0 0 3 0 0" size="0.1" mass="3"/>
      </body>
      <body name="ghost"><geom type="sphere" size="0.1" contype="0" conaffinity="0" mass="0.5"/></body>
    </body>
  </worldbody>
</mujoco>"#,
        );
        let mass = |name: &str| m.bodies[m.body(name).unwrap()].mass;
        let com = |name: &str| m.bodies[m.body(name).unwrap()].com;
        let sphere = 4.0 / 3.0 * PI * 1e-3;
        assert!(close(mass("sphere"), 1000.0 * sphere));
        assert!(close(mass("box"), 500.0 * 8.0 * 0.006));
        assert_eq!(com("box"), Vector3::new(1.0, 2.0, 3.0));
        assert!(close(mass("capsule"), 1000.0 * (PI * 0.01 * 0.4 + sphere)));
        assert!(close(mass("cylinder"), 1000.0 * PI * 0.01 * 0.4));
        assert!((com("cylinder") - Vector3::new(0.0, 0.0, 0.2)).norm() < 1e-12);
        assert!(close(mass("ellipsoid"), 1000.0 * 4.0 / 3.0 * PI * 0.006));
        assert!(close(mass("two"), 4.0));
        assert!((com("two") - Vector3::new(1.5, 0.0, 0.0)).norm() < 1e-12);
        assert!(close(mass("ghost"), 0.5), "geoms that do not collide weigh too");
        let cyl = m.geoms.iter().find(|g| g.shape == Shape::Cylinder).unwrap();
        assert!(close(cyl.size[1], 0.2), "fromto sets the half-length");
    }

    #[test]
    fn inertial_wins_over_geoms_unless_inertiafromgeom_is_true() {
        let src = |compiler: &str| {
            format!(
                r#"<mujoco>{compiler}<worldbody><body name="r">
  <inertial mass="2" pos="0 0 0.5" diaginertia="1 1 1"/>
  <geom type="sphere" size="0.1" mass="7"/>
  <geom type="mesh" mesh="shell"/>
</body></worldbody></mujoco>"#
            )
        };
        let m = parse(&src(""));
        assert!(close(m.bodies[0].mass, 2.0));
        assert_eq!(m.bodies[0].com, Vector3::new(0.0, 0.0, 0.5));
        let e = error(&src(r#"<compiler inertiafromgeom="true"/>"#));
        assert_eq!(e.line, 4, "the mesh would weigh: {e}");
        let ok = src(r#"<compiler inertiafromgeom="true"/>"#).replace(r#"mesh="shell""#, r#"mesh="shell" density="0""#);
        assert!(close(parse(&ok).bodies[0].mass, 7.0));
    }

    #[test]
    fn default_classes_inherit_and_childclass_applies_below() {
        let m = parse(
            r#"<mujoco>
  <default>
    <joint axis="0 1 0" range="-10 10"/>
    <geom type="box" size="0.1 0.1 0.1" density="0"/>
    <default class="heavy">
      <geom mass="2"/>
      <default class="heavier"><geom mass="5"/><joint range="-20 20"/></default>
    </default>
    <default class="roll"><joint axis="1 0 0"/></default>
  </default>
  <worldbody>
    <body name="r">
      <geom/>
      <body name="a" childclass="heavy">
        <joint name="ja"/>
        <geom/>
        <body name="b">
          <joint name="jb" class="roll"/>
          <geom class="heavier"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>"#,
        );
        assert!(close(m.bodies[0].mass, 0.0));
        assert!(close(m.bodies[1].mass, 2.0));
        assert!(close(m.bodies[2].mass, 5.0));
        assert_eq!(m.joints[0].axis.into_inner(), Vector3::y());
        assert_eq!(m.joints[1].axis.into_inner(), Vector3::x(), "class roll");
        assert!(close(m.joints[0].range_deg().unwrap().1, 10.0));
        assert!(close(m.joints[1].range_deg().unwrap().1, 10.0), "roll inherits the main range");
    }

    #[test]
    fn limits_follow_limited_and_autolimits() {
        let m = parse(
            r#"<mujoco><worldbody><body name="r">
  <body><joint name="a" range="-1 1"/></body>
  <body><joint name="b" range="-1 1" limited="false"/></body>
  <body><joint name="c"/></body>
</body></worldbody></mujoco>"#,
        );
        assert!(m.joints[0].range.is_some());
        assert!(m.joints[1].range.is_none());
        assert!(m.joints[2].range.is_none());
    }

    #[test]
    fn errors_name_the_element_and_line() {
        let cases: &[(&str, usize, &str)] = &[
            ("<mujoco><worldbody>\n<body name=\"r\">\n</worldbody></mujoco>", 2, "never closed"),
            ("<robot/>", 1, "not `<mujoco>`"),
            ("<mujoco><worldbody/></mujoco>", 1, "no body"),
            ("<mujoco><worldbody><body/>\n<body/></worldbody></mujoco>", 2, "second top-level body"),
            ("<mujoco><worldbody><body>\n<body><joint type=\"ball\"/></body></body></worldbody></mujoco>", 2, "joint type `ball`"),
            ("<mujoco><worldbody><body>\n<body><freejoint/></body></body></worldbody></mujoco>", 2, "only on the root"),
            ("<mujoco><worldbody><body>\n\n<geom type=\"mesh\" mesh=\"m\"/></body></worldbody></mujoco>", 3, "`mesh` geom"),
            ("<mujoco><worldbody><body><geom type=\"torus\" size=\"1\"/></body></worldbody></mujoco>", 1, "unknown geom type"),
            ("<mujoco><worldbody><body>\n<geom type=\"box\" size=\"1 1\"/></body></worldbody></mujoco>", 2, "size needs 3 numbers"),
            ("<mujoco><worldbody><body pos=\"0 x 0\"/></worldbody></mujoco>", 1, "`x` in pos"),
            ("<mujoco><worldbody><body quat=\"1 0 0 0\" euler=\"0 0 0\"/></worldbody></mujoco>", 1, "both give the orientation"),
            ("<mujoco><worldbody><body><joint class=\"nope\"/></body></worldbody></mujoco>", 1, "unknown default class"),
            ("<mujoco><worldbody><body><joint range=\"2 1\"/></body></worldbody></mujoco>", 1, "lower limit"),
            ("<mujoco><worldbody><body><joint axis=\"0 0 0\"/></body></worldbody></mujoco>", 1, "axis is zero"),
            ("<mujoco><worldbody>\n<frame><body/></frame></worldbody></mujoco>", 2, "`<frame>` is not supported"),
            ("<mujoco><include file=\"x.xml\"/><worldbody><body/></worldbody></mujoco>", 1, "`<include>`"),
            ("<mujoco><compiler angle=\"grad\"/><worldbody><body/></worldbody></mujoco>", 1, "angle must be"),
            ("<mujoco><worldbody><body><inertial pos=\"0 0 0\"/></body></worldbody></mujoco>", 1, "needs `mass`"),
            ("<mujoco><worldbody><body name=\"a\"><body name=\"a\"/></body></worldbody></mujoco>", 1, "defined twice"),
        ];
        for &(src, line, words) in cases {
            let e = error(src);
            assert_eq!(e.line, line, "{src}: {e}");
            assert!(e.message.contains(words), "{src}: `{e}` should say `{words}`");
            assert!(e.span.end <= src.len());
        }
    }

    #[test]
    fn load_names_the_file_line_and_column() {
        let dir = std::env::temp_dir().join(format!("mdlc-mjcf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("robot.xml");
        std::fs::write(&path, "<mujoco><worldbody>\n  <body><joint type=\"slide\"/></body></worldbody></mujoco>").unwrap();
        let e = Model::load(&path).unwrap_err();
        let missing = Model::load(&dir.join("none.xml")).unwrap_err();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(matches!(&e, LoadError::Invalid { error, .. } if error.line == 2), "{e:?}");
        assert!(matches!(&missing, LoadError::Read { .. }), "{missing:?}");
        let (e, missing) = (e.to_string(), missing.to_string());
        let shown = e.replace(&path.display().to_string(), "robot.xml");
        assert_eq!(shown, "robot.xml:2:22: joint type `slide` is not supported for kinematics (only hinge joints and the root's free joint are read)");
        assert!(missing.contains("none.xml"), "{missing}");
    }

    #[test]
    fn hostile_input_never_panics() {
        let base = r#"<mujoco><default><geom size="0.1"/></default><worldbody><body name="t" pos="0 0 1"><geom type="capsule" fromto="0 0 0 0 0 1" size="0.1"/><body><joint axis="1 0 0" range="0 1"/></body></body></worldbody></mujoco>"#;
        let mut rng = crate::test_rng::Rng(0x5eed);
        for _ in 0..2000 {
            let mut bytes = base.as_bytes().to_vec();
            for _ in 0..1 + rng.below(4) {
                let i = rng.below(bytes.len());
                match rng.below(3) {
                    0 => {
                        bytes.remove(i);
                    }
                    1 => bytes.insert(i, b"<>\"= 0-e"[rng.below(8)]),
                    _ => bytes[i] = b"0123456789 .-e"[rng.below(14)],
                }
            }
            if let Ok(src) = std::str::from_utf8(&bytes) {
                let _ = Model::parse(src);
            }
        }
    }
}
