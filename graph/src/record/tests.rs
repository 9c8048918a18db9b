//! Recorder tests through the public API: round trip, determinism, back-pressure, errors.

use super::*;
use crate::port::PortType;
use std::path::{Path, PathBuf};

/// A fresh folder under the system's temp dir.
fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pa-graph-record-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// xorshift64*: a deterministic source of bits for the signal values.
struct Bits(u64);

impl Bits {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Any finite f64 (all exponents, subnormals, -0.0) or an awkward decimal.
    fn value(&mut self) -> f64 {
        const AWKWARD: [f64; 8] = [0.1, -0.0, 1e-7, 0.1 + 0.2, 5e-324, f64::MAX, 1e16, 3.0];
        let b = self.next();
        if b.is_multiple_of(4) {
            return AWKWARD[(b >> 8) as usize % AWKWARD.len()];
        }
        let v = f64::from_bits(self.next());
        if v.is_finite() {
            v
        } else {
            1.5
        }
    }
}

const RATE_HZ: f64 = 3000.0; // 1e9 / 3000 ns is not an integer: times must round
const TICKS: u64 = 3000;

fn meta() -> RecordMeta {
    RecordMeta {
        diagram: "record_test".into(),
        rate_hz: RATE_HZ,
        duration_s: TICKS as f64 / RATE_HZ,
        plots: String::new(),
    }
}

/// Every port type, different `every`s, with unrecorded slots between channels.
fn specs() -> Vec<ChannelSpec> {
    let types = [
        ("/a/x", PortType::F64, 1),
        ("/a/flag", PortType::Bool, 2),
        ("/b/p", PortType::Vec3, 3),
        ("/b/q", PortType::Quat, 1),
        ("/c/qj", PortType::Vector(7), 5),
        ("/c/J", PortType::Matrix(6, 7), 1),
        ("/d/w", PortType::Vec6, 10),
        ("/d/R", PortType::Mat3, 4),
        ("/e/late", PortType::F64, 1001),
    ];
    let mut offset = 1;
    types
        .iter()
        .map(|&(topic, ty, every)| {
            let spec = ChannelSpec { topic: topic.into(), ty, offset, every };
            offset += ty.width() + 2;
            spec
        })
        .collect()
}

/// The signal buffer of every tick.
fn signals(specs: &[ChannelSpec]) -> Vec<Vec<f64>> {
    let len = specs.iter().map(|c| c.offset + c.width()).max().unwrap() + 3;
    let mut bits = Bits(0x9e37_79b9_7f4a_7c15);
    (0..TICKS)
        .map(|_| {
            let mut buf: Vec<f64> = (0..len).map(|_| bits.value()).collect();
            for c in specs.iter().filter(|c| c.ty == PortType::Bool) {
                buf[c.offset] = (bits.next() % 2) as f64;
            }
            buf
        })
        .collect()
}

fn write_sample(path: &Path, queue_slots: usize) -> RecordStats {
    let specs = specs();
    let frames = signals(&specs);
    let mut rec = Recorder::with_queue(path, &meta(), specs, queue_slots).unwrap();
    for (tick, buf) in frames.iter().enumerate() {
        rec.record(tick as u64, buf);
    }
    rec.finish().unwrap()
}

/// Checks that `path` holds exactly the sample, values bit for bit.
fn assert_is_sample(path: &Path) {
    let rec = read(path).unwrap();
    assert_eq!(rec.meta, meta());
    let specs = specs();
    let frames = signals(&specs);
    assert_eq!(rec.topics().collect::<Vec<_>>(), specs.iter().map(|c| c.topic.as_str()).collect::<Vec<_>>());
    for c in &specs {
        let s = rec.series(&c.topic).unwrap();
        assert_eq!(s.port_type, Some(c.ty));
        let ticks: Vec<u64> = (0..TICKS).filter(|t| t % c.every == 0).collect();
        assert_eq!(s.len(), ticks.len(), "{}", c.topic);
        for (i, &tick) in ticks.iter().enumerate() {
            // round(tick * 1e9 / 3000) in exact integer arithmetic (never a tie: thirds).
            let ns = (tick * 1_000_000_000 + 1500) / 3000;
            assert_eq!(s.times_ns[i], ns, "{} tick {tick}", c.topic);
            assert_eq!(s.times[i], ns as f64 / 1e9);
            let want = &frames[tick as usize][c.offset..c.offset + c.width()];
            let got = &s.values[i];
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(got), bits(want), "{} tick {tick}", c.topic);
        }
    }
}

#[test]
fn round_trip_is_exact_for_every_port_type() {
    let dir = scratch_dir("round_trip");
    let path = dir.join("sample.mcap");
    let stats = write_sample(&path, DEFAULT_QUEUE_SLOTS);
    let expected: u64 = specs().iter().map(|c| TICKS.div_ceil(c.every)).sum();
    assert_eq!(stats.messages, expected);
    assert_eq!(stats.bytes, std::fs::metadata(&path).unwrap().len());
    assert_is_sample(&path);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn identical_runs_give_identical_bytes_whatever_the_queue() {
    let dir = scratch_dir("identical");
    let (a, b, c) = (dir.join("a.mcap"), dir.join("b.mcap"), dir.join("c.mcap"));
    let sa = write_sample(&a, DEFAULT_QUEUE_SLOTS);
    let sb = write_sample(&b, DEFAULT_QUEUE_SLOTS);
    let sc = write_sample(&c, 1);
    let (ba, bb, bc) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap(), std::fs::read(&c).unwrap());
    assert!(ba == bb && ba == bc, "files differ: {} {} {} bytes", ba.len(), bb.len(), bc.len());
    assert_eq!((sa.messages, sa.bytes), (sb.messages, sb.bytes));
    assert_eq!((sa.messages, sa.bytes), (sc.messages, sc.bytes));
    // The sample spans several chunks, so chunking is part of what is compared.
    let summary = mcap::read::Summary::read(&ba).unwrap().unwrap();
    let chunks = summary.stats.unwrap().chunk_count;
    assert!(chunks >= 3, "{chunks} chunks");
    eprintln!(
        "sample: {} messages, {} bytes, {chunks} chunks; stalls {} (default queue), {} (tiny)",
        sa.messages, sa.bytes, sa.stalls, sc.stalls
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_tiny_queue_stalls_but_loses_nothing() {
    let dir = scratch_dir("tiny_queue");
    let path = dir.join("tiny.mcap");
    // Raised to the largest frame: every tick-0-like frame fills the whole queue.
    let stats = write_sample(&path, 1);
    assert!(stats.stalls > 0, "{stats:?}");
    assert_is_sample(&path);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn dropping_without_finish_still_completes_the_file() {
    let dir = scratch_dir("drop");
    let path = dir.join("dropped.mcap");
    let spec = ChannelSpec { topic: "/a/y".into(), ty: PortType::F64, offset: 0, every: 1 };
    let mut rec = Recorder::create(&path, &meta(), vec![spec]).unwrap();
    for tick in 0..10 {
        rec.record(tick, &[tick as f64]);
    }
    drop(rec);
    let s = read(&path).unwrap().series("/a/y").unwrap().clone();
    assert_eq!(s.column(0).unwrap(), (0..10).map(f64::from).collect::<Vec<_>>());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn bad_paths_and_inputs_give_errors_naming_the_file() {
    let dir = scratch_dir("errors");
    let spec = || vec![ChannelSpec { topic: "/a/y".into(), ty: PortType::F64, offset: 0, every: 1 }];
    let create = |path: &Path, meta: &RecordMeta| Recorder::create(path, meta, spec()).err().unwrap();

    let missing = dir.join("no_such_folder").join("x.mcap");
    let e = create(&missing, &meta());
    assert!(matches!(e, RecordError::MissingFolder { .. }), "{e}");
    assert!(e.to_string().contains("no_such_folder"), "{e}");

    let file = dir.join("a_file");
    std::fs::write(&file, b"x").unwrap();
    for path in [file.join("x.mcap"), dir.clone()] {
        let e = create(&path, &meta());
        assert!(matches!(e, RecordError::Create { .. }), "{e}");
        assert!(e.to_string().contains(&path.display().to_string()), "{e}");
    }

    let ok = dir.join("ok.mcap");
    for bad in [RecordMeta { rate_hz: 0.0, ..meta() }, RecordMeta { duration_s: f64::NAN, ..meta() }] {
        let e = create(&ok, &bad);
        assert!(matches!(e, RecordError::Meta { .. }), "{e}");
    }
    let zero_every = vec![ChannelSpec { topic: "/a/y".into(), ty: PortType::F64, offset: 0, every: 0 }];
    let e = Recorder::create(&ok, &meta(), zero_every).err().unwrap();
    assert!(matches!(e, RecordError::Channel { .. }) && e.to_string().contains("/a/y"), "{e}");

    let e = read(&dir.join("absent.mcap")).unwrap_err();
    assert!(matches!(e, RecordError::Read { .. }) && e.to_string().contains("absent.mcap"), "{e}");
    let e = read(&file).unwrap_err();
    assert!(matches!(e, RecordError::Malformed { .. }) && e.to_string().contains("a_file"), "{e}");

    // A valid MCAP file that is not a recording (no pa-graph metadata).
    let foreign = dir.join("foreign.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(&foreign).unwrap())).unwrap();
    w.finish().unwrap();
    drop(w);
    let e = read(&foreign).unwrap_err();
    assert!(e.to_string().contains("metadata"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_recording_without_channels_is_valid() {
    let dir = scratch_dir("empty");
    let path = dir.join("empty.mcap");
    let mut rec = Recorder::create(&path, &meta(), Vec::new()).unwrap();
    rec.record(0, &[]);
    let stats = rec.finish().unwrap();
    assert_eq!(stats.messages, 0);
    let rec = read(&path).unwrap();
    assert_eq!(rec.all().len(), 0);
    assert_eq!(rec.meta.diagram, "record_test");
    let _ = std::fs::remove_dir_all(dir);
}

/// A file that may not grow beyond `limit` bytes (a disk filling up, a file-size limit): a
/// write is cut at the limit, the next one fails with `error` (ENOSPC); cutting the file frees
/// room again.
struct FillingDisk {
    file: std::fs::File,
    limit: u64,
    error: i32,
}

impl FillingDisk {
    fn new(path: &Path, limit: u64) -> Self {
        let file = std::fs::File::options().read(true).write(true).create(true).truncate(true).open(path).unwrap();
        Self { file, limit, error: 28 }
    }
}

impl std::io::Write for FillingDisk {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        use std::io::Seek;
        let room = self.limit.saturating_sub(self.file.stream_position()?);
        if room == 0 && !buf.is_empty() {
            return Err(std::io::Error::from_raw_os_error(self.error));
        }
        self.file.write(&buf[..buf.len().min(room as usize)])
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl std::io::Read for FillingDisk {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.file.read(buf)
    }
}

impl std::io::Seek for FillingDisk {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.file.seek(pos)
    }
}

impl super::writer::Output for FillingDisk {
    fn len(&mut self) -> std::io::Result<u64> {
        Ok(self.file.metadata()?.len())
    }

    fn set_len(&mut self, len: u64) -> std::io::Result<()> {
        self.file.set_len(len)
    }
}

/// Records the sample, cycled for 20 simulated seconds, onto `disk` until the recorder reports
/// the failure; returns the first tick it was seen and the error of `finish`.
fn record_until_full(path: &Path, disk: FillingDisk) -> (u64, RecordError) {
    let specs = specs();
    let frames = signals(&specs);
    let mut rec = Recorder::with_output(path, Box::new(disk), &meta(), specs).unwrap();
    for tick in 0..20 * TICKS {
        if rec.failed() {
            return (tick, rec.finish().unwrap_err());
        }
        rec.record(tick, &frames[(tick % TICKS) as usize]);
        if tick % 100 == 0 {
            std::thread::sleep(std::time::Duration::from_millis(1)); // let the writer catch up
        }
    }
    panic!("the writer never reported the full disk");
}

/// Checks that the file at `path` is a finalised recording (summary with statistics and chunk
/// indexes, footer) holding the sample from tick 0 without a gap, values bit for bit, up to the
/// end of a chunk (a whole simulated second) at or before `failed_at`; returns its last time (s).
fn assert_sealed_prefix(path: &Path, failed_at: u64) -> f64 {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().expect("a summary");
    let stats = summary.stats.clone().expect("statistics");
    assert!(!summary.chunk_indexes.is_empty() && stats.chunk_count as usize == summary.chunk_indexes.len());
    let mut counted = 0u64;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        m.unwrap();
        counted += 1;
    }
    assert_eq!(stats.message_count, counted);
    let rec = read(path).unwrap();
    assert_eq!(rec.meta, meta());
    let specs = specs();
    let frames = signals(&specs);
    let x = rec.series("/a/x").unwrap();
    let last_tick = (*x.times_ns.last().unwrap() as f64 * RATE_HZ / 1e9).round() as u64;
    assert_eq!(x.len() as u64, last_tick + 1, "a gap in /a/x");
    assert_eq!((last_tick + 1) % TICKS, 0, "not cut at a chunk's end: last tick {last_tick}");
    assert!(last_tick < failed_at, "kept tick {last_tick}, failed at {failed_at}");
    for c in &specs {
        let s = rec.series(&c.topic).unwrap();
        for (i, &ns) in s.times_ns.iter().enumerate() {
            let tick = (ns as f64 * RATE_HZ / 1e9).round() as u64;
            let want = &frames[(tick % TICKS) as usize][c.offset..c.offset + c.width()];
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&s.values[i]), bits(want), "{} tick {tick}", c.topic);
        }
    }
    x.times.last().copied().unwrap()
}

#[test]
fn a_write_error_stops_the_run_and_the_file_is_finalised_up_to_its_last_whole_second() {
    let dir = scratch_dir("filling");
    let path = dir.join("full.mcap");
    let (failed_at, e) = record_until_full(&path, FillingDisk::new(&path, 2_000_000));
    let text = e.to_string();
    assert!(text.contains("No space left on device") && text.contains("full.mcap"), "{text}");
    let RecordError::WriteSealed { kept_s, messages, .. } = e else { panic!("not finalised: {text}") };
    let t_last = assert_sealed_prefix(&path, failed_at);
    assert!(t_last >= 1.0 - 1.0 / RATE_HZ, "only {t_last} s kept");
    assert_eq!(kept_s, Some(t_last));
    assert!(text.contains(&format!("{messages} messages")) && text.contains(&format!("t = {t_last} s")), "{text}");
    // `recover` finds nothing to repair.
    let r = recover(&path, &dir.join("fixed.mcap")).unwrap();
    assert!(r.complete && r.messages == messages, "{r:?}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_disk_that_fills_up_with_the_summary_still_gets_a_finalised_file() {
    // The whole sample's file is a little larger than its data: the last chunk or the summary
    // is what does not fit, at `finish`.
    let dir = scratch_dir("filling_at_end");
    let whole = dir.join("whole.mcap");
    write_sample(&whole, DEFAULT_QUEUE_SLOTS);
    let size = std::fs::metadata(&whole).unwrap().len();
    let path = dir.join("full.mcap");
    let specs = specs();
    let frames = signals(&specs);
    let mut rec = Recorder::with_output(&path, Box::new(FillingDisk::new(&path, size - 100)), &meta(), specs).unwrap();
    for (tick, buf) in frames.iter().enumerate().take(TICKS as usize) {
        rec.record(tick as u64, buf);
    }
    let e = rec.finish().unwrap_err();
    assert!(matches!(e, RecordError::WriteSealed { .. }), "{e}");
    let bytes = std::fs::read(&path).unwrap();
    assert!(mcap::read::Summary::read(&bytes).unwrap().is_some(), "no summary");
    assert!(read(&path).is_ok());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_file_that_cannot_be_cut_is_reported_as_not_finalised() {
    let dir = scratch_dir("uncut");
    let path = dir.join("full.mcap");
    // No room at all once full, and the cut itself fails (as on /dev/full).
    struct Uncut(FillingDisk);
    impl std::io::Write for Uncut {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0.write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            self.0.flush()
        }
    }
    impl std::io::Read for Uncut {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            self.0.read(buf)
        }
    }
    impl std::io::Seek for Uncut {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            self.0.seek(pos)
        }
    }
    impl super::writer::Output for Uncut {
        fn len(&mut self) -> std::io::Result<u64> {
            self.0.len()
        }
        fn set_len(&mut self, _: u64) -> std::io::Result<()> {
            Err(std::io::Error::from_raw_os_error(22)) // EINVAL
        }
    }
    let specs = specs();
    let frames = signals(&specs);
    let disk = Uncut(FillingDisk::new(&path, 500_000));
    let mut rec = Recorder::with_output(&path, Box::new(disk), &meta(), specs).unwrap();
    let mut tick = 0;
    while !rec.failed() && tick < 20 * TICKS {
        rec.record(tick, &frames[(tick % TICKS) as usize]);
        tick += 1;
    }
    let e = rec.finish().unwrap_err();
    assert!(matches!(e, RecordError::WriteUnsealed { .. }), "{e}");
    assert!(e.to_string().contains("finalising it failed too"), "{e}");
    // the complete chunks are still there for `recover`
    let r = recover(&path, &dir.join("fixed.mcap")).unwrap();
    assert!(!r.complete && r.messages > 0, "{r:?}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn due_patterns_too_long_to_tabulate_and_skipped_ticks_record_the_same() {
    // `every` 4099 and 2: their period (8198 ticks) exceeds the tick thread's table, so the
    // recorder tests each channel on each tick; `every` 3 and 2 are tabulated (period 6). Both
    // with ticks skipped (the phase is then recomputed) and an empty vector channel.
    let dir = scratch_dir("schedule");
    for (slow, path) in [(4099u64, dir.join("untabulated.mcap")), (3, dir.join("tabulated.mcap"))] {
        let specs = vec![
            ChannelSpec { topic: "/a/y".into(), ty: PortType::F64, offset: 0, every: slow },
            ChannelSpec { topic: "/b/y".into(), ty: PortType::Vec3, offset: 1, every: 2 },
            ChannelSpec { topic: "/c/y".into(), ty: PortType::Vector(0), offset: 4, every: 5 },
        ];
        let mut rec = Recorder::create(&path, &meta(), specs).unwrap();
        let ticks: Vec<u64> = (0..10_000u64).filter(|t| t % 7 != 3).collect();
        for &tick in &ticks {
            let t = tick as f64;
            rec.record(tick, &[t, t + 0.25, -t, t * 0.5]);
        }
        rec.finish().unwrap();
        let r = read(&path).unwrap();
        let due = |every: u64| ticks.iter().copied().filter(move |t| t % every == 0);
        let a = r.series("/a/y").unwrap();
        assert_eq!(a.column(0).unwrap(), due(slow).map(|t| t as f64).collect::<Vec<_>>(), "every {slow}");
        let b = r.series("/b/y").unwrap();
        let expected: Vec<Vec<f64>> = due(2).map(|t| t as f64).map(|t| vec![t + 0.25, -t, t * 0.5]).collect();
        assert_eq!(b.values, expected);
        assert_eq!(r.series("/c/y").unwrap().values.len(), due(5).count());
    }
    let _ = std::fs::remove_dir_all(dir);
}
