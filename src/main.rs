//! The `mdlc` command line. Argument parsing only; each subcommand lives in `cli/`.

mod cli;

use clap::{Parser, Subcommand};
use cli::exit;
use mdlc::lower::Given;
use mdlc::syntax::{ast::Dialect, Lang};

/// mdlc: check and compile robot motion description languages (step scripts, slot XML,
/// Fourier XML and the FCPCodebase slot dialect).
#[derive(Parser)]
#[command(name = "mdlc", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check behavior files against a robot model and report problems with their place in the
    /// file.
    ///
    /// Exit status: 0 no errors (warnings allowed), 1 errors (or warnings with
    /// --deny-warnings), 2 bad usage or an unreadable file.
    ///
    /// Examples:
    ///   mdlc check kick.xml
    ///   mdlc check --robot t1 examples/t1/*.xml
    ///   mdlc check --format json walk.xml | jq .message
    ///   mdlc check --param A1=57.2 --param 0=30 walk.xml script.step
    #[command(verbatim_doc_comment)]
    Check {
        /// Files to check; `-` reads standard input.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<String>,
        /// Robot model: a built-in name (nao, nao0..nao4, t1, k1) or a robot TOML file.
        #[arg(long, default_value = "nao", value_name = "ROBOT")]
        robot: String,
        /// Force the language instead of detecting it (XML root `type`, else step script).
        #[arg(long, value_enum)]
        lang: Option<LangArg>,
        /// Force the slot dialect instead of detecting it from the root element.
        #[arg(long, value_enum)]
        dialect: Option<DialectArg>,
        /// Give a parameter a value: `NAME=VALUE` for `$NAME`, `3=VALUE` or `p3=VALUE` for `p3`.
        #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
        params: Vec<Given>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = cli::check::Format::Human)]
        format: cli::check::Format,
        /// When to color the output (NO_COLOR is honoured by `auto`).
        #[arg(long, value_enum, default_value_t = cli::check::Color::Auto)]
        color: cli::check::Color,
        /// Exit with status 1 on warnings too.
        #[arg(long)]
        deny_warnings: bool,
    },
    /// Show a robot model: joint ids, names, ranges, speeds and the sensors expressions may read.
    Robot {
        /// A built-in name (nao, nao0..nao4, t1, k1) or a robot TOML file.
        #[arg(default_value = "nao")]
        robot: String,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum LangArg {
    /// step script (seed Appendix C.1)
    Step,
    /// slot XML with sine interpolation (seed C.2) or the FCP dialect
    Slot,
    /// Fourier XML (seed C.3)
    Fourier,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum DialectArg {
    /// the thesis's slot XML: delta in ms, sine interpolation
    Seed,
    /// FCPCodebase: delta in s, FCP joint ids, linear interpolation
    Fcp,
}

fn parse_param(s: &str) -> Result<Given, String> {
    let (name, value) = s.split_once('=').ok_or_else(|| format!("`{s}` is not NAME=VALUE"))?;
    let value: f64 = value.trim().parse().map_err(|_| format!("`{value}` is not a number"))?;
    if !value.is_finite() {
        return Err(format!("`{value}` is not a finite number"));
    }
    let name = name.trim();
    if name.is_empty() {
        return Err("the parameter name is empty".into());
    }
    Ok(Given { name: name.to_string(), value })
}

fn report(e: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "error: {e}");
}

fn main() {
    let cli = Cli::parse();
    let code = match cli.command {
        Command::Check { files, robot, lang, dialect, params, format, color, deny_warnings } => {
            match cli::load_robot(&robot) {
                Ok(robot) => {
                    let lang = lang.map(|l| match l {
                        LangArg::Step => Lang::Step,
                        LangArg::Slot => Lang::Slot,
                        LangArg::Fourier => Lang::Fourier,
                    });
                    let dialect = dialect.map(|d| match d {
                        DialectArg::Seed => Dialect::Seed,
                        DialectArg::Fcp => Dialect::Fcp,
                    });
                    let options = mdlc::driver::Options { lang, dialect, params };
                    cli::check::run(cli::check::Args { files, robot, options, format, color, deny_warnings })
                }
                Err(e) => {
                    report(&e);
                    exit::USAGE
                }
            }
        }
        Command::Robot { robot } => match cli::load_robot(&robot) {
            Ok(r) => cli::robot::run(&r),
            Err(e) => {
                report(&e);
                exit::USAGE
            }
        },
    };
    std::process::exit(code);
}
