//! Printing to stdout and stderr without panicking on a closed pipe.
//!
//! `println!` panics when the reader of a pipe has gone (`pa-graph check x | head -1`). The
//! [`out!`] and [`outln!`] macros write through [`stdout`] instead: on a broken pipe the
//! process ends quietly with [`BROKEN_PIPE_EXIT`], like a Unix tool killed by SIGPIPE.
//! Everything a command must finish (a recording) is finished before it prints.

use std::io::Write;

/// Exit status after a broken pipe: 128 + SIGPIPE (13), what a shell reports for `cat`.
pub const BROKEN_PIPE_EXIT: i32 = 141;

/// Writes `args` to stdout; a closed pipe ends the process quietly, another error is ignored
/// (there is nowhere left to report it).
pub fn stdout(args: std::fmt::Arguments) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(BROKEN_PIPE_EXIT);
        }
    }
}

/// Writes `args` to stderr, ignoring errors (a closed stderr must not turn an error into a panic).
pub fn stderr(args: std::fmt::Arguments) {
    let _ = std::io::stderr().lock().write_fmt(args);
}

/// `print!` that ends quietly on a closed pipe.
macro_rules! out {
    ($($arg:tt)*) => { $crate::output::stdout(format_args!($($arg)*)) };
}

/// `println!` that ends quietly on a closed pipe.
macro_rules! outln {
    () => { $crate::output::stdout(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::output::stdout(format_args!("{}\n", format_args!($($arg)*))) };
}

/// `eprintln!` that never panics.
macro_rules! errln {
    ($($arg:tt)*) => { $crate::output::stderr(format_args!("{}\n", format_args!($($arg)*))) };
}
