//! Issue 38, items 3 and 5–8, through the binary: plots that end on any
//! finite input and skip what is not finite, numeric flags with ranges,
//! outputs that never destroy a file, suite folders that keep to
//! themselves, and messages said once.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sttw-bounded-io-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

struct Out {
    ok: bool,
    stdout: String,
    stderr: String,
}

/// `sttw ARGS` in `dir`, which must end within `limit` (a plot that spins
/// forever fails here instead of hanging the suite).
fn sttw_within(dir: &Path, args: &[&str], limit: Duration) -> Out {
    // STTW_TEST_BIN runs these against another build (the one before the
    // fixes, to see each test fail first).
    let bin = std::env::var("STTW_TEST_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_sttw").to_string());
    let mut child = Command::new(bin)
        .current_dir(dir)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("sttw {args:?} did not end within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    Out {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn sttw(dir: &Path, args: &[&str]) -> Out {
    sttw_within(dir, args, Duration::from_secs(120))
}

fn is_png(path: &Path) -> bool {
    std::fs::read(path).map(|b| b.starts_with(b"\x89PNG")).unwrap_or(false)
}

fn mkfifo(path: &Path) -> bool {
    Command::new("mkfifo").arg(path).status().map(|s| s.success()).unwrap_or(false)
}

// ---- item 3: plots -------------------------------------------------------

#[test]
fn plot_training_skips_non_finite_rows_with_a_warning_and_ends() {
    let dir = scratch("plot-training");
    let run = dir.join("run");
    std::fs::create_dir_all(&run).unwrap();
    std::fs::write(
        run.join("episodes.csv"),
        "episode,return,max_distance_m\n1,2,3\n2,NaN,4\n3,inf,5\n4,-inf,6\n5,1e308,7\n6,-1e308,8\n7,3,NaN\n8,4,9\n",
    )
    .unwrap();
    let o = sttw(&dir, &["plot-training", "run", "--window", "2"]);
    assert!(o.ok, "{}", o.stderr);
    for (line, col) in [(3, "return"), (4, "return"), (5, "return"), (8, "max_distance_m")] {
        let w = format!("line {line}: column `{col}` is");
        assert!(o.stderr.contains(&w), "{w}: {}", o.stderr);
    }
    assert!(is_png(&run.join("training.png")));
    // One infinite return (the case that spun: the axis ran to infinity).
    let inf = dir.join("inf");
    std::fs::create_dir_all(&inf).unwrap();
    std::fs::write(inf.join("episodes.csv"), "episode,return,max_distance_m\n1,2,3\n2,inf,4\n3,5,6\n").unwrap();
    let o = sttw_within(&dir, &["plot-training", "inf"], Duration::from_secs(60));
    assert!(o.ok && o.stderr.contains("line 3: column `return` is inf"), "{}", o.stderr);
    assert!(is_png(&inf.join("training.png")));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn plot_series_of_huge_finite_values_ends_and_non_finite_ones_are_refused_by_row_and_column() {
    let dir = scratch("plot-series");
    std::fs::write(dir.join("big.csv"), "series,x,y\na,0,1e308\na,1,-1e308\nb,-1e308,0\nb,1e308,5\n").unwrap();
    let o = sttw(&dir, &["plot-series", "big.csv"]);
    assert!(o.ok && o.stderr.contains("4 points beyond ±1e300 are drawn on the chart's edge"), "{}", o.stderr);
    assert!(is_png(&dir.join("big.png")));
    std::fs::write(dir.join("flat.csv"), "series,x,y\na,1e300,1e300\na,1e300,1e300\n").unwrap();
    let o = sttw(&dir, &["plot-series", "flat.csv"]);
    assert!(o.ok, "{}", o.stderr);
    std::fs::write(dir.join("nan.csv"), "series,x,y\na,0,1\na,1,NaN\n").unwrap();
    let o = sttw(&dir, &["plot-series", "nan.csv"]);
    assert!(
        !o.ok && o.stderr.contains("line 3") && o.stderr.contains("y `NaN` is not a finite number"),
        "{}",
        o.stderr
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn plot_commands_read_only_regular_files_within_a_bound() {
    let dir = scratch("plot-read");
    let o = sttw_within(&dir, &["plot-series", "/dev/zero", "--out", "z.png"], Duration::from_secs(30));
    assert!(!o.ok && o.stderr.contains("not a regular file"), "{}", o.stderr);
    if mkfifo(&dir.join("f.csv")) {
        let o = sttw_within(&dir, &["plot-series", "f.csv"], Duration::from_secs(30));
        assert!(!o.ok && o.stderr.contains("not a regular file"), "{}", o.stderr);
        std::fs::create_dir_all(dir.join("run")).unwrap();
        assert!(mkfifo(&dir.join("run/episodes.csv")));
        let o = sttw_within(&dir, &["plot-training", "run"], Duration::from_secs(30));
        assert!(!o.ok && o.stderr.contains("not a regular file"), "{}", o.stderr);
    }
    let _ = std::fs::remove_dir_all(dir);
}

// ---- item 5: numeric flags -------------------------------------------------

#[test]
fn numeric_flags_outside_their_range_are_refused_with_the_range() {
    let dir = scratch("ranges");
    let cases: &[(&[&str], &str)] = &[
        (&["bench", "--batches", "18446744073709551615"], "from 1 to 1000"),
        (&["bench", "--batches", "0"], "from 1 to 1000"),
        (&["suite", "build", "--out", "s", "--validation", "1000000000000000000"], "from 1 to 10000"),
        (&["suite", "build", "--out", "s", "--validation", "0", "--test", "0"], "from 1 to 10000"),
        (&["suite", "build", "--out", "s", "--test", "0"], "from 1 to 10000"),
        (&["suite", "build", "--out", "s", "--threads", "0"], "from 1 to 256"),
        (&["table2", "--lookahead-m", "NaN"], "in [0.1, 100] m"),
        (&["table2", "--lookahead-m", "inf"], "in [0.1, 100] m"),
        (&["table2", "--lookahead-m=-inf"], "in [0.1, 100] m"),
        (&["table2", "--lookahead-m", "0"], "in [0.1, 100] m"),
        (&["table2", "--lookahead-m=-3"], "in [0.1, 100] m"),
        (&["eval", "--runs", "0"], "from 1 to 10000"),
        (&["eval", "--threads", "100000000000"], "from 1 to 256"),
        (&["select", "--run", "r", "--threads", "0"], "from 1 to 256"),
        (&["plot-training", "r", "--window", "0"], "from 1 to 100000"),
        (&["study", "--name", "rewards", "--out", "o", "--episodes", "0"], "from 1 to 500000"),
        (&["study", "--name", "rewards", "--out", "o", "--seeds", "1000"], "from 1 to 100"),
        (&["study", "--name", "rewards", "--out", "o", "--window", "0"], "from 1 to 100000"),
        (&["eigen", "--speed", "NaN"], "in [-100, 100] m/s"),
        (&["terrain", "gen", "--difficulty", "inf"], "in [0, 1]"),
    ];
    for (args, range) in cases {
        let o = sttw(&dir, args);
        assert!(!o.ok && o.stderr.contains("invalid value") && o.stderr.contains(range), "{args:?}: {}", o.stderr);
    }
    assert!(!dir.join("s").exists(), "nothing is written by a refused split");
    // The ranges are in --help.
    for (args, range) in [
        (&["bench", "--help"][..], "1 to 1000"),
        (&["eval", "--help"][..], "1 to 10000"),
        (&["table2", "--help"][..], "[0.1, 100]"),
        (&["suite", "build", "--help"][..], "1 to 10000"),
    ] {
        let o = sttw(&dir, args);
        assert!(o.ok && o.stdout.contains(range), "{args:?}: {}", o.stdout);
    }
    let _ = std::fs::remove_dir_all(dir);
}

// ---- item 6: outputs -------------------------------------------------------

#[test]
fn an_output_never_destroys_an_input_or_another_output() {
    let dir = scratch("outputs");
    std::fs::write(dir.join("keep.csv"), "precious\n").unwrap();
    let o = sttw(&dir, &["run", "--terrain", "straight", "--plot", "keep.csv"]);
    assert!(!o.ok && o.stderr.contains("keep.csv") && o.stderr.contains("does not end in .png"), "{}", o.stderr);
    assert_eq!(std::fs::read_to_string(dir.join("keep.csv")).unwrap(), "precious\n");

    let json = sttw(&dir, &["terrain", "show", "straight", "--json"]).stdout;
    std::fs::write(dir.join("T.json"), &json).unwrap();
    let o = sttw(&dir, &["terrain", "show", "T.json", "--png", "T.json"]);
    assert!(!o.ok && o.stderr.contains("does not end in .png"), "{}", o.stderr);
    // A terrain file named .png: refused as the same file, not emptied.
    std::fs::write(dir.join("T.png"), &json).unwrap();
    let o = sttw(&dir, &["terrain", "show", "T.png", "--png", "./T.png"]);
    assert!(!o.ok && o.stderr.contains("an output never replaces an input"), "{}", o.stderr);
    assert_eq!(std::fs::read_to_string(dir.join("T.png")).unwrap(), json);

    let o = sttw(&dir, &["terrain", "gen", "--out", "g.png", "--png", "g.png"]);
    assert!(!o.ok && o.stderr.contains("are the same file"), "{}", o.stderr);
    assert!(!dir.join("g.png").exists());
    let o = sttw(&dir, &["run", "--terrain", "straight", "--trace", "s.png", "--plot", "s.png"]);
    assert!(!o.ok && o.stderr.contains("are the same file"), "{}", o.stderr);
    assert!(!dir.join("s.png").exists());
    let o = sttw(&dir, &["run", "--terrain", "T.json", "--trace", "T.json"]);
    assert!(!o.ok && o.stderr.contains("an output never replaces an input"), "{}", o.stderr);
    assert_eq!(std::fs::read_to_string(dir.join("T.json")).unwrap(), json);
    let o = sttw(&dir, &["plot-series", "keep.csv", "--out", "keep.csv"]);
    assert!(!o.ok && o.stderr.contains("does not end in .png"), "{}", o.stderr);

    // What succeeds is whole, and no temporary file is left beside it.
    let o = sttw(&dir, &["terrain", "gen", "--out", "g.json", "--png", "g.png"]);
    assert!(o.ok, "{}", o.stderr);
    assert!(is_png(&dir.join("g.png")));
    let o = sttw(&dir, &["run", "--terrain", "g.json", "--trace", "s.csv", "--plot", "s.png"]);
    assert!(o.ok, "{}", o.stderr);
    assert!(is_png(&dir.join("s.png")) && std::fs::read_to_string(dir.join("s.csv")).unwrap().starts_with("t_s,"));
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("sttw-tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    let _ = std::fs::remove_dir_all(dir);
}

// ---- item 7: suite folders ---------------------------------------------------

/// A copy of suites/paper in `dir/paper`.
fn copy_paper(dir: &Path) -> PathBuf {
    let to = dir.join("paper");
    std::fs::create_dir_all(&to).unwrap();
    for e in std::fs::read_dir(repo().join("suites/paper")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
    to
}

#[test]
fn a_suite_reads_only_its_own_regular_files_and_takes_a_byte_order_mark() {
    let dir = scratch("suite");
    let paper = copy_paper(&dir);
    let policy = repo().join("models/td3_actor.onnx");
    let policy = policy.to_str().unwrap();
    let index = std::fs::read_to_string(paper.join("suite.json")).unwrap();
    std::fs::write(paper.join("suite.json"), format!("\u{feff}{index}")).unwrap();
    let o = sttw(&dir, &["eval", "--suite", "paper", "--controller", "pid", "--json", "--threads", "1"]);
    assert!(o.ok, "a BOM is accepted: {}", o.stderr);
    // A runway that is a link out of the folder is refused by name.
    std::fs::write(dir.join("outside.json"), std::fs::read(paper.join("test1.json")).unwrap()).unwrap();
    std::fs::remove_file(paper.join("test1.json")).unwrap();
    std::os::unix::fs::symlink(dir.join("outside.json"), paper.join("test1.json")).unwrap();
    let o = sttw(&dir, &["eval", "--suite", "paper", "--policy", policy, "--threads", "1"]);
    assert!(
        !o.ok && o.stderr.contains("test1.json") && o.stderr.contains("outside the split's folder"),
        "{}",
        o.stderr
    );
    std::fs::remove_file(paper.join("test1.json")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", paper.join("test1.json")).unwrap();
    let o = sttw_within(&dir, &["eval", "--suite", "paper", "--controller", "pid"], Duration::from_secs(30));
    assert!(!o.ok && o.stderr.contains("outside the split's folder"), "{}", o.stderr);
    let _ = std::fs::remove_dir_all(dir);
}

// ---- item 8: messages ------------------------------------------------------

#[test]
fn an_onnx_error_is_said_once_and_a_plot_dir_onto_a_file_is_named() {
    let dir = scratch("messages");
    std::fs::write(dir.join("bad.onnx"), "garbage\n").unwrap();
    let paper = copy_paper(&dir);
    let runs: [&[&str]; 4] = [
        &["run", "--terrain", "straight", "--controller", "td3", "--policy", "bad.onnx"],
        &["eval", "--terrain", "straight", "--policy", "bad.onnx"],
        &["eval", "--suite", paper.to_str().unwrap(), "--policy", "bad.onnx"],
        &["table2", "--terrain", "straight", "--policy", "bad.onnx"],
    ];
    for args in runs {
        let o = sttw(&dir, args);
        assert!(!o.ok, "{args:?}");
        assert_eq!(o.stderr.matches("not a readable ONNX model").count(), 1, "{args:?}: {}", o.stderr);
        assert!(o.stderr.contains("bad.onnx"), "{args:?}: {}", o.stderr);
    }
    std::fs::write(dir.join("afile"), "x").unwrap();
    let policy = repo().join("models/td3_actor.onnx");
    let o = sttw(&dir, &["eval", "--terrain", "straight", "--policy", policy.to_str().unwrap(), "--plot-dir", "afile"]);
    assert!(!o.ok && o.stderr.contains("--plot-dir afile: that is a file, not a folder"), "{}", o.stderr);
    let o = sttw(&dir, &["table2", "--terrain", "straight", "--plot-dir", "afile"]);
    assert!(!o.ok && o.stderr.contains("--plot-dir afile: that is a file, not a folder"), "{}", o.stderr);
    let _ = std::fs::remove_dir_all(dir);
}
