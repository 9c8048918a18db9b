//! [`RecordError`]: everything that can go wrong writing or reading a recording.
//! Every variant names the file.

use std::io;
use std::path::PathBuf;
use thiserror::Error;

/// An error of the recording module. The path is always the recording file.
#[derive(Debug, Error)]
pub enum RecordError {
    /// The folder the recording should go to does not exist (it is not created for you).
    #[error("cannot create recording {}: folder {} does not exist", path.display(), folder.display())]
    MissingFolder {
        /// The recording file.
        path: PathBuf,
        /// Its missing parent folder.
        folder: PathBuf,
    },
    /// The file could not be created (permissions, a file where a folder should be...), or the
    /// writer thread could not be started.
    #[error("cannot create recording {}: {source}", path.display())]
    Create {
        /// The recording file.
        path: PathBuf,
        /// The operating system's reason.
        source: io::Error,
    },
    /// Writing the MCAP data failed (disk full, I/O error...).
    #[error("cannot write recording {}: {}", path.display(), mcap_detail(source))]
    Write {
        /// The recording file.
        path: PathBuf,
        /// The MCAP writer's error.
        source: mcap::McapError,
    },
    /// Writing failed part-way (disk full, file-size limit...): the run stopped, and the file was
    /// cut back to its last chunk written whole and finalised there (summary, footer): it reads
    /// as is, up to `kept_s`.
    #[error(
        "cannot write recording {}: {}; the recording is finalised with what fit ({messages} messages{}), readable as is",
        path.display(),
        mcap_detail(source),
        kept_s.map(|t| format!(", up to t = {t} s")).unwrap_or_default()
    )]
    WriteSealed {
        /// The recording file.
        path: PathBuf,
        /// The MCAP writer's error.
        source: mcap::McapError,
        /// Simulated time of the last message kept (s), if any.
        kept_s: Option<f64>,
        /// Messages kept.
        messages: u64,
    },
    /// Writing failed part-way and finalising the file failed too (no room even for its summary,
    /// a device that cannot be cut): `recover` rebuilds a file from its complete chunks.
    #[error(
        "cannot write recording {}: {}; finalising it failed too ({seal})",
        path.display(),
        mcap_detail(source)
    )]
    WriteUnsealed {
        /// The recording file.
        path: PathBuf,
        /// The MCAP writer's error.
        source: mcap::McapError,
        /// Why it could not be finalised.
        seal: io::Error,
    },
    /// A channel spec is invalid (bad topic, duplicate topic, `every` of 0).
    #[error("invalid channel {topic:?} for recording {}: {reason}", path.display())]
    Channel {
        /// The recording file.
        path: PathBuf,
        /// The channel's topic.
        topic: String,
        /// What is wrong.
        reason: String,
    },
    /// The recording metadata is invalid (rate not positive, NaN duration...).
    #[error("invalid metadata for recording {}: {reason}", path.display())]
    Meta {
        /// The recording file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A value to record was NaN or infinite. It was written as JSON `null`; the file is
    /// complete but breaks the recording contract.
    #[error("recording {}: non-finite value on {topic} at tick {tick} (written as null)", path.display())]
    NonFinite {
        /// The recording file.
        path: PathBuf,
        /// The first offending channel.
        topic: String,
        /// The first offending tick.
        tick: u64,
    },
    /// The writer thread panicked (a bug): the file is incomplete.
    #[error("recording {}: the writer thread panicked, the file is incomplete", path.display())]
    WriterPanicked {
        /// The recording file.
        path: PathBuf,
    },
    /// The recording could not be read from disk.
    #[error("cannot read recording {}: {source}", path.display())]
    Read {
        /// The recording file.
        path: PathBuf,
        /// The operating system's reason.
        source: io::Error,
    },
    /// The file is not a valid recording (not MCAP, wrong encoding, wrong message shape...).
    #[error("malformed recording {}: {reason}", path.display())]
    Malformed {
        /// The recording file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

/// The MCAP error's message, with the underlying I/O error spelled out (the crate's own message
/// for I/O errors does not include it).
pub(crate) fn mcap_detail(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::Io(io) => io.to_string(),
        other => other.to_string(),
    }
}
