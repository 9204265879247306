//! Argument parsing and dispatch. Every subcommand resolves its raw arguments
//! into library settings here, calls the library, and prints.

mod args;
mod commands;

use std::process::ExitCode;

use clap::Parser;

pub use args::Cli;

/// Parses the command line, runs the chosen subcommand and maps the outcome to
/// an exit code: 0 success, 1 a failed command, 2 a usage error. Every error is
/// one line on stderr.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("{}", usage_error(&e.to_string()));
            return ExitCode::from(2);
        }
    };
    match commands::dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::FAILURE
        }
    }
}

/// clap's usage error on one line: its message with the lines that follow it
/// (the missing arguments, a tip), and the help of the command it names in its
/// `Usage:` line.
fn usage_error(text: &str) -> String {
    let (message, rest) = text.split_once("\nUsage: ").unwrap_or((text, ""));
    let mut lines = message.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines
        .next()
        .unwrap_or("error: invalid arguments")
        .to_string();
    let details: Vec<&str> = lines.collect();
    let command: Vec<&str> = rest
        .split_whitespace()
        .take_while(|w| !w.starts_with(['-', '<', '[']))
        .collect();
    let command = if command.is_empty() {
        "dexgrasp".to_string()
    } else {
        command.join(" ")
    };
    let joined = match (details.is_empty(), first.ends_with(':')) {
        (true, _) => first,
        (false, true) => format!("{first} {}", details.join(", ")),
        (false, false) => format!("{first}; {}", details.join(", ")),
    };
    format!("{joined} (see `{command} --help`)")
}

/// The error and its causes on one line; a cause that its parent's message
/// already contains is not repeated.
fn one_line(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain().map(|c| c.to_string()) {
        if !text.contains(&cause) {
            if !text.is_empty() {
                text += ": ";
            }
            text += &cause;
        }
    }
    text.replace('\n', " ")
}

#[cfg(test)]
mod tests {
    use super::usage_error;

    #[test]
    fn usage_errors_keep_what_is_missing_and_name_the_command() {
        let clap = "error: the following required arguments were not provided:\n  --grasps <GRASPS>\n  --out <DIR>\n\nUsage: dexgrasp dataset run --grasps <GRASPS> --out <DIR>\n\nFor more information, try '--help'.\n";
        assert_eq!(
            usage_error(clap),
            "error: the following required arguments were not provided: --grasps <GRASPS>, --out <DIR> (see `dexgrasp dataset run --help`)"
        );
        let clap = "error: unexpected argument '--objectt' found\n\n  tip: a similar argument exists: '--object'\n\nUsage: dexgrasp grasp [OPTIONS]\n";
        assert_eq!(
            usage_error(clap),
            "error: unexpected argument '--objectt' found; tip: a similar argument exists: '--object' (see `dexgrasp grasp --help`)"
        );
        assert_eq!(
            usage_error("error: bad"),
            "error: bad (see `dexgrasp --help`)"
        );
    }
}
