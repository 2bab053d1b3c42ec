//! The MJCF reader: walks the XML of a MuJoCo model, applying the compiler settings and default classes, into a [`Model`].

use std::collections::HashMap;

use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};

use super::{Body, Geom, Joint, MjcfError, Model, Shape, Site};
use crate::span::Span;
use crate::syntax::xml::{self, Element};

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

pub(super) struct Reader<'s> {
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
    pub(super) fn new(src: &'s str) -> Reader<'s> {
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

    pub(super) fn read(mut self) -> Result<Model, MjcfError> {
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
