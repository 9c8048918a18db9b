//! Issue #13: error reports are in colour on a terminal only. Under a pseudo-terminal (util-linux
//! `script`, on every Linux CI image: no pty crate needed) `check` on a broken diagram prints
//! ANSI colour; piped, or with `NO_COLOR` set, the same report has none.

use super::cli::{command, s, stderr};
use std::process::{Command, Stdio};

/// ANSI's control sequence introducer, with which every colour starts.
const CSI: &str = "\u{1b}[";

/// `pa-graph check FILE` under a pseudo-terminal (stdout and stderr both the pty, copied to
/// `script`'s stdout), with `NO_COLOR` set to `no_color` or unset; `None` if `script` is missing.
fn check_on_a_terminal(file: &str, no_color: Option<&str>) -> Option<(Option<i32>, String)> {
    let cmd = format!("'{}' check '{file}'", env!("CARGO_BIN_EXE_pa-graph"));
    let mut script = Command::new("script");
    // -q: no banner, -e: the command's exit status, -c: the command; the typescript to /dev/null
    script.args(["-qec", &cmd, "/dev/null"]).stdin(Stdio::null()).env_remove("NO_COLOR");
    if let Some(v) = no_color {
        script.env("NO_COLOR", v);
    }
    let out = script.output().ok()?;
    Some((out.status.code(), String::from_utf8_lossy(&out.stdout).into_owned()))
}

#[test]
fn error_reports_are_in_colour_on_a_terminal_only() {
    let broken = crate::common::repo("tests/broken/bad_wire.yaml");
    let Some((code, tty)) = check_on_a_terminal(s(&broken), None) else {
        eprintln!("note: no `script` command (util-linux) here: the terminal case is not tested");
        return;
    };
    assert_eq!(code, Some(1), "{tty}");
    assert!(tty.contains("error[schema]") && tty.contains("bad_wire.yaml:10:10"), "{tty}");
    assert!(tty.contains(&format!("{CSI}31merror[schema]")), "no red `error` on a terminal: {tty:?}");
    // NO_COLOR (any non-empty value), on the same terminal: the same report without colour
    let (code, plain) = check_on_a_terminal(s(&broken), Some("1")).unwrap();
    assert_eq!(code, Some(1), "{plain}");
    assert!(plain.contains("error[schema]") && plain.contains("bad_wire.yaml:10:10"), "{plain}");
    assert!(!plain.contains(CSI), "colour despite NO_COLOR: {plain:?}");
    // an empty NO_COLOR does not count (no-color.org)
    let (_, empty) = check_on_a_terminal(s(&broken), Some("")).unwrap();
    assert!(empty.contains(CSI), "{empty:?}");
    // piped: no colour
    let out = command().args(["check", s(&broken)]).env_remove("NO_COLOR").output().unwrap();
    let piped = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{piped}");
    assert!(piped.contains("error[schema]") && !piped.contains(CSI), "{piped:?}");
}
