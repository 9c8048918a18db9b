//! The files blocks read while they are built (a user's URDF, a recording an `mcap_source`
//! replays), so that a recording can hold them and a rerun from it can use them again.
//!
//! Every block reads its file parameters through [`BuildCtx::read_file`](crate::BuildCtx::read_file),
//! which goes to [`InputFiles::read`]: the bytes come from the files given (a rerun from a
//! recording's provenance) or else from disk, and each file read is logged with its length
//! and SHA-256, with its bytes if it is at most [`MAX_EMBEDDED_INPUT_BYTES`] long. Build time
//! only: the tick never reads files.

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::{Arc, Mutex};

pub use crate::limits::{MAX_EMBEDDED_INPUT_BYTES, MAX_RECORDING_BYTES};

/// One file a block read: its length, hash and (when small enough) its bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputFile {
    /// Length (bytes).
    pub len: u64,
    /// SHA-256 of the bytes, lowercase hex.
    pub sha256: String,
    /// The bytes, if at most [`MAX_EMBEDDED_INPUT_BYTES`] long (else only the hash is kept).
    pub bytes: Option<Arc<Vec<u8>>>,
}

impl InputFile {
    /// The record of `bytes`.
    pub fn of(bytes: &[u8]) -> Self {
        let small = bytes.len() as u64 <= MAX_EMBEDDED_INPUT_BYTES;
        Self { len: bytes.len() as u64, sha256: sha256_hex(bytes), bytes: small.then(|| Arc::new(bytes.to_vec())) }
    }
}

/// The files read, by absolute path (as shown in messages).
pub type InputMap = BTreeMap<String, InputFile>;

/// SHA-256 of `bytes` as lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Where blocks' files come from (given bytes first, then disk), and what was read. Clones
/// share the log.
#[derive(Clone, Debug, Default)]
pub struct InputFiles {
    given: Arc<BTreeMap<String, Arc<Vec<u8>>>>,
    read: Arc<Mutex<InputMap>>,
}

impl InputFiles {
    /// Reads files from disk only.
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes the bytes of the files in `given` (by absolute path) instead of reading them.
    pub fn with_given(given: BTreeMap<String, Vec<u8>>) -> Self {
        let given = given.into_iter().map(|(k, v)| (k, Arc::new(v))).collect();
        Self { given: Arc::new(given), read: Arc::default() }
    }

    /// Takes the bytes held in `log` (the files a diagram read) instead of reading them again.
    pub fn replaying(log: &InputMap) -> Self {
        Self::with_given(log.iter().filter_map(|(k, f)| Some((k.clone(), f.bytes.as_deref()?.clone()))).collect())
    }

    /// The bytes of the file at `path` (absolute), from the given files or else from disk
    /// (refused unread if longer than [`MAX_RECORDING_BYTES`]); logged either way.
    pub fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        let key = path.display().to_string();
        let bytes = match self.given.get(&key) {
            Some(b) => b.as_ref().clone(),
            None => {
                let len = std::fs::metadata(path)?.len();
                if len > MAX_RECORDING_BYTES {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!("{len} bytes, more than the limit of {MAX_RECORDING_BYTES} bytes (limits::MAX_RECORDING_BYTES)"),
                    ));
                }
                std::fs::read(path)?
            }
        };
        let mut log = self.read.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        log.entry(key).or_insert_with(|| InputFile::of(&bytes));
        Ok(bytes)
    }

    /// Every file read so far.
    pub fn log(&self) -> InputMap {
        self.read.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn given_bytes_win_over_the_disk_and_every_read_is_logged() {
        let dir = tempfile_dir();
        let (a, b) = (dir.join("a.txt"), dir.join("b.txt"));
        std::fs::write(&a, "on disk").unwrap();
        std::fs::write(&b, "b on disk").unwrap();
        let files = InputFiles::with_given(BTreeMap::from([(a.display().to_string(), b"given".to_vec())]));
        assert_eq!(files.read(&a).unwrap(), b"given");
        assert_eq!(files.clone().read(&b).unwrap(), b"b on disk", "a clone shares the log");
        assert!(files.read(&dir.join("none")).is_err());
        let log = files.log();
        assert_eq!(log.len(), 2, "{log:?}");
        let rec = &log[&a.display().to_string()];
        assert_eq!((rec.len, rec.bytes.as_deref().map(Vec::as_slice)), (5, Some(&b"given"[..])));
        assert_eq!(rec.sha256, sha256_hex(b"given"));
        // FIPS 180-2's example
        assert_eq!(sha256_hex(b"abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn tempfile_dir() -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("pa-graph-input-files-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }
}
