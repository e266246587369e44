//! Writing only inside the output folder, and removing only what is lieplan's (issue 35,
//! docs/hardening.md section 9): links planted at a temporary name, at a final name and in
//! place of `figures/` (real symbolic links, `std::os::unix::fs::symlink`), a user's file
//! named like a temporary, a manifest edited by hand, a stale file the user changed, an older
//! manifest without digests, and SIGTERM and SIGINT in the middle of a run. From the hostile
//! pass (section 13 before): a byte-identical copy listed with a lieplan file's digest, a
//! commit whose rename fails part-way (a read-only folder, a mount point), and the folders a
//! signalled run or `bench` made.
//!
//! Every test here failed on the code before (d41e427^): the link was written through, the
//! user's file removed, or the temporary files left behind; the last five on 7fbf4b4: the
//! copies removed, the folder left part old and part new, the empty folders left.

use std::collections::BTreeMap;
use std::fs;
use std::os::unix::fs::symlink;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use lieplan::testing::output::OutputDir;

mod common;
use common::{lieplan, scratch, Scratch};

/// Every entry under `dir`, links not followed (relative path → what it is: a file's bytes,
/// a link's target, a folder).
fn snapshot(dir: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).expect("read the folder") {
            let p = e.expect("an entry").path();
            let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
            let kind = fs::symlink_metadata(&p).expect("an entry").file_type();
            let what = if kind.is_symlink() {
                format!("link to {}", fs::read_link(&p).unwrap().display())
            } else if kind.is_dir() {
                stack.push(p);
                "folder".to_string()
            } else {
                format!("{:?}", fs::read(&p).expect("read a file"))
            };
            out.insert(rel, what);
        }
    }
    out
}

/// The entries of `dir` and below whose name is lieplan's temporary shape.
fn temporaries(dir: &Path) -> Vec<String> {
    snapshot(dir)
        .into_keys()
        .filter(|rel| {
            let name = rel.rsplit('/').next().unwrap_or(rel);
            name.starts_with(".lieplan-") && name.ends_with(".tmp")
        })
        .collect()
}

/// A line of `length_mm` along x, 100 mm/s, without the robot.
fn config(dir: &Path, name: &str, length_mm: f64) -> PathBuf {
    let path = dir.join(name);
    fs::write(
        &path,
        format!(
            "[motion]\nperiod_s = 0.001\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 1000.0\n\
             [path]\nline = {{ from_mm = [0.0, 0.0, 0.0], to_mm = [{length_mm}, 0.0, 0.0] }}\n\
             [orientation]\nmethod = \"lie-algebra\"\ncompare = [\"geodesic\"]\n\
             start = {{ euler_xyz_deg = [170.0, 10.0, 0.0] }}\nend = {{ euler_xyz_deg = [150.0, 30.0, 40.0] }}\n"
        ),
    )
    .expect("write the config");
    path
}

/// `lieplan plan config --out out` (with the report), which must succeed.
fn plan(config: &Path, out: &Path) {
    let o = lieplan(&[
        "plan",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The temporary names the code before used: `.lieplan-<pid>-<name>.tmp`.
fn predictable_temp(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!(".lieplan-{}-{name}.tmp", std::process::id()))
}

/// A link planted at a temporary name is not written through: before, `File::create`
/// followed it, overwrote the file outside the folder and left `summary.json` a link to it.
#[test]
fn a_link_planted_at_a_temporary_name_is_not_written_through() {
    let dir = scratch("temp-link", Scratch::Empty);
    let out = dir.join("out");
    fs::create_dir_all(out.join("figures")).unwrap();
    let outside = dir.join("outside.txt");
    fs::write(&outside, "not lieplan's").unwrap();
    symlink(&outside, predictable_temp(&out, "summary.json")).unwrap();
    symlink(&outside, predictable_temp(&out.join("figures"), "path.svg")).unwrap();
    let mut o = OutputDir::new(&out).unwrap();
    o.write("summary.json", b"{}").unwrap();
    o.write("figures/path.svg", b"<svg/>").unwrap();
    o.commit().unwrap();
    assert_eq!(fs::read_to_string(&outside).unwrap(), "not lieplan's");
    for (name, bytes) in [("summary.json", "{}"), ("figures/path.svg", "<svg/>")] {
        let m = fs::symlink_metadata(out.join(name)).unwrap();
        assert!(m.file_type().is_file(), "{name} is a file, not a link");
        assert_eq!(fs::read_to_string(out.join(name)).unwrap(), bytes);
    }
    // the planted links are not lieplan's to remove either
    assert!(fs::symlink_metadata(predictable_temp(&out, "summary.json")).is_ok());
    fs::remove_dir_all(&dir).unwrap();
}

/// A link at a final name is refused, dangling or not, and its target left alone; so is a
/// link at the manifest. Before, a dangling link (`exists()` is false through it) was
/// replaced without a word, whoever's it was.
#[test]
fn a_link_at_a_final_name_is_refused() {
    let dir = scratch("final-link", Scratch::Empty);
    let out = dir.join("out");
    fs::create_dir_all(&out).unwrap();
    symlink(dir.join("nowhere.json"), out.join("summary.json")).unwrap();
    let mut o = OutputDir::new(&out).unwrap();
    o.write("summary.json", b"{}").unwrap();
    let text = o
        .commit()
        .expect_err("a link stands at summary.json")
        .to_string();
    assert!(
        text.contains("summary.json") && text.contains("symbolic link"),
        "{text}"
    );
    assert!(fs::symlink_metadata(out.join("summary.json"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(!dir.join("nowhere.json").exists());
    assert_eq!(snapshot(&out).len(), 1, "{:?}", snapshot(&out));
    // nor at the manifest: the folder is refused at once
    fs::remove_file(out.join("summary.json")).unwrap();
    let outside = dir.join("outside.txt");
    fs::write(&outside, "not lieplan's").unwrap();
    symlink(&outside, out.join(".lieplan-files")).unwrap();
    let opened = OutputDir::new(&out).map(|mut o| {
        o.write("summary.json", b"{}")
            .and_then(|()| o.commit().map(drop))
    });
    let text = match opened {
        Err(e) | Ok(Err(e)) => e.to_string(),
        Ok(Ok(())) => panic!("committed over a link at the manifest"),
    };
    assert!(
        text.contains(".lieplan-files") && text.contains("symbolic link"),
        "{text}"
    );
    assert_eq!(fs::read_to_string(&outside).unwrap(), "not lieplan's");
    assert!(fs::symlink_metadata(out.join(".lieplan-files"))
        .unwrap()
        .file_type()
        .is_symlink());
    fs::remove_dir_all(&dir).unwrap();
}

/// `figures/` replaced by a link to a folder of the user's after a first run: the next run
/// is refused (exit 1, the link named) and the user's figure of the same name is untouched.
/// Before, the run wrote its figures into the user's folder.
#[test]
fn a_link_in_place_of_figures_is_refused() {
    let dir = scratch("figures-link", Scratch::Empty);
    let out = dir.join("out");
    let cfg = config(&dir, "line.toml", 20.0);
    plan(&cfg, &out);
    let figures: Vec<String> = fs::read_dir(out.join("figures"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(figures.iter().any(|f| f == "path.svg"), "{figures:?}");
    let users = dir.join("users-figures");
    fs::create_dir_all(&users).unwrap();
    fs::write(users.join("path.svg"), "the user's own drawing").unwrap();
    fs::remove_dir_all(out.join("figures")).unwrap();
    symlink(&users, out.join("figures")).unwrap();
    let before = snapshot(&out);
    let o = lieplan(&[
        "plan",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("figures") && stderr.contains("symbolic link"),
        "{stderr}"
    );
    assert_eq!(
        fs::read_to_string(users.join("path.svg")).unwrap(),
        "the user's own drawing"
    );
    assert_eq!(
        fs::read_dir(&users).unwrap().count(),
        1,
        "nothing written there"
    );
    assert!(snapshot(&out) == before, "the folder is exactly as it was");
    // the same in the library, before anything is written
    let mut lib = OutputDir::new(&out).unwrap();
    let text = match lib.create("figures/path.svg") {
        Ok(_) => panic!("figures/ is a link, and a file was started in it"),
        Err(e) => e.to_string(),
    };
    assert!(text.contains("symbolic link"), "{text}");
    drop(lib);
    assert!(snapshot(&out) == before);
    fs::remove_dir_all(&dir).unwrap();
}

/// A user's files named like temporaries (`.lieplan-999999-mydata.tmp`, in the folder and in
/// `figures/`) survive a run: only the temporary files the manifest records are lieplan's.
/// Before, the sweep removed any `.lieplan-<pid>-*.tmp` of a process not running.
#[test]
fn a_users_file_named_like_a_temporary_stays() {
    let dir = scratch("look-alike", Scratch::Empty);
    let out = dir.join("out");
    let cfg = config(&dir, "line.toml", 20.0);
    plan(&cfg, &out);
    let mine = [
        out.join(".lieplan-999999-mydata.tmp"),
        out.join("figures/.lieplan-999999-mydata.tmp"),
        out.join(format!(".lieplan-{}-x.tmp", "ab".repeat(16))),
    ];
    for m in &mine {
        fs::write(m, "the user's data").unwrap();
    }
    plan(&cfg, &out);
    for m in &mine {
        assert_eq!(
            fs::read_to_string(m).unwrap(),
            "the user's data",
            "{}",
            m.display()
        );
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// A manifest edited by hand to list a user's file (as an older lieplan's name alone, or with
/// a digest that is not the file's) does not get it removed. Before, any listed name was.
#[test]
fn a_hand_edited_manifest_removes_no_users_file() {
    let dir = scratch("edited", Scratch::Empty);
    let out = dir.join("out");
    let cfg = config(&dir, "line.toml", 20.0);
    plan(&cfg, &out);
    fs::write(out.join("notes.txt"), "mine").unwrap();
    fs::write(out.join("data.csv"), "mine too").unwrap();
    let mut m = fs::read_to_string(out.join(".lieplan-files")).unwrap();
    m.push_str("notes.txt\n");
    m.push_str(&format!(
        "file\t8\txxh3-128:{}\tdata.csv\n",
        "00".repeat(16)
    ));
    fs::write(out.join(".lieplan-files"), m).unwrap();
    plan(&cfg, &out);
    assert_eq!(fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    assert_eq!(
        fs::read_to_string(out.join("data.csv")).unwrap(),
        "mine too"
    );
    let listed = common::manifest::files(&out);
    assert!(
        !listed.contains(&"data.csv".to_string()),
        "a digest that does not match is dropped: {listed:?}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// A stale file lieplan wrote and the user then changed — in size, or one byte in place — is
/// kept (and no longer listed); an unchanged one is removed. Before, both were removed.
#[test]
fn a_stale_file_the_user_changed_is_kept() {
    let dir = scratch("changed", Scratch::Empty);
    let out = dir.join("out");
    let mut o = OutputDir::new(&out).unwrap();
    for name in ["a.csv", "longer.csv", "flipped.csv", "figures/same.svg"] {
        o.write(name, b"x,y\n1,2\n").unwrap();
    }
    o.commit().unwrap();
    fs::write(out.join("longer.csv"), "x,y\n1,2\n3,4\n").unwrap();
    fs::write(out.join("flipped.csv"), "x,y\n1,3\n").unwrap(); // the same size
    let mut o = OutputDir::new(&out).unwrap();
    o.write("a.csv", b"x,y\n5,6\n").unwrap();
    o.commit().unwrap();
    assert_eq!(
        fs::read_to_string(out.join("longer.csv")).unwrap(),
        "x,y\n1,2\n3,4\n"
    );
    assert_eq!(
        fs::read_to_string(out.join("flipped.csv")).unwrap(),
        "x,y\n1,3\n"
    );
    assert!(
        !out.join("figures").exists(),
        "the unchanged stale file went"
    );
    assert_eq!(common::manifest::files(&out), ["a.csv"]);
    fs::remove_dir_all(&dir).unwrap();
}

/// An older lieplan's manifest (names alone, no digest): a listed file the run does not write
/// is kept, and stays listed; one it writes is replaced as before. Before, it was removed.
#[test]
fn an_older_manifests_file_is_kept() {
    let dir = scratch("older", Scratch::Empty);
    let out = dir.join("out");
    fs::create_dir_all(&out).unwrap();
    fs::write(out.join("old.csv"), "an older run's").unwrap();
    fs::write(out.join("a.csv"), "an older a").unwrap();
    fs::write(
        out.join(".lieplan-files"),
        "# files written by lieplan in this folder; lieplan replaces only these\nold.csv\na.csv\n",
    )
    .unwrap();
    let mut o = OutputDir::new(&out).unwrap();
    o.write("a.csv", b"new a").unwrap();
    o.commit().unwrap();
    assert_eq!(
        fs::read_to_string(out.join("old.csv")).unwrap(),
        "an older run's"
    );
    assert_eq!(fs::read_to_string(out.join("a.csv")).unwrap(), "new a");
    let lines = common::manifest::lines(&out).unwrap();
    assert!(lines.contains(&"old.csv".to_string()), "{lines:?}");
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("file\t5\txxh3-128:") && l.ends_with("\ta.csv")),
        "{lines:?}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// Whether a temporary file of lieplan's holding more than a megabyte stands in `dir` or
/// below (a folder not made yet, or one going, holds none).
fn writing(dir: &Path) -> bool {
    let Ok(entries) = fs::read_dir(dir) else {
        return false;
    };
    entries.filter_map(|e| e.ok()).any(|e| {
        let name = e.file_name().to_string_lossy().into_owned();
        match e.file_type() {
            Ok(t) if t.is_dir() => writing(&e.path()),
            Ok(t) if t.is_file() => {
                name.starts_with(".lieplan-")
                    && name.ends_with(".tmp")
                    && e.metadata().map(|m| m.len() > 1 << 20).unwrap_or(false)
            }
            _ => false,
        }
    })
}

/// Starts `command` (a long run of the lieplan binary), waits until a temporary file under
/// `watch` holds a megabyte, calls `meanwhile`, sends `signal` (`TERM`, `INT`, `HUP`) and
/// returns the exit code.
fn signalled(
    mut command: Command,
    watch: &Path,
    signal: &str,
    meanwhile: impl FnOnce(),
) -> Option<i32> {
    let mut child = command
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary starts");
    let started = Instant::now();
    let mut seen_temp = false;
    while started.elapsed() < Duration::from_secs(60) {
        seen_temp = writing(watch);
        if seen_temp || child.try_wait().expect("poll").is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(seen_temp, "the run was still writing");
    meanwhile();
    let sent = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    let status = child.wait().expect("reap");
    status.code()
}

/// Sends `signal` (`TERM`, `INT`) to a long plan as soon as its first temporary file holds a
/// megabyte, and returns its exit code.
fn interrupted_plan(dir: &Path, out: &Path, signal: &str) -> Option<i32> {
    interrupted_plan_then(dir, out, signal, || {})
}

/// `interrupted_plan`, calling `meanwhile` just before the signal.
fn interrupted_plan_then(
    dir: &Path,
    out: &Path,
    signal: &str,
    meanwhile: impl FnOnce(),
) -> Option<i32> {
    // 10 km at 100 mm/s: 10⁶ ticks, seconds of work
    let long = config(dir, "long.toml", 100_000.0);
    let mut command = Command::new(env!("CARGO_BIN_EXE_lieplan"));
    command.args([
        "plan",
        long.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    signalled(command, out, signal, meanwhile)
}

/// SIGTERM, then SIGINT, then SIGHUP (a closed terminal) in the middle of a run: the handler
/// removes every temporary file, puts the manifest back, and exits with 143, 130 and 129. The folder is exactly as before the
/// run. Before, the process died of the signal and left its temporaries (hundreds of MB on a
/// long run) until the next run.
#[test]
fn sigterm_and_sigint_remove_the_temporaries() {
    let dir = scratch("signals", Scratch::Empty);
    let out = dir.join("out");
    plan(&config(&dir, "short.toml", 20.0), &out);
    fs::write(out.join("notes.txt"), "the user's").unwrap();
    let before = snapshot(&out);
    for (signal, code) in [("TERM", 143), ("INT", 130), ("HUP", 129)] {
        let got = interrupted_plan(&dir, &out, signal);
        assert_eq!(got, Some(code), "SIG{signal}");
        assert!(
            temporaries(&out).is_empty(),
            "SIG{signal}: {:?}",
            temporaries(&out)
        );
        assert!(
            snapshot(&out) == before,
            "SIG{signal}: the folder is exactly as it was"
        );
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// A signal into a run whose `--out` did not exist: the folders the run made for it
/// (`fresh/out`, two levels) go once their temporaries and the manifest are gone. A folder
/// that existed before stays, empty as it was; so does a folder the run made in which the
/// user put a file meanwhile. Before, the handler left `fresh/out` behind, empty.
#[test]
fn a_signal_removes_the_empty_folders_the_run_made() {
    let dir = scratch("signal-folders", Scratch::Empty);
    let fresh = dir.join("fresh");
    let out = fresh.join("out");
    assert_eq!(interrupted_plan(&dir, &out, "TERM"), Some(143));
    assert!(!fresh.exists(), "{:?}", snapshot(&dir));
    // a folder of the user's, empty before the run: stays
    let empty = dir.join("empty");
    fs::create_dir(&empty).unwrap();
    assert_eq!(interrupted_plan(&dir, &empty, "INT"), Some(130));
    assert!(empty.is_dir());
    assert!(snapshot(&empty).is_empty(), "{:?}", snapshot(&empty));
    // made by the run, then the user's file put in it: stays, with the file alone
    let shared = dir.join("shared").join("out");
    let notes = shared.join("notes.txt");
    let code = interrupted_plan_then(&dir, &shared, "HUP", || {
        fs::write(&notes, "the user's").unwrap();
    });
    assert_eq!(code, Some(129));
    assert_eq!(
        snapshot(&shared).into_keys().collect::<Vec<_>>(),
        ["notes.txt"]
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// A signal into `lieplan bench --lines 2` (its lines write into scratch folders under the
/// temporary folder, `lieplan-bench-lines-<pid>/0` and `/1`): every scratch folder goes.
/// Before, both line folders and their parent were left, empty.
#[test]
fn a_signal_into_bench_removes_its_scratch_folders() {
    let tmp = scratch("bench-tmp", Scratch::Empty);
    let mut command = Command::new(env!("CARGO_BIN_EXE_lieplan"));
    command
        .args(["bench", "--lines", "2", "--ticks", "1000000"])
        .env("TMPDIR", &tmp);
    assert_eq!(signalled(command, &tmp, "TERM", || {}), Some(143));
    assert!(snapshot(&tmp).is_empty(), "{:?}", snapshot(&tmp));
    fs::remove_dir_all(&tmp).unwrap();
}

/// The size and digest fields of the manifest's `file` line of `name`.
fn listed_digest(out: &Path, name: &str) -> (String, String) {
    let lines = common::manifest::lines(out).unwrap();
    let line = lines
        .iter()
        .find(|l| l.starts_with("file\t") && l.ends_with(&format!("\t{name}")))
        .unwrap_or_else(|| panic!("{name} listed: {lines:?}"));
    let fields: Vec<&str> = line.split('\t').collect();
    (fields[1].to_string(), fields[2].to_string())
}

/// A manifest edited to list byte-identical copies of `summary.json` with its size and
/// digest (one as a `file` line alone, as before inodes were recorded; one with the device
/// and inode of lieplan's own `summary.json`) does not get the copies removed: a stale file
/// goes only if its device and inode are the ones recorded too. Before, both copies were
/// removed. The run's own files are recorded with their device and inode.
#[test]
fn a_copy_listed_with_a_lieplan_files_digest_is_kept() {
    use std::os::unix::fs::MetadataExt;
    let dir = scratch("copies", Scratch::Empty);
    let out = dir.join("out");
    let cfg = config(&dir, "line.toml", 20.0);
    plan(&cfg, &out);
    let (size, digest) = listed_digest(&out, "summary.json");
    let original = fs::metadata(out.join("summary.json")).unwrap();
    let bytes = fs::read(out.join("summary.json")).unwrap();
    fs::write(out.join("copy.json"), &bytes).unwrap();
    fs::write(out.join("copy-inode.json"), &bytes).unwrap();
    let mut m = fs::read_to_string(out.join(".lieplan-files")).unwrap();
    m.push_str(&format!("file\t{size}\t{digest}\tcopy.json\n"));
    m.push_str(&format!("file\t{size}\t{digest}\tcopy-inode.json\n"));
    m.push_str(&format!(
        "inode\t{}\t{}\tcopy-inode.json\n",
        original.dev(),
        original.ino()
    ));
    fs::write(out.join(".lieplan-files"), m).unwrap();
    plan(&cfg, &out);
    for copy in ["copy.json", "copy-inode.json"] {
        let kept = fs::read(out.join(copy)).ok();
        assert!(kept.as_ref() == Some(&bytes), "{copy} kept");
    }
    // each file of the run is recorded with its own device and inode
    let lines = common::manifest::lines(&out).unwrap();
    for name in ["summary.json", "figures/path.svg"] {
        let m = fs::metadata(out.join(name)).unwrap();
        let want = format!("inode\t{}\t{}\t{name}", m.dev(), m.ino());
        assert!(lines.contains(&want), "{want}: {lines:?}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// Takes from this thread (capabilities are per thread on Linux) the capabilities that let
/// root write where the folder's mode forbids it: a folder made read-only then refuses this
/// thread as it refuses any other user. Nothing to take when the tests run as a user.
fn lose_override_on_this_thread() {
    use rustix::thread::{capabilities, set_capabilities, CapabilitySet};
    let mut caps = capabilities(None).expect("read this thread's capabilities");
    let drop = CapabilitySet::DAC_OVERRIDE | CapabilitySet::DAC_READ_SEARCH | CapabilitySet::FOWNER;
    caps.effective.remove(drop);
    set_capabilities(None, caps).expect("drop capabilities");
}

/// A commit whose rename of the fourth file fails (`figures/` made read-only after its
/// temporary was written: a real EACCES from the kernel) puts back the three files already
/// renamed, replaced ones and a new one: every final file's bytes are as before, the new file
/// is gone, and the error is one line naming the file. The temporary file the read-only
/// folder keeps lieplan from removing stays recorded in the manifest, which is otherwise the
/// earlier one. Before, a.csv, b.csv and new.csv were the new run's and c.svg the old.
#[test]
fn a_rename_failing_part_way_through_a_commit_undoes_the_others() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("part-way", Scratch::Empty);
    let out = dir.join("out");
    let mut o = OutputDir::new(&out).unwrap();
    for (name, bytes) in [
        ("a.csv", "old a"),
        ("b.csv", "old b"),
        ("figures/c.svg", "old c"),
    ] {
        o.write(name, bytes.as_bytes()).unwrap();
    }
    o.commit().unwrap();
    let before = snapshot(&out);
    let earlier = common::manifest::lines(&out).unwrap();
    let figures = out.join("figures");
    let (thread_out, thread_figures) = (out.clone(), figures.clone());
    let text = std::thread::spawn(move || {
        lose_override_on_this_thread();
        let mut o = OutputDir::new(&thread_out).unwrap();
        for (name, bytes) in [
            ("a.csv", "new a"),
            ("b.csv", "new b"),
            ("new.csv", "new"),
            ("figures/c.svg", "new c"),
        ] {
            o.write(name, bytes.as_bytes()).unwrap();
        }
        fs::set_permissions(&thread_figures, fs::Permissions::from_mode(0o555)).unwrap();
        let text = o.commit().expect_err("figures/ is read-only").to_string();
        fs::set_permissions(&thread_figures, fs::Permissions::from_mode(0o755)).unwrap();
        text
    })
    .join()
    .unwrap();
    assert!(
        text.contains("figures/c.svg") && !text.contains('\n'),
        "{text}"
    );
    let after = snapshot(&out);
    let left: Vec<&String> = after.keys().filter(|k| !before.contains_key(*k)).collect();
    // every file as before; only the temporary of figures/ that could not be removed is new
    for (name, bytes) in &before {
        if name != ".lieplan-files" {
            assert!(after.get(name) == Some(bytes), "{name}: {after:?}");
        }
    }
    assert_eq!(left.len(), 1, "{left:?}");
    assert!(left[0].starts_with("figures/.lieplan-"), "{left:?}");
    let mut expected = earlier.clone();
    expected.push(format!("temp\t{}\t{}", std::process::id(), left[0]));
    assert_eq!(common::manifest::lines(&out).unwrap(), expected);
    fs::remove_dir_all(&dir).unwrap();
}

/// Whether this machine lets a test make a mount namespace of its own (`unshare --user
/// --map-root-user --mount`: no root needed where user namespaces are allowed).
fn mount_namespace() -> bool {
    Command::new("unshare")
        .args(["--user", "--map-root-user", "--mount", "true"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// `lieplan plan` into a folder of an earlier plan whose `report.html` is a mount point (a
/// file bind-mounted there, as a container mounts a single file into a folder, in a mount
/// namespace of the test's own): the pre-check passes (a regular file lieplan listed), every
/// file before `report.html` is renamed, and renaming over the mount point fails (EBUSY).
/// The run exits 1 with one line naming `report.html`, and the folder is byte for byte as
/// before, the manifest included. Before, the CSVs, `summary.json` and the figures were the
/// new run's and `report.html` the old.
#[test]
fn a_commit_refused_part_way_leaves_the_folder_wholly_old() {
    if !mount_namespace() {
        common::skip(
            "a_commit_refused_part_way_leaves_the_folder_wholly_old",
            "LIEPLAN_SKIP_MOUNT_NS",
            "cannot make a mount namespace here (unshare --user --map-root-user --mount)",
        );
        return;
    }
    let dir = scratch("mount-point", Scratch::Empty);
    let out = dir.join("out");
    plan(&config(&dir, "short.toml", 20.0), &out);
    let before = snapshot(&out);
    let other = config(&dir, "other.toml", 30.0);
    let mounted = dir.join("mounted.html");
    fs::write(&mounted, "bind-mounted over report.html").unwrap();
    let o = Command::new("unshare")
        .args(["--user", "--map-root-user", "--mount", "sh", "-c"])
        .arg(r#"mount --bind "$1" "$2" && exec "$3" plan "$4" --out "$5""#)
        .arg("sh")
        .arg(&mounted)
        .arg(out.join("report.html"))
        .arg(env!("CARGO_BIN_EXE_lieplan"))
        .arg(&other)
        .arg(&out)
        .output()
        .expect("unshare runs");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.trim_end().lines().count() == 1 && stderr.contains("report.html"),
        "{stderr}"
    );
    assert!(
        snapshot(&out) == before,
        "the folder is wholly the earlier run's"
    );
    assert_eq!(
        fs::read_to_string(&mounted).unwrap(),
        "bind-mounted over report.html"
    );
    // and the folder takes the same run once nothing is mounted there
    plan(&other, &out);
    assert!(snapshot(&out) != before);
    fs::remove_dir_all(&dir).unwrap();
}
