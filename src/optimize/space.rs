//! The search space: the behavior's declared parameters and their ranges (`<param name value
//! min max>`), narrowed, fixed or chosen by a `--space` TOML file (docs/optimize.md).

use crate::diag::Diag;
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

/// Why the space cannot be built: every error found, each as a diagnostic in the file it is in
/// (codes `mdl::space::*`, docs/diagnostics.md), rendered as a behavior's are.
#[derive(Clone, Debug, Default, PartialEq, thiserror::Error)]
#[error("{}", self.first())]
pub struct SpaceErrors {
    /// In the behavior file (its declared parameters).
    pub behavior: Vec<Diag>,
    /// In the `--space` file.
    pub space_file: Vec<Diag>,
}

impl SpaceErrors {
    fn first(&self) -> &str {
        self.space_file.iter().chain(&self.behavior).next().map_or("", |d| d.message.as_str())
    }

    pub fn is_empty(&self) -> bool {
        self.behavior.is_empty() && self.space_file.is_empty()
    }
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SpaceToml {
    search: Option<Vec<toml::Spanned<String>>>,
    #[serde(default)]
    params: BTreeMap<toml::Spanned<String>, toml::Spanned<toml::Value>>,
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

fn span(r: Range<usize>) -> Span {
    Span::new(r.start, r.end)
}

/// The space of `params` (what the file declares and uses), as `spec` (the `--space` file's
/// text, if any) narrows it; or every reason it cannot be built.
pub fn build(params: &[Param], spec: Option<&str>) -> Result<Space, SpaceErrors> {
    let declared: Vec<&Param> = params.iter().filter(|p| p.value.is_some() || p.range.is_some()).collect();
    let mut errors = SpaceErrors::default();
    let (entries, search) = match spec {
        Some(text) => read(text, &declared, &mut errors.space_file),
        None => (BTreeMap::new(), None),
    };
    let range_of = |p: &Param| match entries.get(&p.name) {
        Some(Entry::Range(lo, hi)) => Some((*lo, *hi)),
        Some(Entry::Fixed(_)) => None,
        None => p.range,
    };
    let chosen: Vec<&Param> = match &search {
        Some(list) => list.iter().filter_map(|n| declared.iter().find(|p| &p.name == n).copied()).collect(),
        None => declared.iter().copied().filter(|p| !matches!(entries.get(&p.name), Some(Entry::Fixed(_))) && range_of(p).is_some()).collect(),
    };
    let mut dims = Vec::new();
    for p in chosen {
        let Some((lo, hi)) = range_of(p) else {
            errors.behavior.push(
                Diag::error(
                    "mdl::space::no_range",
                    format!("parameter `{}` has no range: it cannot be searched", p.name),
                    p.span,
                    "declared without `min` and `max`",
                )
                .with_help(format!(
                    "give it a range: `<param name=\"{}\" value=\"...\" min=\"...\" max=\"...\" />`, or in the space file `{} = [lo, hi]`",
                    p.name, p.name
                )),
            );
            continue;
        };
        if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) || !lo.is_finite() || !hi.is_finite() {
            errors.behavior.push(
                Diag::error(
                    "mdl::space::empty_range",
                    format!("the range of `{}`, [{lo}, {hi}], is empty: it cannot be searched", p.name),
                    p.span,
                    "an empty range",
                )
                .with_help("give it `min` below `max`, or fix it in the space file"),
            );
            continue;
        }
        let start = p.value.unwrap_or((lo + hi) / 2.0).clamp(lo, hi);
        dims.push(Dim { name: p.name.clone(), lo, hi, start });
    }
    if dims.is_empty() && errors.is_empty() {
        let ranged = declared.iter().find(|p| p.range.is_some());
        let declare =
            "declare the parameters to search with a range, `<param name=\"kp\" value=\"3\" min=\"0\" max=\"20\" />`, or give ranges in a space file (--space)";
        let (message, label, help) = match (declared.first(), ranged) {
            (None, _) => ("the behavior declares no parameters: there is nothing to search", "no parameters", declare),
            (Some(_), None) => ("no parameter has a range: there is nothing to search", "no range", declare),
            (Some(_), Some(_)) => (
                "the space file fixes every parameter that has a range: there is nothing to search",
                "its range, not searched",
                "give one of them a range in the space file's `[params]` (`name = [lo, hi]`), or leave it out there",
            ),
        };
        let at = ranged.or(declared.first()).map_or(Span::point(0), |p| p.span);
        errors.behavior.push(Diag::error("mdl::space::nothing_to_search", message, at, label).with_help(help));
    }
    if !errors.is_empty() {
        return Err(errors);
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

/// The space file's entries and its `search` list (names in order, once each), with a
/// diagnostic in `diags` for each entry that cannot be used (and left out).
fn read(text: &str, declared: &[&Param], diags: &mut Vec<Diag>) -> (BTreeMap<String, Entry>, Option<Vec<String>>) {
    let mut entries = BTreeMap::new();
    let parsed: SpaceToml = match toml::from_str(text) {
        Ok(p) => p,
        Err(e) => {
            let at = e.span().map_or(Span::point(0), span);
            diags.push(
                Diag::error("mdl::space::malformed", format!("the space file is not valid: {}", e.message()), at, "here")
                    .with_help("a space file holds `search = [\"A\", \"B\"]` and a `[params]` table: `A = [lo, hi]` narrows a range, `B = 0.5` fixes a value"),
            );
            return (entries, None);
        }
    };
    let names = || declared.iter().map(|p| p.name.as_str());
    let unknown = |name: &str, at: Range<usize>| {
        let help = match crate::diag::did_you_mean(name, names()) {
            Some(s) => format!("did you mean `{s}`?"),
            None => format!("the parameters are: {}", names().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")),
        };
        Diag::error("mdl::space::unknown_param", format!("the behavior has no parameter `{name}`"), span(at), "no such parameter").with_help(help)
    };
    let outside = |what: String, name: &str, (lo, hi): (f64, f64), at: Range<usize>| {
        Diag::error("mdl::space::outside_range", format!("{what} is outside the range of `{name}`, [{lo}, {hi}]"), span(at), "outside the declared range")
            .with_help("the space file narrows a declared range; widen the `min` and `max` of the `<param>` itself to search beyond it")
    };
    for (key, value) in &parsed.params {
        let (name, at) = (key.get_ref(), value.span());
        let Some(p) = declared.iter().find(|p| &p.name == name) else {
            diags.push(unknown(name, key.span()));
            continue;
        };
        let entry = match value.get_ref() {
            v if number(v).is_some() => {
                let v = number(v).unwrap_or_default();
                match p.range {
                    Some(r) if v < r.0 || v > r.1 => Err(outside(v.to_string(), name, r, at)),
                    _ => Ok(Entry::Fixed(v)),
                }
            }
            toml::Value::Array(a) if a.len() == 2 && a.iter().all(|v| number(v).is_some()) => {
                let (lo, hi) = (number(&a[0]).unwrap_or_default(), number(&a[1]).unwrap_or_default());
                match p.range {
                    _ if lo >= hi => Err(Diag::error(
                        "mdl::space::empty_range",
                        format!("the range of `{name}` is empty: {lo} is not below {hi}"),
                        span(at),
                        "an empty range",
                    )
                    .with_help("write the lower bound first: `[lo, hi]` with lo < hi")),
                    Some(r) if lo < r.0 || hi > r.1 => Err(outside(format!("[{lo}, {hi}]"), name, r, at)),
                    _ => Ok(Entry::Range(lo, hi)),
                }
            }
            _ => Err(Diag::error("mdl::space::not_a_range", format!("`{name}` is neither a number nor a range"), span(at), "expected `[lo, hi]` or a number")
                .with_help(format!("`{name} = [lo, hi]` searches it in that range; `{name} = 0.5` fixes it"))),
        };
        match entry {
            Ok(e) => {
                entries.insert(name.clone(), e);
            }
            Err(d) => diags.push(d),
        }
    }
    let search = parsed.search.map(|list| {
        let mut chosen: Vec<String> = Vec::new();
        for n in list {
            let at = n.span();
            let name = n.into_inner();
            if !declared.iter().any(|p| p.name == name) {
                diags.push(unknown(&name, at));
            } else if let Some(Entry::Fixed(_)) = entries.get(&name) {
                diags.push(
                    Diag::error("mdl::space::searched_and_fixed", format!("`{name}` is both searched and fixed"), span(at), "searched here")
                        .with_help(format!("remove `{name}` from `search`, or give it a range in `[params]`")),
                );
            } else if !chosen.contains(&name) {
                chosen.push(name);
            }
        }
        chosen
    });
    diags.sort_by_key(|d| d.span());
    (entries, search)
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

    /// The codes of `build`'s errors: the behavior's, then the space file's.
    fn codes(spec: Option<&str>) -> (Vec<&'static str>, Vec<&'static str>) {
        let e = build(&params(), spec).unwrap_err();
        (e.behavior.iter().map(|d| d.code).collect(), e.space_file.iter().map(|d| d.code).collect())
    }

    #[test]
    fn what_cannot_be_searched_is_an_error_with_its_place() {
        let e = build(&params(), Some("search = [\"T\"]")).unwrap_err();
        assert_eq!((e.behavior[0].code, e.behavior[0].span()), ("mdl::space::no_range", Span::new(0, 1)));
        assert!(e.to_string().contains("no range"), "{e}");
        let e = build(&params(), Some("[params]\nkq = 3")).unwrap_err();
        assert_eq!((e.space_file[0].span(), e.space_file[0].help.as_deref()), (Span::new(9, 11), Some("did you mean `kp`?")));
        assert_eq!(codes(Some("[params]\nkp = [5, 2]")), (vec![], vec!["mdl::space::empty_range"]));
        assert_eq!(codes(Some("[params]\nkp = [-1, 2]")), (vec![], vec!["mdl::space::outside_range"]));
        assert_eq!(codes(Some("[params]\nkp = 40")), (vec![], vec!["mdl::space::outside_range"]));
        assert_eq!(codes(Some("[params]\nkp = \"x\"")), (vec![], vec!["mdl::space::not_a_range"]));
        assert_eq!(codes(Some("search = [\"kd\"]\n[params]\nkd = 0.5")), (vec![], vec!["mdl::space::searched_and_fixed"]));
        assert_eq!(codes(Some("search = 3")), (vec![], vec!["mdl::space::malformed"]));
        assert_eq!(codes(Some("[params\n")), (vec![], vec!["mdl::space::malformed"]));
        assert_eq!(codes(Some("[params]\nkp = 3\nkd = 0.5")), (vec!["mdl::space::nothing_to_search"], vec![]));
        assert_eq!(build(&[param("T", 0.4, None)], None).unwrap_err().behavior[0].code, "mdl::space::nothing_to_search");
        assert_eq!(build(&[], None).unwrap_err().behavior[0].code, "mdl::space::nothing_to_search");
        assert_eq!(build(&[param("z", 1.0, Some((1.0, 1.0)))], None).unwrap_err().behavior[0].code, "mdl::space::empty_range");
    }

    #[test]
    fn every_error_is_reported_not_only_the_first() {
        // A typo, a reversed range, a range beyond the declared one, a word, in the file; and in
        // the behavior, `T` searched without a range.
        let spec = "search = [\"kp\", \"T\", \"kx\"]\n[params]\nkq = [2, 6]\nkp = [6, 2]\nkd = [0, 9]\nT = \"slow\"\n";
        // In the order of the file.
        let (behavior, file) = codes(Some(spec));
        assert_eq!(behavior, ["mdl::space::no_range"]);
        assert_eq!(
            file,
            ["mdl::space::unknown_param", "mdl::space::unknown_param", "mdl::space::empty_range", "mdl::space::outside_range", "mdl::space::not_a_range"]
        );
    }
}
