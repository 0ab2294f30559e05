//! The command line's own checks: help text everywhere, sizes parsed.

use super::*;
use clap::CommandFactory;

/// Every option and subcommand of `--help` says what it does: clap prints an option
/// without a doc comment with no text at all.
#[test]
fn every_option_and_subcommand_has_help_text() {
    fn check(cmd: &clap::Command, path: &str, seen: &mut usize) {
        for a in cmd.get_arguments() {
            if a.is_hide_set() || a.get_id() == "help" || a.get_id() == "version" {
                continue;
            }
            let help = a.get_help().map(|h| h.to_string()).unwrap_or_default();
            assert!(help.len() > 10, "{path} --{}: no help text", a.get_id());
            *seen += 1;
        }
        for sub in cmd.get_subcommands() {
            if sub.get_name() == "help" {
                continue;
            }
            let about = sub.get_about().map(|h| h.to_string()).unwrap_or_default();
            assert!(about.len() > 10, "{path} {}: no help text", sub.get_name());
            check(sub, &format!("{path} {}", sub.get_name()), seen);
        }
    }
    let mut seen = 0;
    check(&Cli::command(), "restir", &mut seen);
    assert!(seen > 40, "only {seen} options found: the walk misses some");
}

#[test]
fn sizes_parse_and_out_of_range_ones_are_refused() {
    assert_eq!(parse_size("640x360"), Ok((640, 360)));
    assert_eq!(parse_size("8X2"), Ok((8, 2)));
    for bad in ["0x10", "10", "ax3", "16385x1", "-1x4"] {
        assert!(parse_size(bad).is_err(), "{bad}");
    }
}
