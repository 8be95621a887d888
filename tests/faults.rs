//! Faults and hostile input (issue 17): every case ends in bounded time with a clean error
//! naming what to change, and outputs are complete or untouched.

mod common;
use common::{example, stepflex, temp_dir, with_stdin};

use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use stepflex::{Error, Input, Machine, Simulation};

/// A writer that fails after `budget` bytes, as a full disk does.
struct FullDisk {
    budget: usize,
}

impl Write for FullDisk {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if buf.len() > self.budget {
            return Err(std::io::Error::other("No space left on device"));
        }
        self.budget -= buf.len();
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Regression: a trace that cannot be written used to deadlock the run (the recorder returned
/// while the plant thread was blocked sending into the bounded channel). Any stage's failure
/// must stop every stage.
#[test]
fn a_failing_trace_stops_every_stage() {
    let machine = Machine::preset("fabathome-model1").unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let sim = Simulation::new(&machine);
        let trace: Box<dyn Write + Send> = Box::new(FullDisk { budget: 64 * 1024 });
        let result = sim.run_with(
            Input::open(&example("circle.gcode")).unwrap(),
            Some((trace, PathBuf::from("full/trace.csv"))),
            &mut |_| {},
            &mut |_| {},
        );
        let _ = tx.send(result.map(|_| ()));
    });
    let result = rx
        .recv_timeout(Duration::from_secs(120))
        .expect("the run must end, not hang");
    match result {
        Err(Error::Io { path, .. }) => assert_eq!(path, PathBuf::from("full/trace.csv")),
        other => panic!("expected the trace's I/O error, got {other:?}"),
    }
}

/// One line can ask for days of simulated time: the run stops at once at that line with exit
/// 2 and names the limit, instead of simulating for hours.
#[test]
fn unbounded_simulated_time_is_refused_at_its_line() {
    let many_e: Vec<u8> = b"G21\nG91\n"
        .iter()
        .copied()
        .chain(b"G1 E100000 F60000\n".repeat(2000))
        .collect();
    let programs: &[&[u8]] = &[
        b"G4 S1000000\n",
        b"G21\nG90\nG1 X20 Y20 F600\nG1 X160 E.1 F0.0001\n",
        b"G21\nG90\nM220 S0.000000001\nG1 X50 Y50 F600\n",
        b"G21\nG90\nSET_VELOCITY_LIMIT VELOCITY=0.0000000001\nG1 X50 Y50 F600\n",
        b"G21\nG90\nM204 S0.000000001\nG1 X50 Y50 F600\n",
        &many_e,
        b"G21\nG90\nG1 X155 E-1000000000 F600\n",
        // Ticks past 2^62 used to overflow the step merge key and lose steps.
        b"G1 X3 E1 F0.00000000001\n",
    ];
    for program in programs {
        let started = Instant::now();
        let machine = if program.starts_with(b"G21\nG90\nM204") {
            // Acceleration matters only with trapezoids.
            vec!["--set", "firmware.acceleration=500"]
        } else {
            Vec::new()
        };
        let mut args = vec!["run", "-", "--quiet"];
        args.extend(&machine);
        let out = with_stdin(&args, program);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("--max-sim-time")
                || err.contains("max_extrude_only_distance")
                || err.contains("motor steps")
                || err.contains("any machine uses"),
            "{err}"
        );
        assert!(err.contains("line "), "{err}");
        assert!(started.elapsed() < Duration::from_secs(60));
        let out = with_stdin(&["steps", "-"], program);
        assert_eq!(out.status.code(), Some(2));
    }
}

/// Profile and flag values far outside any machine are refused before any work, naming the
/// key and its range, with compact numbers.
#[test]
fn absurd_values_are_refused_naming_the_key() {
    let rect = example("rectangle.gcode");
    let rect = rect.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["--set", "actuator.natural_frequency_hz=1e9"],
            "actuator.natural_frequency_hz",
        ),
        (
            &["--set", "firmware.acceleration=1e-300"],
            "firmware.acceleration",
        ),
        (
            &["--set", "firmware.min_pulse_ns=4294967295"],
            "firmware.min_pulse_ns",
        ),
        (
            &["--set", "firmware.timer_hz=10000000000"],
            "firmware.timer_hz",
        ),
        (
            &["--set", "firmware.lookahead_blocks=4"],
            "firmware.lookahead_blocks",
        ),
        (&["--dt", "1e-12"], "dt"),
        (&["--speed", "1e-300"], "speed"),
        (&["--speed", "0"], "speed"),
        (&["--speed", "-5"], "speed"),
        (&["--speed", "NaN"], "speed"),
        (&["--speed", "inf"], "speed"),
        (&["--pace", "1e-20"], "pace"),
        (&["--pace", "1e-300"], "pace"),
        (&["--trace-hz", "0"], "trace-hz"),
        (&["--trace-hz", "-5"], "trace-hz"),
        (&["--trace-hz", "NaN"], "trace-hz"),
    ];
    for (args, key) in cases {
        let out = stepflex()
            .args(["run", rect, "--quiet"])
            .args(*args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(key), "{args:?}: {err}");
        assert!(err.lines().count() <= 2, "{args:?}: {err}");
        assert!(!err.contains("000000000000"), "numbers are compact: {err}");
    }
    let out = stepflex()
        .args(["paper", "--turns", "4294967295", "--out"])
        .arg(temp_dir("paper-turns").join("o"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// `steps x.gcode --out x.gcode` used to truncate its own input.
#[test]
fn an_output_that_is_the_input_is_refused() {
    let dir = temp_dir("same-file");
    let file = dir.join("x.gcode");
    std::fs::copy(example("rectangle.gcode"), &file).unwrap();
    let before = std::fs::read(&file).unwrap();
    let out = stepflex()
        .arg("steps")
        .arg(&file)
        .arg("--out")
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(&file).unwrap(), before);
}

/// `sweep -` used to give every case after the first an empty program: standard input is
/// read once and shared.
#[test]
fn sweep_shares_standard_input_between_cases() {
    let dir = temp_dir("sweep-stdin");
    let program = std::fs::read(example("rectangle.gcode")).unwrap();
    let out_dir = dir.join("out");
    let out = with_stdin(
        &[
            "sweep",
            "-",
            "--ideal",
            "--speed",
            "5,10,20",
            "--out",
            out_dir.to_str().unwrap(),
        ],
        &program,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(out_dir.join("sweep.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let moves = header.iter().position(|c| *c == "moves").unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 3);
    assert!(rows
        .iter()
        .all(|r| r[moves] == rows[0][moves] && r[moves] != "0"));
}

/// `--out DIR` ends as exactly this run's files: files of an earlier run do not survive, a
/// directory of the user's own files is refused (not deleted), and no staging directory is
/// left behind.
#[test]
fn output_directory_is_replaced_whole_or_untouched() {
    let dir = temp_dir("outdir");
    let out_dir = dir.join("o");
    let rect = example("rectangle.gcode");
    let run = |extra: &[&str]| {
        stepflex()
            .args([
                "run",
                rect.to_str().unwrap(),
                "--ideal",
                "--rigid-structure",
                "--quiet",
            ])
            .arg("--out")
            .arg(&out_dir)
            .args(extra)
            .output()
            .unwrap()
    };
    assert!(run(&[]).status.success());
    std::fs::write(out_dir.join("stale.txt"), "from an earlier run").unwrap();
    assert!(run(&[]).status.success());
    assert!(!out_dir.join("stale.txt").exists());
    assert!(out_dir.join("summary.json").exists());
    // A directory that no stepflex run wrote.
    let mine = dir.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("thesis.tex"), "precious").unwrap();
    let out = stepflex()
        .args(["run", rect.to_str().unwrap(), "--quiet", "--out"])
        .arg(&mine)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(mine.join("thesis.tex")).unwrap(),
        "precious"
    );
    // A failed run leaves the previous output as it was and no staging directory.
    let before = std::fs::read(out_dir.join("summary.json")).unwrap();
    let out = with_stdin(
        &[
            "run",
            "-",
            "--quiet",
            "--strict",
            "--out",
            out_dir.to_str().unwrap(),
        ],
        b"G1 X10 Q\n",
    );
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(out_dir.join("summary.json")).unwrap(), before);
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("partial") || n.contains("replaced"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// A closed stdout is a clean exit for every subcommand, not a panic (rc 101).
#[test]
fn closed_stdout_is_not_a_panic() {
    for args in [
        vec!["machine", "list"],
        vec!["machine", "show", "fabathome-model1"],
    ] {
        let mut child = stepflex()
            .args(&args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        assert_ne!(out.status.code(), Some(101), "{args:?}");
    }
}

/// Exit codes: bad input is 2, an I/O failure (the output cannot be created) is 1.
#[test]
fn exit_codes_separate_bad_input_from_failures() {
    let rect = example("rectangle.gcode");
    let out = stepflex()
        .args(["run", "/nonexistent/file.gcode", "--quiet"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = stepflex()
        .args([
            "run",
            rect.to_str().unwrap(),
            "--quiet",
            "--out",
            "/proc/stepflex-out",
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Output size is bounded by a setting: past `--max-output` the run stops with exit 2 naming
/// the limit, and nothing is left (the step CSV and the run directory are staged).
#[test]
fn output_size_is_bounded() {
    let dir = temp_dir("max-output");
    let rect = example("rectangle.gcode");
    let csv = dir.join("steps.csv");
    let out = stepflex()
        .args([
            "steps",
            rect.to_str().unwrap(),
            "--max-output",
            "2000",
            "--out",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--max-output"), "{err}");
    assert!(!csv.exists());
    let run_dir = dir.join("run");
    let out = stepflex()
        .args([
            "run",
            rect.to_str().unwrap(),
            "--quiet",
            "--max-output",
            "5000",
            "--out",
        ])
        .arg(&run_dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--max-output"), "{err}");
    assert!(!run_dir.exists());
    let left = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(left, 0, "staging files left behind");
}

/// SIGINT/SIGTERM/SIGHUP stop a run: the stages stop, the staging directory is removed, the
/// output directory is untouched, and the exit code is 128 + the signal.
#[cfg(unix)]
#[test]
fn signals_stop_the_run_and_clean_up() {
    for (signal, code) in [("TERM", 143), ("INT", 130), ("HUP", 129)] {
        let dir = temp_dir(&format!("signal-{signal}"));
        let out_dir = dir.join("o");
        // Paced at real time: the circle takes about a minute.
        let child = stepflex()
            .args([
                "run",
                example("circle.gcode").to_str().unwrap(),
                "--quiet",
                "--pace",
                "1",
            ])
            .arg("--out")
            .arg(&out_dir)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(1500));
        let status = std::process::Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
        let started = Instant::now();
        let out = child.wait_with_output().unwrap();
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "{signal}: slow to stop"
        );
        assert_eq!(out.status.code(), Some(code), "{signal}");
        assert!(!out_dir.exists(), "{signal}");
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            0,
            "{signal}: staging left"
        );
    }
}

/// Profile mistakes get one line naming the place and what is allowed.
#[test]
fn profile_errors_are_one_line_and_helpful() {
    let dir = temp_dir("profile-errors");
    let rect = example("rectangle.gcode");
    let out = stepflex()
        .args([
            "steps",
            rect.to_str().unwrap(),
            "--set",
            "beams.diamter_mm=5",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("did you mean 'beams.diameter_mm'"), "{err}");
    let profile = dir.join("bad.toml");
    let text = stepflex::machine::preset_toml("fabathome-model1")
        .unwrap()
        .replace("acceleration = \"none\"", "acceleration = \"fast\"");
    std::fs::write(&profile, text).unwrap();
    let out = stepflex()
        .args(["steps", rect.to_str().unwrap(), "--machine"])
        .arg(&profile)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("line ") && err.contains("\"none\""), "{err}");
}

/// Lenient reading has a ceiling: binary junk, or a file mostly in error, is refused (exit 2)
/// instead of simulated as "0 moves, exit 0".
#[test]
fn junk_is_not_gcode() {
    for sub in ["steps", "run", "inspect"] {
        let out = stepflex().args([sub, "/bin/ls"]).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{sub}: {err}");
        assert!(err.contains("not G-code"), "{sub}: {err}");
    }
    // 434 of 509 lines in error.
    let mut program = String::from("G21\nG90\nG1 X10 Y10 F600\n");
    for i in 0..509 {
        if i < 434 {
            program.push_str("@@@ garbage\n");
        } else {
            program.push_str("G1 X12 Y12\n");
        }
    }
    let out = with_stdin(&["run", "-", "--quiet", "--ideal"], program.as_bytes());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("not G-code"), "{err}");
}
