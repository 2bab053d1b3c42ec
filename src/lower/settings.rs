//! The run settings a file gives in directives (`crate::syntax::directive`):
//! - `timeout(SECONDS)`, a step script's: how long a sequence may run before it ends unconverged
//!   (Table 6.1's `timeout`, whose value the thesis does not give);
//! - `repeat(N)` or `repeat(forever)`: how many times the behavior runs when the command line
//!   does not say (a walk written as key-pose slots repeats until stopped).

use crate::diag::Diag;
use crate::ir::{Repeat, DEFAULT_STEP_TIMEOUT};
use crate::syntax::directive::{Arg, Directive};

pub const INVALID_TIMEOUT: &str = "mdl::lower::invalid_timeout";
pub const INVALID_REPEAT: &str = "mdl::lower::invalid_repeat";

/// The one directive called `name` and its single argument; a second one, or one without
/// exactly one argument, is an error in `diags` (and the first good one counts).
fn the_one<'d>(directives: &'d [Directive], name: &str, code: &'static str, diags: &mut Vec<Diag>) -> Option<&'d Arg> {
    let mut found: Option<&Directive> = None;
    for d in directives.iter().filter(|d| d.name == name) {
        if let Some(first) = found {
            diags.push(
                Diag::error(code, format!("`{name}` is given twice"), d.span, format!("second `{name}`"))
                    .with_label(first.span, "first given here")
                    .with_help(format!("keep one `{name}` per file")),
            );
            continue;
        }
        found = Some(d);
    }
    match found?.single() {
        Ok(a) => Some(a),
        Err(e) => {
            diags.push(e);
            None
        }
    }
}

/// How many times the file's `repeat` directive runs the behavior, if it has one; a bad one is
/// an error in `diags`.
pub fn repeat(directives: &[Directive], diags: &mut Vec<Diag>) -> Option<Repeat> {
    let arg = the_one(directives, "repeat", INVALID_REPEAT, diags)?;
    match arg.text.as_str() {
        "forever" => Some(Repeat::Forever),
        text => match text.parse::<u32>() {
            Ok(n) if n > 0 => Some(Repeat::Times(n)),
            _ => {
                diags.push(
                    Diag::error(INVALID_REPEAT, format!("`repeat` takes a positive whole number or `forever`, not `{text}`"), arg.span, "not a count")
                        .with_help(
                            "`mdlc: repeat(forever)` runs the behavior until it is stopped (a walk of key poses); `mdlc: repeat(3)` runs it three times",
                        ),
                );
                None
            }
        },
    }
}

/// The most a timeout may be: a sequence that has not converged after a minute is not moving a
/// robot, and a larger value is a slip (milliseconds written as seconds).
pub const MAX_STEP_TIMEOUT: f64 = 60.0;

/// The step timeout the file's `timeout` directives give (`step`: the file is a step script),
/// or [`DEFAULT_STEP_TIMEOUT`]; a bad one is an error in `diags`.
pub fn step_timeout(directives: &[Directive], step: bool, diags: &mut Vec<Diag>) -> f64 {
    if !step {
        for d in directives.iter().filter(|d| d.name == "timeout") {
            diags.push(
                Diag::error(INVALID_TIMEOUT, "`timeout` applies to step scripts only", d.name_span, "not a step script").with_help(
                    "the timeout ends a step sequence that never converges; slots and Fourier behaviors have no sequences, so remove this directive",
                ),
            );
        }
        return DEFAULT_STEP_TIMEOUT;
    }
    let Some(arg) = the_one(directives, "timeout", INVALID_TIMEOUT, diags) else { return DEFAULT_STEP_TIMEOUT };
    match arg.text.parse::<f64>() {
        Ok(x) if x > 0.0 && x <= MAX_STEP_TIMEOUT => x,
        Ok(x) if x > MAX_STEP_TIMEOUT => {
            diags.push(
                Diag::error(INVALID_TIMEOUT, format!("a timeout of {} s is too long", arg.text), arg.span, format!("more than {MAX_STEP_TIMEOUT} s"))
                    .with_help(format!(
                        "the timeout is in seconds, at most {MAX_STEP_TIMEOUT} (the default is {DEFAULT_STEP_TIMEOUT}); for milliseconds divide by 1000"
                    )),
            );
            DEFAULT_STEP_TIMEOUT
        }
        _ => {
            diags.push(
                Diag::error(
                    INVALID_TIMEOUT,
                    format!("the timeout must be a positive number of seconds, not `{}`", arg.text),
                    arg.span,
                    "not a positive number",
                )
                .with_help(format!("write the seconds as a number, for example `mdlc: timeout(3)` (the default is {DEFAULT_STEP_TIMEOUT} s)")),
            );
            DEFAULT_STEP_TIMEOUT
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::directive::scan;

    fn read(src: &str, step: bool) -> (f64, Vec<(String, String)>) {
        let (ds, d) = scan(src, !step);
        assert!(d.is_empty(), "{d:?}");
        let mut diags = Vec::new();
        let t = step_timeout(&ds, step, &mut diags);
        (t, diags.iter().map(|d| (d.message.clone(), src[d.span().range()].to_string())).collect())
    }

    #[test]
    fn the_default_is_two_seconds_and_a_directive_sets_it() {
        assert_eq!(read("j8 0 2\n", true), (2.0, vec![]));
        assert_eq!(read("# mdlc: timeout(0.5)\nj8 0 2\n", true), (0.5, vec![]));
        assert_eq!(read("# mdlc: timeout( 60 )\n", true), (60.0, vec![]));
    }

    #[test]
    fn bad_values_are_errors_on_the_argument_and_keep_the_default() {
        for (arg, message) in [
            ("0", "the timeout must be a positive number of seconds, not `0`"),
            ("-1", "the timeout must be a positive number of seconds, not `-1`"),
            ("2s", "the timeout must be a positive number of seconds, not `2s`"),
            ("NaN", "the timeout must be a positive number of seconds, not `NaN`"),
            ("inf", "a timeout of inf s is too long"),
            ("2000", "a timeout of 2000 s is too long"),
        ] {
            let src = format!("# mdlc: timeout({arg})\n");
            assert_eq!(read(&src, true), (2.0, vec![(message.to_string(), arg.to_string())]), "{arg}");
        }
    }

    #[test]
    fn twice_or_outside_a_step_script_is_an_error() {
        let (t, d) = read("# mdlc: timeout(1)\n# mdlc: timeout(3)\n", true);
        assert_eq!((t, d), (1.0, vec![("`timeout` is given twice".to_string(), "timeout(3)".to_string())]));
        let (t, d) = read("<!-- mdlc: timeout(1) --><behavior/>", false);
        assert_eq!((t, d), (2.0, vec![("`timeout` applies to step scripts only".to_string(), "timeout".to_string())]));
        let (_, d) = read("# mdlc: timeout(1, 2)\n", true);
        assert_eq!(d, [("`timeout` takes one argument, not 2".to_string(), "timeout(1, 2)".to_string())]);
    }

    fn repeats(src: &str) -> (Option<Repeat>, Vec<String>) {
        let (ds, d) = scan(src, true);
        assert!(d.is_empty(), "{d:?}");
        let mut diags = Vec::new();
        let r = repeat(&ds, &mut diags);
        (r, diags.iter().map(|d| d.message.clone()).collect())
    }

    #[test]
    fn repeat_takes_a_positive_count_or_forever() {
        assert_eq!(repeats("<behavior/>"), (None, vec![]));
        assert_eq!(repeats("<!-- mdlc: repeat(forever) --><behavior/>"), (Some(Repeat::Forever), vec![]));
        assert_eq!(repeats("<!-- mdlc: repeat( 3 ) --><behavior/>"), (Some(Repeat::Times(3)), vec![]));
        for bad in ["0", "-1", "2.5", "always", "4294967296"] {
            let (r, d) = repeats(&format!("<!-- mdlc: repeat({bad}) --><behavior/>"));
            assert_eq!((r, d), (None, vec![format!("`repeat` takes a positive whole number or `forever`, not `{bad}`")]));
        }
        let (r, d) = repeats("<!-- mdlc: repeat(2) --><!-- mdlc: repeat(forever) --><behavior/>");
        assert_eq!((r, d), (Some(Repeat::Times(2)), vec!["`repeat` is given twice".to_string()]));
    }
}
