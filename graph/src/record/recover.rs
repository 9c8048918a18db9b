//! [`recover`]: a valid recording from a damaged one (a run killed before it finished, a full
//! disk): every message of the complete chunks, with the metadata, schemas and channel ids of
//! the original, in a new file with a summary and footer.

use super::error::{mcap_detail, RecordError};
use crate::limits::MAX_RECORDING_BYTES;
use mcap::read::{LinearReader, MessageStream, Options};
use mcap::records::Record;
use mcap::{Compression, WriteOptions};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// What [`recover`] salvaged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Recovered {
    /// Messages copied.
    pub messages: u64,
    /// Log time of the last message copied (ns), if any.
    pub last_time_ns: Option<u64>,
    /// True if the damaged file ended cleanly after all (nothing was lost).
    pub complete: bool,
}

/// Reads `broken` up to the first damaged record and writes what came before to `fixed`.
/// Fails if `broken` cannot be read, is not MCAP at all (no header), is larger than
/// [`MAX_RECORDING_BYTES`], or if `fixed` cannot be written.
pub fn recover(broken: &Path, fixed: &Path) -> Result<Recovered, RecordError> {
    let read_err = |source| RecordError::Read { path: broken.to_path_buf(), source };
    let size = std::fs::metadata(broken).map_err(read_err)?.len();
    if size > MAX_RECORDING_BYTES {
        return Err(RecordError::Malformed {
            path: broken.to_path_buf(),
            reason: format!(
                "{size} bytes, more than the limit of {MAX_RECORDING_BYTES} bytes a recording may have \
                 (limits::MAX_RECORDING_BYTES)"
            ),
        });
    }
    let bytes = std::fs::read(broken).map_err(read_err)?;
    let malformed = |reason: String| RecordError::Malformed { path: broken.to_path_buf(), reason };
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(malformed("not an MCAP file (no MCAP magic at the start)".into()));
    }
    let write_err = |source| RecordError::Write { path: fixed.to_path_buf(), source };
    let file = File::create(fixed).map_err(|source| RecordError::Create { path: fixed.to_path_buf(), source })?;
    let mut out = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_threads(0)
        .create(BufWriter::new(file))
        .map_err(write_err)?;
    let mut complete = true;
    // Metadata records sit outside the chunks; stop at the first damaged record.
    let records = LinearReader::new_with_options(&bytes, Options::IgnoreEndMagic.into())
        .map_err(|e| malformed(mcap_detail(&e)))?;
    for r in records {
        match r {
            Ok(Record::Metadata(m)) => out.write_metadata(&m).map_err(write_err)?,
            Ok(Record::DataEnd(_)) => break,
            Ok(_) => {}
            Err(_) => {
                complete = false;
                break;
            }
        }
    }
    let (mut messages, mut last_time_ns) = (0, None);
    let stream = MessageStream::new_with_options(&bytes, Options::IgnoreEndMagic.into())
        .map_err(|e| malformed(mcap_detail(&e)))?;
    for m in stream {
        match m {
            Ok(m) => {
                out.write(&m).map_err(write_err)?;
                messages += 1;
                last_time_ns = Some(m.log_time);
            }
            Err(_) => {
                complete = false;
                break;
            }
        }
    }
    out.finish().map_err(write_err)?;
    Ok(Recovered { messages, last_time_ns, complete })
}
