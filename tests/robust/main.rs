//! Issue #11 end to end, through the real `pa-graph` binary: interrupted and killed runs, closed
//! pipes, write errors, limits and error messages. One test binary, one file per defect.

#[path = "../common/mod.rs"]
mod common;

mod cli;
mod colour;
mod full_disk;
mod interrupt;
mod limits;
mod messages;

mod pipe;
