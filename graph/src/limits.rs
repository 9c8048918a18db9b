//! Limits on what a diagram may ask for, checked before tick 0 so that no run aborts on an
//! allocation, runs for days or fills the disk by accident. Each limit is generous for the
//! paper's experiments (1 kHz, 100 s, 25 kernels, 5 sub-steps) by orders of magnitude; an error
//! names the limit and the value asked for.

/// Highest tick rate (Hz): 100 kHz, 100 times the paper's 1 kHz.
pub const MAX_RATE_HZ: f64 = 1e5;

/// Lowest tick rate (Hz): one tick per 1000 s.
pub const MIN_RATE_HZ: f64 = 1e-3;

/// Most ticks in one run: 10^8, 27.8 h simulated at 1 kHz (a 1 h run records about 1 GB).
pub const MAX_TICKS: u64 = 100_000_000;

/// Most integration sub-steps a block may take per tick.
pub const MAX_SUBSTEPS: u64 = 1_000;

/// Most kernels (basis functions, oscillators) in one block.
pub const MAX_KERNELS: usize = 10_000;

/// Most samples in a block's sliding window.
pub const MAX_WINDOW: usize = 1_000_000;

/// Most memory a block may preallocate (bytes): 256 MiB.
pub const MAX_BLOCK_BYTES: usize = 256 << 20;

/// What the engine keeps per port of a block (bytes, a bound: its spec, name, wiring and
/// schedule entries), for blocks whose number of ports is a parameter (`mux`, `demux`): their
/// ports count against [`MAX_BLOCK_BYTES`].
pub const PORT_BYTES: usize = 512;

/// Longest name (diagram, block), in bytes: the recording's file name is `<name>.mcap`.
pub const MAX_NAME_LEN: usize = 64;

/// Longest diagram file (bytes).
pub const MAX_DIAGRAM_BYTES: u64 = 16 << 20;

/// Longest recording that is read back whole (`plot`, `recover`), and longest file a block
/// reads (an `mcap_source`'s recording, a URDF), in bytes: 8 GiB.
pub const MAX_RECORDING_BYTES: u64 = 8 << 30;

/// Longest file a block reads (a URDF, a recording to replay) whose bytes a recording embeds
/// for `run --from` (bytes): 64 MiB. A longer one is recorded by length and SHA-256 only, and a
/// rerun reads it again and refuses it if it changed.
pub const MAX_EMBEDDED_INPUT_BYTES: u64 = 64 << 20;

/// How much of a user's value an error message quotes (characters); longer values are cut.
pub const QUOTE_CHARS: usize = 60;

/// The number of ticks of a run of `duration_s` at `rate_hz` (as [`crate::Simulation`] counts
/// them), or why it is refused: a rate outside [[`MIN_RATE_HZ`], [`MAX_RATE_HZ`]], no tick at
/// all, or more than [`MAX_TICKS`].
pub fn ticks(duration_s: f64, rate_hz: f64) -> Result<u64, String> {
    if !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&rate_hz) {
        return Err(format!("rate {rate_hz:?} Hz is outside the limits [{MIN_RATE_HZ:?}, {MAX_RATE_HZ:?}] Hz"));
    }
    let n = (duration_s * rate_hz).round();
    if n.is_nan() || n < 1.0 {
        return Err(format!(
            "duration {duration_s:?} s at {rate_hz:?} Hz is less than one tick ({:?} s)",
            1.0 / rate_hz
        ));
    }
    if n > MAX_TICKS as f64 {
        return Err(format!(
            "duration {duration_s:?} s at {rate_hz:?} Hz is {n:e} ticks, more than the limit of {MAX_TICKS:e} ticks \
             ({:?} s at this rate)",
            MAX_TICKS as f64 / rate_hz
        ));
    }
    Ok(n as u64)
}

/// Longest error message (characters); a longer one (it quotes a huge value) is cut.
pub const MAX_MESSAGE_CHARS: usize = 1000;

/// `text` cut to [`QUOTE_CHARS`] characters, with the full length said if it was cut.
pub fn quote(text: &str) -> String {
    cut(text, QUOTE_CHARS)
}

/// `text` cut to `max` characters, with the full length said if it was cut.
pub fn cut(text: &str, max: usize) -> String {
    match text.char_indices().nth(max) {
        None => text.to_string(),
        Some((i, _)) => format!("{}... ({} characters)", &text[..i], text.chars().count()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_bounded() {
        assert_eq!(ticks(125.0, 1000.0), Ok(125_000));
        for (d, r) in [(1.0, 1e300), (1.0, 5e-324), (1e300, 1000.0), (1e9, 1000.0), (1e-9, 1000.0), (1e5, 1e5)] {
            let e = ticks(d, r).unwrap_err();
            assert!(e.contains(&format!("{r:?}")) || e.contains(&format!("{d:?}")), "{e}");
            assert!(e.len() < 200, "{e}");
        }
        assert_eq!(ticks(MAX_TICKS as f64 / 1000.0, 1000.0), Ok(MAX_TICKS));
    }

    #[test]
    fn long_values_are_cut() {
        assert_eq!(quote("short"), "short");
        let long = "é".repeat(10_000);
        let q = quote(&long);
        assert!(q.len() < 200, "{q}");
        assert!(q.ends_with("(10000 characters)"), "{q}");
    }
}
