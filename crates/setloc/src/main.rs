//! `setloc` — guaranteed cooperative localization of drone fleets by interval analysis.
//!
//! The binary is thin: it parses arguments ([`cli`]), runs one command ([`cmd`]), prints
//! the solve summary ([`table`]) and draws pictures ([`figures`], [`eval_figures`]). The
//! algorithms live in the library crates (`setloc-model`, `setloc-coop`, `setloc-eval`).
//!
//! Exit codes: 0 solved, 1 inconsistent data (some drone's domain is empty), 2 bad input or
//! any other error (message on stderr).

mod cli;
mod cmd;
mod eval_figures;
mod figures;
mod replay_figures;
mod table;

use std::process::ExitCode;

fn main() -> ExitCode {
    exit_quietly_on_a_closed_stdout();
    run(cli::parse())
}

/// `setloc ... | head` closes the pipe early: `print!` then fails, which Rust reports as a
/// panic. Exit as a command killed by SIGPIPE does (status 141, nothing on stderr) instead;
/// every other panic keeps the default report.
fn exit_quietly_on_a_closed_stdout() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to stdout") && msg.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info);
    }));
}

/// Runs a parsed command line and maps its outcome to the exit code.
fn run(args: cli::Args) -> ExitCode {
    match cmd::dispatch(args) {
        Ok(cmd::Outcome::Solved) => ExitCode::SUCCESS,
        Ok(cmd::Outcome::Inconsistent) => ExitCode::from(1),
        // A reader that went away (`| head`) is no error of ours: exit as SIGPIPE would.
        Err(e)
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) =>
        {
            ExitCode::from(141)
        }
        Err(e) => {
            eprintln!("error: {}", message(&e));
            if let Some(h) = hint(&e) {
                eprintln!("hint: {h}");
            }
            ExitCode::from(2)
        }
    }
}

/// How to get past a limit the error reports, in terms of this command line's flags (the
/// libraries that raise these errors know nothing of flags).
fn hint(e: &anyhow::Error) -> Option<String> {
    use setloc_ctc::PaverError;
    let paver = e.chain().find_map(|c| c.downcast_ref::<PaverError>());
    match paver {
        Some(PaverError::EpsBelowFloor { dim, floor, .. }) => {
            let (name, flag) = match dim {
                0 => ("x", "--eps"),
                1 => ("y", "--eps"),
                2 => ("yaw", "--yaw-eps (which defaults to --eps)"),
                _ => return None,
            };
            Some(format!(
                "dimension {dim} is {name}: use {flag} >= {floor:.3e}, or narrower intervals \
                 (the floor grows with the magnitude of the coordinates)"
            ))
        }
        _ if e.chain().any(|c| {
            matches!(
                c.downcast_ref::<setloc_model::DataError>(),
                Some(setloc_model::DataError::TooLarge { .. })
            )
        }) =>
        {
            Some(
                "raise the limit with --max-output-mb MB, or simulate fewer drones, a shorter \
                 --duration, a lower --rate or a smaller --radio-range"
                    .into(),
            )
        }
        _ => None,
    }
}

/// The error and its causes, `: `-separated, skipping a cause its parent already quotes
/// (e.g. an I/O error inside a `DataError` that names the file).
fn message(e: &anyhow::Error) -> String {
    let mut s = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if s.contains(&c) {
            continue;
        }
        if !s.is_empty() {
            s.push_str(": ");
        }
        s.push_str(&c);
    }
    s
}
