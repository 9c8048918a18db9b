//! Seeded fuzzing of the diagram loader (issue #11): mutated diagrams never panic, never hang,
//! and every rejection is located (file:line:col, or `--set` and a position in its value).
//!
//! `FUZZ_CASES` (default 3000) mutants of the repository's diagrams go through
//! `diagram::load_str` in process; the accepted ones (up to `FUZZ_RUNS`, default 400) also run
//! 50 ms of simulated time. The crash corpus `tests/fuzz_corpus/*.yaml` (inputs that once
//! failed) is replayed first. A failing mutant is written to `target/fuzz-failures/` to be
//! added to the corpus. `FUZZ_SEED` changes the seed (default fixed, so CI is reproducible).

use pa_graph_engine::diagram::{load_str, DiagramError};
use pa_graph_engine::Simulation;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

/// A case that takes longer than this is a hang (a normal one takes milliseconds).
const HANG_BOUND: Duration = Duration::from_secs(20);

/// xorshift64*: reproducible choices.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
}

/// Values a hostile user types.
const AWKWARD: &[&str] = &[
    "0",
    "-1",
    "1e300",
    "-1e300",
    "5e-324",
    "1e-12",
    ".nan",
    ".inf",
    "-.inf",
    "2000000000",
    "1e8",
    "[]",
    "{}",
    "~",
    "\"\"",
    "[1, 2",
    "{a: 1",
    "'x'",
    "true",
    "-0",
    "99999999999999999999",
    "[0, 0, 0]",
    "&a 1",
    "*a",
    "!!binary aGk=",
    "\u{feff}",
    "\t",
    "é",
    "../../fig4",
    "/dev/null",
];

fn mutate(text: &str, rng: &mut Rng) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    for _ in 0..1 + rng.below(3) {
        if out.is_empty() {
            out.push(String::new());
        }
        let i = rng.below(out.len());
        match rng.below(9) {
            0 => {
                out.remove(i);
            }
            1 => {
                let l = out[i].clone();
                out.insert(i, l);
            }
            2 => {
                let j = rng.below(out.len());
                out.swap(i, j);
            }
            3 | 4 => {
                // Replace a value after `:` or in a list by an awkward one.
                let l = &out[i];
                let cut = l.rfind([':', ',', '[']).map_or(l.len(), |k| k + 1);
                out[i] = format!("{} {}", &l[..cut], rng.pick(AWKWARD));
            }
            5 => {
                // Replace a word by a word of another line (names, kinds, ports).
                let other = out[rng.below(out.len())].clone();
                let words: Vec<&str> =
                    other.split(|c: char| !c.is_alphanumeric() && c != '_').filter(|w| !w.is_empty()).collect();
                let mine: Vec<String> = out[i]
                    .split(|c: char| !c.is_alphanumeric() && c != '_')
                    .filter(|w| !w.is_empty())
                    .map(str::to_string)
                    .collect();
                if let (false, false) = (words.is_empty(), mine.is_empty()) {
                    let w = rng.pick(&mine).clone();
                    let to = words[rng.below(words.len())];
                    out[i] = out[i].replacen(&w, to, 1);
                }
            }
            6 => {
                // Shift the indentation.
                out[i] = if rng.below(2) == 0 { format!("  {}", out[i]) } else { out[i].trim_start().to_string() };
            }
            7 => {
                // Insert a character somewhere in the line.
                let l = &out[i];
                let at = l.char_indices().map(|(k, _)| k).nth(rng.below(l.chars().count() + 1)).unwrap_or(l.len());
                let c =
                    *rng.pick(&[":", "-", "[", "]", "{", "}", "#", "\"", "'", "&", "*", "|", ">", "%", "@", "\u{0}"]);
                out[i] = format!("{}{c}{}", &l[..at], &l[at..]);
            }
            _ => {
                // Truncate the file.
                out.truncate(i);
            }
        }
    }
    let mut s = out.join("\n");
    s.push('\n');
    s
}

/// What one case did.
enum Outcome {
    Accepted,
    Rejected,
    RunFailed,
}

/// Loads `text` (and runs it briefly if `run`); a panic or an unlocated rejection is an error.
fn one_case(text: &str, base: &Path, run: bool) -> Result<Outcome, String> {
    let reg = pa_graph_blocks::registry();
    let loaded = catch_unwind(AssertUnwindSafe(|| load_str(text, "fuzz.yaml", base, &reg, &[])))
        .map_err(|_| "panic while loading".to_string())?;
    let d = match loaded {
        Ok(d) => d,
        Err(e) => return located(&e).map(|()| Outcome::Rejected),
    };
    if !run {
        return Ok(Outcome::Accepted);
    }
    catch_unwind(AssertUnwindSafe(|| {
        let mut sim = Simulation::new(d);
        sim.set_duration(0.05);
        match sim.run() {
            Ok(()) => Outcome::Accepted,
            Err(e) => {
                assert!(!e.block.is_empty() && !e.port.is_empty(), "unlocated run error {e}");
                Outcome::RunFailed
            }
        }
    }))
    .map_err(|_| "panic while running".to_string())
}

/// Every rejection names a position in the file.
fn located(e: &DiagramError) -> Result<(), String> {
    match e.pos {
        Some(p) if p.line >= 1 && p.col >= 1 => Ok(()),
        _ => Err(format!("rejection without a position: {e}")),
    }
}

/// Runs `one_case` on a worker thread, failing if it takes longer than [`HANG_BOUND`].
fn bounded(text: String, base: PathBuf, run: bool) -> Result<Outcome, String> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(one_case(&text, &base, run));
    });
    rx.recv_timeout(HANG_BOUND).unwrap_or_else(|_| Err(format!("no answer within {HANG_BOUND:?} (a hang)")))
}

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn yaml_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    v.sort();
    v
}

fn save_failure(text: &str, k: u64) -> PathBuf {
    let dir = repo("target/fuzz-failures");
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join(format!("case-{k}.yaml"));
    let _ = std::fs::write(&path, text);
    path
}

#[test]
fn the_crash_corpus_replays_cleanly() {
    let files = yaml_files(&repo("tests/fuzz_corpus"));
    assert!(!files.is_empty(), "the corpus is empty");
    for f in files {
        let text = String::from_utf8_lossy(&std::fs::read(&f).unwrap()).into_owned();
        if let Err(e) = bounded(text, repo("diagrams"), true) {
            panic!("{}: {e}", f.display());
        }
    }
}

#[test]
fn mutated_diagrams_never_panic_hang_or_go_unlocated() {
    let cases = env_or("FUZZ_CASES", 3000);
    let runs = env_or("FUZZ_RUNS", 400);
    let mut rng = Rng(env_or("FUZZ_SEED", 0x5eed_1111) | 1);
    let mut seeds: Vec<(String, PathBuf)> = Vec::new();
    for dir in ["diagrams", "diagrams/examples"] {
        for f in yaml_files(&repo(dir)) {
            seeds.push((std::fs::read_to_string(&f).unwrap(), f.parent().unwrap().to_path_buf()));
        }
    }
    let (mut accepted, mut rejected, mut run_failed, mut ran) = (0u64, 0u64, 0u64, 0u64);
    let start = std::time::Instant::now();
    let mut failures = Vec::new();
    for k in 0..cases {
        let (text, base) = rng.pick(&seeds).clone();
        let mutant = mutate(&text, &mut rng);
        // Run the accepted ones while the budget lasts.
        let run = ran < runs;
        match bounded(mutant.clone(), base, run) {
            Ok(Outcome::Accepted) => accepted += 1,
            Ok(Outcome::Rejected) => rejected += 1,
            Ok(Outcome::RunFailed) => run_failed += 1,
            Err(e) => failures.push(format!("case {k} ({}): {e}", save_failure(&mutant, k).display())),
        }
        if run && accepted + run_failed > ran {
            ran = accepted + run_failed;
        }
    }
    eprintln!(
        "fuzz: {cases} cases, {rejected} rejected (all located), {accepted} accepted, {ran} run for 50 ms \
         ({run_failed} stopped with a located run error), {} failures, {:.1} s",
        failures.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(failures.is_empty(), "{} failing cases:\n{}", failures.len(), failures.join("\n"));
    assert!(rejected > cases / 4 && accepted > cases / 20, "the mutations should both break and keep diagrams");
}
