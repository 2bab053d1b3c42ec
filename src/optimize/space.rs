//! The search space: the behavior's declared parameters and their ranges (`<param name value
//! min max>`), narrowed, fixed or chosen by a `--space` TOML file (docs/optimize.md).

use crate::ir::Param;
use crate::span::Span;
use std::collections::BTreeMap;
use std::ops::Range;

/// One searched parameter.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Dim {
    pub name: String,
    pub lo: f64,
    pub hi: f64,
    /// Where the search starts (the file's value, in range).
    pub start: f64,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Space {
    pub dims: Vec<Dim>,
    /// Parameters held at a value other than the file's.
    pub fixed: Vec<(String, f64)>,
}

impl Space {
    /// A point of the unit cube in parameter values (clamped into range).
    pub fn values(&self, unit: &[f64]) -> Vec<f64> {
        self.dims.iter().zip(unit).map(|(d, &u)| (d.lo + u.clamp(0.0, 1.0) * (d.hi - d.lo)).clamp(d.lo, d.hi)).collect()
    }

    /// The start in the unit cube.
    pub fn start(&self) -> Vec<f64> {
        self.dims.iter().map(|d| ((d.start - d.lo) / (d.hi - d.lo)).clamp(0.0, 1.0)).collect()
    }

    /// Every parameter's value for a candidate: the searched ones, then the fixed ones.
    pub fn assignment(&self, values: &[f64]) -> Vec<(String, f64)> {
        let mut all: Vec<(String, f64)> = self.dims.iter().zip(values).map(|(d, &v)| (d.name.clone(), v)).collect();
        all.extend(self.fixed.iter().cloned());
        all
    }
}

/// Where a space error is.
#[derive(Clone, Debug, PartialEq)]
pub enum Place {
    /// In the behavior file.
    Behavior(Span),
    /// In the `--space` file (byte range).
    SpaceFile(Range<usize>),
}

/// Why the space cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct SpaceError {
    pub message: String,
    pub place: Option<Place>,
    pub label: String,
    pub help: Option<String>,
}

impl SpaceError {
    fn new(message: impl Into<String>, place: Option<Place>, label: impl Into<String>, help: Option<String>) -> SpaceError {
        SpaceError { message: message.into(), place, label: label.into(), help }
    }
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SpaceToml {
    search: Option<Vec<toml::Spanned<String>>>,
    #[serde(default)]
    params: BTreeMap<String, toml::Spanned<toml::Value>>,
}

enum Entry {
    Fixed(f64),
    Range(f64, f64),
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) if f.is_finite() => Some(*f),
        _ => None,
    }
}

/// The space of `params` (what the file declares and uses), as `spec` (the `--space` file's
/// text, if any) narrows it.
pub fn build(params: &[Param], spec: Option<&str>) -> Result<Space, SpaceError> {
    let declared: Vec<&Param> = params.iter().filter(|p| p.value.is_some() || p.range.is_some()).collect();
    let names = || declared.iter().map(|p| p.name.as_str());
    let unknown = |name: &str, at: Range<usize>| {
        let help = match crate::diag::did_you_mean(name, names()) {
            Some(s) => format!("did you mean `{s}`?"),
            None => format!("the parameters are: {}", names().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")),
        };
        SpaceError::new(format!("the behavior has no parameter `{name}`"), Some(Place::SpaceFile(at)), "no such parameter", Some(help))
    };
    let mut entries: BTreeMap<String, Entry> = BTreeMap::new();
    let mut search: Option<Vec<(String, Range<usize>)>> = None;
    if let Some(text) = spec {
        let parsed: SpaceToml = toml::from_str(text).map_err(|e| {
            SpaceError::new(
                format!("the space file is not valid: {}", e.message()),
                e.span().map(Place::SpaceFile),
                "here",
                Some("a space file holds `search = [\"A\", \"B\"]` and a `[params]` table: `A = [lo, hi]` narrows a range, `B = 0.5` fixes a value".into()),
            )
        })?;
        for (name, value) in &parsed.params {
            let at = value.span();
            let Some(p) = declared.iter().find(|p| &p.name == name) else { return Err(unknown(name, at)) };
            let entry = match value.get_ref() {
                v if number(v).is_some() => Entry::Fixed(number(v).unwrap_or_default()),
                toml::Value::Array(a) if a.len() == 2 && a.iter().all(|v| number(v).is_some()) => {
                    let (lo, hi) = (number(&a[0]).unwrap_or_default(), number(&a[1]).unwrap_or_default());
                    if lo >= hi {
                        return Err(SpaceError::new(
                            format!("the range of `{name}` is empty: {lo} is not below {hi}"),
                            Some(Place::SpaceFile(at.clone())),
                            "an empty range",
                            Some("write the lower bound first: `[lo, hi]` with lo < hi".into()),
                        ));
                    }
                    if let Some((dlo, dhi)) = p.range {
                        if lo < dlo || hi > dhi {
                            return Err(SpaceError::new(
                                format!("[{lo}, {hi}] is outside the range of `{name}`, [{dlo}, {dhi}]"),
                                Some(Place::SpaceFile(at.clone())),
                                "outside the declared range",
                                Some("the space file narrows a declared range; widen the `min` and `max` of the `<param>` itself to search beyond it".into()),
                            ));
                        }
                    }
                    Entry::Range(lo, hi)
                }
                _ => {
                    return Err(SpaceError::new(
                        format!("`{name}` is neither a number nor a range"),
                        Some(Place::SpaceFile(at.clone())),
                        "expected `[lo, hi]` or a number",
                        Some(format!("`{name} = [lo, hi]` searches it in that range; `{name} = 0.5` fixes it")),
                    ))
                }
            };
            if let (Entry::Fixed(v), Some((lo, hi))) = (&entry, p.range) {
                if *v < lo || *v > hi {
                    return Err(SpaceError::new(
                        format!("{v} is outside the range of `{name}`, [{lo}, {hi}]"),
                        Some(Place::SpaceFile(at.clone())),
                        "outside the declared range",
                        None,
                    ));
                }
            }
            entries.insert(name.clone(), entry);
        }
        if let Some(list) = parsed.search {
            let mut chosen = Vec::new();
            for n in list {
                let at = n.span();
                let name = n.into_inner();
                if !declared.iter().any(|p| p.name == name) {
                    return Err(unknown(&name, at));
                }
                if let Some(Entry::Fixed(_)) = entries.get(&name) {
                    return Err(SpaceError::new(
                        format!("`{name}` is both searched and fixed"),
                        Some(Place::SpaceFile(at)),
                        "searched here",
                        Some(format!("remove `{name}` from `search`, or give it a range in `[params]`")),
                    ));
                }
                if !chosen.iter().any(|(c, _)| c == &name) {
                    chosen.push((name, at));
                }
            }
            search = Some(chosen);
        }
    }
    let range_of = |p: &Param| match entries.get(&p.name) {
        Some(Entry::Range(lo, hi)) => Some((*lo, *hi)),
        Some(Entry::Fixed(_)) => None,
        None => p.range,
    };
    let chosen: Vec<&Param> = match &search {
        Some(list) => list.iter().filter_map(|(n, _)| declared.iter().find(|p| &p.name == n).copied()).collect(),
        None => declared.iter().copied().filter(|p| !matches!(entries.get(&p.name), Some(Entry::Fixed(_))) && range_of(p).is_some()).collect(),
    };
    let mut dims = Vec::new();
    for p in chosen {
        let Some((lo, hi)) = range_of(p) else {
            return Err(SpaceError::new(
                format!("parameter `{}` has no range: it cannot be searched", p.name),
                Some(Place::Behavior(p.span)),
                "declared without `min` and `max`",
                Some(format!(
                    "give it a range: `<param name=\"{}\" value=\"...\" min=\"...\" max=\"...\" />`, or in the space file `{} = [lo, hi]`",
                    p.name, p.name
                )),
            ));
        };
        if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) || !lo.is_finite() || !hi.is_finite() {
            return Err(SpaceError::new(
                format!("the range of `{}`, [{lo}, {hi}], is empty: it cannot be searched", p.name),
                Some(Place::Behavior(p.span)),
                "an empty range",
                Some("give it `min` below `max`, or fix it in the space file".into()),
            ));
        }
        let start = p.value.unwrap_or((lo + hi) / 2.0).clamp(lo, hi);
        dims.push(Dim { name: p.name.clone(), lo, hi, start });
    }
    if dims.is_empty() {
        let place = declared.first().map(|p| Place::Behavior(p.span));
        let message = if declared.is_empty() {
            "the behavior declares no parameters: there is nothing to search"
        } else {
            "no parameter has a range: there is nothing to search"
        };
        return Err(SpaceError::new(
            message,
            place,
            "no range",
            Some("declare the parameters to search with a range, `<param name=\"kp\" value=\"3\" min=\"0\" max=\"20\" />`, or give ranges in a space file (--space)".into()),
        ));
    }
    let fixed = entries
        .iter()
        .filter_map(|(n, e)| match e {
            Entry::Fixed(v) => Some((n.clone(), *v)),
            Entry::Range(..) => None,
        })
        .collect();
    Ok(Space { dims, fixed })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn param(name: &str, value: f64, range: Option<(f64, f64)>) -> Param {
        Param { name: name.into(), value: Some(value), range, span: Span::new(0, 1), used_at: None }
    }

    fn params() -> Vec<Param> {
        vec![param("kp", 3.0, Some((0.0, 20.0))), param("kd", 0.1, Some((0.0, 2.0))), param("T", 0.4, None)]
    }

    #[test]
    fn the_default_space_is_every_parameter_with_a_range() {
        let s = build(&params(), None).unwrap();
        assert_eq!(s.dims.iter().map(|d| d.name.as_str()).collect::<Vec<_>>(), ["kp", "kd"]);
        assert_eq!(s.start(), vec![0.15, 0.05]);
        assert_eq!(s.values(&[0.5, 1.0]), vec![10.0, 2.0]);
    }

    #[test]
    fn a_space_file_narrows_fixes_and_chooses() {
        let s = build(&params(), Some("search = [\"kp\", \"T\"]\n[params]\nkp = [2, 6]\nT = [0.3, 0.5]\nkd = 0.2\n")).unwrap();
        assert_eq!(s.dims, vec![Dim { name: "kp".into(), lo: 2.0, hi: 6.0, start: 3.0 }, Dim { name: "T".into(), lo: 0.3, hi: 0.5, start: 0.4 }]);
        assert_eq!(s.fixed, vec![("kd".to_string(), 0.2)]);
    }

    #[test]
    fn what_cannot_be_searched_is_an_error_with_its_place() {
        let e = build(&params(), Some("search = [\"T\"]")).unwrap_err();
        assert_eq!(e.place, Some(Place::Behavior(Span::new(0, 1))));
        assert!(e.message.contains("no range"), "{e}");
        let e = build(&params(), Some("[params]\nkq = 3")).unwrap_err();
        assert_eq!((e.place, e.help.as_deref()), (Some(Place::SpaceFile(14..15)), Some("did you mean `kp`?")));
        assert!(build(&params(), Some("[params]\nkp = [5, 2]")).is_err());
        assert!(build(&params(), Some("[params]\nkp = [-1, 2]")).is_err());
        assert!(build(&params(), Some("[params]\nkp = \"x\"")).is_err());
        assert!(build(&params(), Some("search = 3")).is_err());
        assert!(build(&params(), Some("[params\n")).is_err());
        assert!(build(&[param("T", 0.4, None)], None).is_err());
        assert!(build(&[], None).is_err());
    }
}
