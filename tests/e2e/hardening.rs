//! The bifurcation commands as hardened as the sweeps: nothing given is
//! silently dropped (each flag or key is used, or refused naming it), one
//! vocabulary of parameter names, messages that name what the user typed,
//! and kills, reruns and a full disk that lose nothing and leave nothing
//! that looks complete.

use std::path::Path;
use std::process::Command;

use crate::common::*;

/// The arguments of a continuation of both families at 1800 m, s0 = 0,
/// over `to_rpm` down to 60 rpm from the stick-slip cycle (a few seconds),
/// into `out`.
fn continuation_args(out: &str, to_rpm: &'static str) -> Vec<String> {
    at_1800m(
        "continue",
        &[
            "--set",
            "s0_m=0",
            "--param",
            "rpm",
            "--from",
            "60",
            "--to",
            to_rpm,
            "--start",
            "cycle",
            "--threads",
            "1",
            "--no-plot",
            "--out",
            out,
        ],
    )
    .into_iter()
    .map(String::from)
    .collect()
}

/// [`continuation_args`] to 80 rpm, run to success with `extra` flags.
fn short_continuation(d: &Path, out: &str, extra: &[&str]) {
    let mut a = continuation_args(out, "80");
    a.extend(extra.iter().map(|s| s.to_string()));
    ok(&args(&a), d);
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
}

/// Every table of a result folder equal to another's.
fn same_tables(a: &Path, b: &Path, tables: &[&str]) {
    for t in tables {
        assert!(
            read(&a.join(t)).equals_missing(&read(&b.join(t))),
            "{t} of {} differs from {}",
            a.display(),
            b.display()
        );
    }
}

/// Item 1 of the issue: each input a command cannot use is refused before
/// any work, naming the flag or key and why.
#[test]
fn flags_and_keys_a_command_cannot_use_are_refused_naming_them() {
    let d = tmp("unused-input");
    let well = sample_well();
    let w = well.to_str().unwrap();
    let along = [
        "continue", "--well", w, "--param", "depth_m", "--from", "1470", "--to", "1480", "--out",
        "c",
    ];
    for (flag, value) in [
        ("--rpm", "120"),
        ("--wob-klbf", "10"),
        ("--kc-n-per-m", "1e7"),
        ("--depth-m", "1500"),
    ] {
        let mut a = along.to_vec();
        a.extend([flag, value]);
        refused(&d, &a, &[flag, "--well", "the well gives its own"]);
    }
    refused(
        &d,
        &["envelope", "--well", w, "--kc-n-per-m", "1e7", "--out", "e"],
        &["--kc-n-per-m", "--well", "--at-depth-m"],
    );
    for z in ["1500", "5"] {
        refused(
            &d,
            &[
                "envelope",
                "--depth-m",
                "1800",
                "--wob-klbf",
                "10",
                "--at-depth-m",
                z,
                "--out",
                "e",
            ],
            &["--at-depth-m", "--well"],
        );
    }
    // Two-value ranges given three values.
    let spec = std::fs::read_to_string(&well)
        .unwrap()
        .replace("rpm = [20.0, 200.0]", "rpm = [20.0, 100.0, 200.0]")
        .replace(
            "\"wells/",
            &format!("\"{}/", well.parent().unwrap().join("wells").display()),
        );
    fails_with(&d, &spec, &["rpm", "expected two values [from, to], got 3"]);
    write_spec(
        &d,
        "rop.toml",
        "name = \"rop\"\n[rop_fit]\nfit = \"x.toml\"\nc1 = [0.0, 1e-5, 1.0]\n",
    );
    refused(
        &d,
        &["calibrate", "rop.toml", "--out", "r"],
        &["c1", "got 3"],
    );
    // --curves where there is no map to draw them on.
    write_spec(&d, "dep.toml", DEPTH_SPEC);
    sweep(&d, "dep.toml", "dep", &[]);
    short_continuation(&d, "cont", &[]);
    for (dir, what) in [("dep", "a depth sweep"), ("cont", "a continuation")] {
        refused(
            &d,
            &["plot", dir, "--curves", "cont"],
            &["--curves", what, "grid"],
        );
    }
    // --overlay of a grid without the continued parameter's column: refused
    // before the run (no folder made).
    let rpm_only = GRID_SPEC.replace(
        "[[grid.axis]]\nname = \"f_b_klbf\"\nstart = 4.0\nstop = 12.0\ncount = 3\n",
        "",
    );
    assert_ne!(rpm_only, GRID_SPEC);
    write_spec(&d, "g.toml", &rpm_only);
    sweep(&d, "g.toml", "g", &[]);
    refused(
        &d,
        &[
            "continue",
            "--depth-m",
            "1800",
            "--rpm",
            "120",
            "--kc-n-per-m",
            "1.09e7",
            "--set",
            "s0_m=0",
            "--param",
            "wob_klbf",
            "--from",
            "8",
            "--to",
            "12",
            "--overlay",
            "g",
            "--no-plot",
            "--out",
            "over",
        ],
        &["--overlay", "f_b_klbf"],
    );
    assert!(!d.join("over").exists(), "refused before the run");
}

/// `--params FILE` means along a well what `--set` of the same keys means:
/// applied over the well's own parameters (it was ignored).
#[test]
fn a_parameter_file_along_a_well_means_what_the_same_sets_mean() {
    let d = tmp("params-along-well");
    let well = sample_well();
    let w = well.to_str().unwrap();
    std::fs::write(d.join("p.toml"), "[bit_rock]\nmu_e = 0.7\n").unwrap();
    std::fs::write(d.join("bad.toml"), "[bit_rock]\nmu_e = -1.0\n").unwrap();
    let cont = |out: &str, extra: &[&str]| {
        let mut a = vec![
            "continue",
            "--well",
            w,
            "--param",
            "depth_m",
            "--from",
            "1470",
            "--to",
            "1490",
            "--no-plot",
            "--out",
            out,
        ];
        a.extend_from_slice(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let (f, s, n) = (
        cont("file", &["--params", "p.toml"]),
        cont("set", &["--set", "bit_rock.mu_e=0.7"]),
        cont("none", &[]),
    );
    ok(&args(&f), &d);
    ok(&args(&s), &d);
    ok(&args(&n), &d);
    same_tables(
        &d.join("file"),
        &d.join("set"),
        &["branches.parquet", "points.parquet"],
    );
    assert!(
        !read(&d.join("file/branches.parquet"))
            .equals_missing(&read(&d.join("none/branches.parquet"))),
        "the file changed nothing"
    );
    refused(
        &d,
        &args(&cont("bad", &["--params", "bad.toml"])),
        &["bad.toml", "mu_e"],
    );
    // The envelope at one depth of the well, and along it.
    let env = |out: &str, extra: &[&str]| {
        let mut a = vec![
            "envelope",
            "--well",
            w,
            "--at-depth-m",
            "1600",
            "--wob-klbf",
            "10",
            "--check-starts",
            "0",
            "--no-plot",
            "--out",
            out,
        ];
        a.extend_from_slice(extra);
        ok(&a, &d);
    };
    env("ef", &["--params", "p.toml"]);
    env("es", &["--set", "mu_e=0.7"]);
    same_tables(&d.join("ef"), &d.join("es"), &["envelope.parquet"]);
    let m = manifest(&d.join("ef"));
    assert_eq!(m["spec"]["params"]["bit_rock"]["mu_e"], 0.7, "{m}");
    refused(
        &d,
        &[
            "envelope",
            "--well",
            w,
            "--every-m",
            "400",
            "--params",
            "bad.toml",
            "--out",
            "eb",
        ],
        &["bad.toml", "mu_e"],
    );
}

/// One vocabulary: the flag names without their dashes name parameters
/// everywhere (`continue --param kc_n_per_m`, `--second`, `--set`).
#[test]
fn flag_names_name_parameters_everywhere() {
    let d = tmp("vocabulary");
    let base = [
        "continue",
        "--depth-m",
        "1800",
        "--rpm",
        "120",
        "--wob-klbf",
        "10",
        "--set",
        "s0_m=0",
        "--max-points",
        "4",
        "--threads",
        "1",
        "--no-plot",
    ];
    let mut a = base.to_vec();
    a.extend([
        "--param",
        "kc_n_per_m",
        "--from",
        "1.0e7",
        "--to",
        "1.2e7",
        "--out",
        "kc",
    ]);
    ok(&a, &d);
    assert_eq!(manifest(&d.join("kc"))["param"], "k_c_n_per_m");
    let mut a = base.to_vec();
    a.extend([
        "--param",
        "wob_klbf",
        "--from",
        "9",
        "--to",
        "11",
        "--second",
        "kc_n_per_m=1.0e7,1.1e7",
        "--out",
        "second",
    ]);
    ok(&a, &d);
    assert_eq!(manifest(&d.join("second"))["second_param"], "k_c_n_per_m");
    let j = ok(
        &[
            "simulate",
            "--no-plot",
            "--json",
            "--window",
            "fixed",
            "--duration-s",
            "1",
            "--transient-s",
            "0",
            "--set",
            "kc_n_per_m=2e7",
        ],
        &d,
    );
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).unwrap();
    assert_eq!(v["params"]["formation"]["k_c_n_per_m"], 2e7);
    let mut a = base.to_vec();
    a.extend(["--param", "kc", "--from", "1", "--to", "2", "--out", "x"]);
    refused(&d, &a, &["--param kc", "kc_n_per_m"]);
}

/// Item 3: negative numbers reach the flag's own check; numbers are
/// printed as typed; a cycle that is not there is an error naming the
/// start and the point.
#[test]
fn messages_name_the_flag_and_the_number_as_typed() {
    let d = tmp("messages");
    let grid = [
        "grid",
        "--rpm",
        "120",
        "--wob-klbf",
        "4",
        "--quiet",
        "--no-plot",
    ];
    for (flag, value) in [
        ("--refine", "-1"),
        ("--max-cases", "-1"),
        ("--threads", "-2"),
    ] {
        let mut a = grid.to_vec();
        a.extend([flag, value]);
        refused(&d, &a, &[flag, "-", "whole number"]);
    }
    let err = refused(
        &d,
        &["simulate", "--no-plot", "--max-duration-s", "1e-9"],
        &["--max-duration-s 1e-9"],
    );
    assert!(
        !err.contains("0.000000001") && !err.contains("max_duration_s"),
        "{err}"
    );
    // From rest at 200 rpm and 2 klbf the bit rotates smoothly: no cycle.
    let err = refused(
        &d,
        &[
            "continue",
            "--depth-m",
            "1800",
            "--rpm",
            "200",
            "--wob-klbf",
            "2",
            "--set",
            "s0_m=0",
            "--param",
            "rpm",
            "--from",
            "200",
            "--to",
            "150",
            "--start",
            "cycle",
            "--no-plot",
            "--out",
            "nocycle",
        ],
        &["--start cycle", "200"],
    );
    assert!(!err.contains("warning: second value"), "{err}");
}

/// Item 4: a continuation killed before and during its final write leaves
/// no folder that looks complete, and a rerun writes the uninterrupted
/// run's tables; the same for an envelope killed in its final write, with
/// --resume.
#[test]
fn continuations_and_envelopes_killed_anywhere_lose_nothing_and_fake_nothing() {
    let d = tmp("kill-bifurcation");
    short_continuation(&d, "whole", &[]);
    let tables = ["branches.parquet", "points.parquet"];
    for pause in ["computed", "written:branches.parquet"] {
        let out = format!("cut-{}", pause.replace(':', "-"));
        let owned = continuation_args(&out, "80");
        let a = args(&owned);
        std::fs::create_dir_all(d.join(&out)).unwrap();
        kill_at(&d, &a, pause, &d.join(&out));
        assert!(!d.join(&out).join("manifest.json").exists(), "{pause}");
        refused(&d, &["plot", &out], &["not a drillsweep result folder"]);
        // A temporary file as a kill inside an atomic write leaves one.
        std::fs::write(d.join(&out).join("points.parquet.tmp424242"), b"partial").unwrap();
        ok(&a, &d);
        same_tables(&d.join(&out), &d.join("whole"), &tables);
        assert!(!d.join(&out).join("points.parquet.tmp424242").exists());
    }
    // A --force run over a finished result, killed before its write, keeps
    // the finished result whole.
    let mut forced = continuation_args("cut-computed", "70");
    forced.push("--force".into());
    let a = args(&forced);
    kill_at(&d, &a, "computed", &d.join("cut-computed"));
    assert!(d.join("cut-computed/manifest.json").exists());
    same_tables(&d.join("cut-computed"), &d.join("whole"), &tables);

    // The envelope, killed after its table and before its manifest.
    let env = |out: &'static str| -> Vec<&'static str> {
        vec![
            "envelope",
            "--depth-m",
            "1800",
            "--wob-klbf",
            "6,10",
            "--kc-n-per-m",
            "1.09e7",
            "--check-starts",
            "0",
            "--threads",
            "1",
            "--no-plot",
            "--out",
            out,
        ]
    };
    ok(&env("ewhole"), &d);
    // A forced run that died before its first batch left only its plan:
    // the finished result is still protected.
    std::fs::create_dir_all(d.join("ewhole/.pairs")).unwrap();
    std::fs::write(d.join("ewhole/.pairs/plan.json"), b"{}").unwrap();
    refused(&d, &env("ewhole"), &["already holds results", "--force"]);
    std::fs::remove_dir_all(d.join("ewhole/.pairs")).unwrap();
    std::fs::create_dir_all(d.join("ecut")).unwrap();
    kill_at(
        &d,
        &env("ecut"),
        "written:envelope.parquet",
        &d.join("ecut"),
    );
    assert!(!d.join("ecut/manifest.json").exists());
    refused(&d, &env("ecut"), &["unfinished envelope", "--resume"]);
    let mut again = env("ecut");
    again.push("--resume");
    ok(&again, &d);
    same_tables(&d.join("ecut"), &d.join("ewhole"), &["envelope.parquet"]);
    assert!(!d.join("ecut/.pairs").exists());
}

/// A small file system of its own (tmpfs, `size` bytes) at `dir`, unmounted
/// when dropped; None where this process cannot mount one (not root, or no
/// tmpfs), which the test then says.
struct SmallDisk(std::path::PathBuf);

impl SmallDisk {
    fn mount(dir: &Path, size: &str) -> Option<Self> {
        std::fs::create_dir_all(dir).ok()?;
        let st = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .output()
            .ok()?;
        st.status.success().then(|| Self(dir.to_path_buf()))
    }

    /// Fills it up, but for `spare` bytes.
    fn fill(&self, spare: u64) {
        let path = self.0.join("filler");
        let mut f = std::fs::File::create(&path).unwrap();
        let block = vec![1u8; 4096];
        use std::io::Write;
        while f.write_all(&block).is_ok() {}
        drop(f);
        let len = std::fs::metadata(&path).unwrap().len();
        let f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
        f.set_len(len.saturating_sub(spare)).unwrap();
    }

    fn free(&self) {
        std::fs::remove_file(self.0.join("filler")).unwrap();
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Item 4: a full disk during `continue` and `envelope` fails naming the
/// file and the error, leaves no temporary file, and a rerun with space
/// writes the tables an unhindered run writes.
#[test]
fn a_full_disk_fails_naming_the_file_and_a_rerun_with_space_succeeds() {
    let d = tmp("full-disk");
    let Some(disk) = SmallDisk::mount(&d.join("disk"), "2m") else {
        eprintln!(
            "SKIPPED a_full_disk_fails_naming_the_file_and_a_rerun_with_space_succeeds: cannot mount a tmpfs here (needs root)"
        );
        return;
    };
    short_continuation(&d, "whole", &[]);
    let env = |out: &str| -> Vec<String> {
        at_1800m(
            "envelope",
            &[
                "--check-starts",
                "0",
                "--stick-slip-edge",
                "flat-cycles",
                "--no-plot",
                "--out",
                out,
            ],
        )
        .into_iter()
        .map(String::from)
        .collect()
    };
    ok(&args(&env("ewhole")), &d);
    disk.fill(2048);
    // The continuation: its tables do not fit.
    let cont = d.join("disk/cont");
    let c = cont.to_str().unwrap();
    let cowned = continuation_args(c, "80");
    let cargs = args(&cowned);
    // The file named, with the system's reason.
    let err = refused(&d, &cargs, &[c, ".parquet"]);
    assert!(err.to_lowercase().contains("no space left"), "{err}");
    assert!(
        walk(&cont).iter().all(|n| !n.contains(".tmp")),
        "temporary files left"
    );
    assert!(!cont.join("manifest.json").exists());
    // The envelope: its batch or its tables do not fit.
    let e = d.join("disk/env");
    let err = refused(&d, &args(&env(e.to_str().unwrap())), &[e.to_str().unwrap()]);
    assert!(err.to_lowercase().contains("no space left"), "{err}");
    assert!(
        walk(&e).iter().all(|n| !n.contains(".tmp")),
        "temporary files left"
    );
    // With space again, the reruns succeed and equal the unhindered runs.
    disk.free();
    ok(&cargs, &d);
    same_tables(
        &cont,
        &d.join("whole"),
        &["branches.parquet", "points.parquet"],
    );
    let mut again = env(e.to_str().unwrap());
    again.push("--resume".into());
    ok(&args(&again), &d);
    same_tables(&e, &d.join("ewhole"), &["envelope.parquet"]);
}

/// Owned arguments as the helpers take them.
fn args(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// Every file name under `dir`, recursively.
fn walk(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        }
        out.push(e.file_name().to_string_lossy().into_owned());
    }
    out
}
