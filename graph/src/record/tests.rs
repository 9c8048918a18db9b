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

/// A file that accepts `budget` bytes, then fails every write with ENOSPC (a disk filling up).
struct FillingDisk {
    file: std::fs::File,
    budget: u64,
}

impl std::io::Write for FillingDisk {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if buf.len() as u64 > self.budget {
            return Err(std::io::Error::from_raw_os_error(28)); // ENOSPC
        }
        self.budget -= buf.len() as u64;
        self.file.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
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
}

#[test]
fn a_write_error_raises_the_flag_and_recover_keeps_the_complete_seconds() {
    let dir = scratch_dir("filling");
    let path = dir.join("full.mcap");
    let disk = FillingDisk { file: std::fs::File::create(&path).unwrap(), budget: 2_000_000 };
    let specs = specs();
    let frames = signals(&specs);
    let mut rec = Recorder::with_output(&path, Box::new(disk), &meta(), specs).unwrap();
    let mut failed_at = None;
    for (tick, buf) in frames.iter().enumerate().cycle().take(20 * TICKS as usize).enumerate().map(|(k, (_, b))| (k, b))
    {
        if rec.failed() {
            failed_at = Some(tick);
            break;
        }
        rec.record(tick as u64, buf);
        if tick % 100 == 0 {
            std::thread::sleep(std::time::Duration::from_millis(1)); // let the writer catch up
        }
    }
    let failed_at = failed_at.expect("the writer reports the full disk");
    let e = rec.finish().unwrap_err();
    assert!(e.to_string().contains("No space left on device") && e.to_string().contains("full.mcap"), "{e}");
    // The complete chunks (one per simulated second) are recoverable.
    let fixed = dir.join("fixed.mcap");
    let r = recover(&path, &fixed).unwrap();
    assert!(!r.complete);
    let rec = read(&fixed).unwrap();
    assert_eq!(rec.meta, meta());
    let t_last = r.last_time_ns.unwrap() as f64 / 1e9;
    assert!(
        t_last >= 1.0 - 1.0 / RATE_HZ && t_last <= failed_at as f64 / RATE_HZ,
        "recovered to {t_last} s, failed at tick {failed_at}"
    );
    let x = rec.series("/a/x").unwrap();
    assert_eq!(x.times_ns[0], 0);
    assert_eq!(x.len() as u64, x.times_ns.last().map(|&t| (t as f64 * RATE_HZ / 1e9).round() as u64 + 1).unwrap());
}
