//! Outputs that never destroy anything: same-file refusal, devices and FIFOs written
//! directly, symbolic links followed, temporary files removed on signals and after a kill.

use std::io::{Read, Write};
use std::path::Path;
use std::process::Command;

use motordiag_output::{check_distinct, AtomicFile, OutputError};

/// Names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("ls")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn write_through(target: &Path, bytes: &[u8]) -> Result<bool, OutputError> {
    let mut f = AtomicFile::create(target)?;
    f.file().write_all(bytes).expect("write");
    let direct = f.is_direct();
    f.commit()?;
    Ok(direct)
}

#[test]
fn output_that_is_an_input_is_refused_naming_both_paths_as_given() {
    let dir = tempfile::tempdir().expect("tempdir");
    let input = dir.path().join("run.mcap");
    std::fs::write(&input, b"data").expect("write");
    // Another spelling of the same file, and a symbolic link to it.
    let spelled = dir.path().join(".").join("run.mcap");
    let link = dir.path().join("link.mcap");
    std::os::unix::fs::symlink(&input, &link).expect("symlink");
    for out in [&input, &spelled, &link] {
        let err = check_distinct(&[&input], &[out]).expect_err("same file");
        assert!(matches!(err, OutputError::OutputIsInput { .. }), "{err:?}");
        let msg = err.to_string();
        assert!(msg.contains(&out.display().to_string()), "{msg}");
        assert!(msg.contains(&input.display().to_string()), "{msg}");
    }
    // A hard link is the same inode under another name.
    let hard = dir.path().join("hard.mcap");
    std::fs::hard_link(&input, &hard).expect("hard link");
    assert!(check_distinct(&[&hard], &[&input]).is_err());
    // New outputs, other files and stdout are fine; the input is untouched.
    let other = dir.path().join("other.csv");
    std::fs::write(&other, b"x").expect("write");
    let new = dir.path().join("new.csv");
    check_distinct(&[&input], &[&new, &other, Path::new("-")]).expect("distinct");
    check_distinct(&[Path::new("-")], &[Path::new("-")]).expect("stdin to stdout");
    assert_eq!(std::fs::read(&input).expect("read"), b"data");
}

#[test]
fn two_outputs_naming_one_file_are_refused_even_when_new() {
    let dir = tempfile::tempdir().expect("tempdir");
    let a = dir.path().join("out.csv");
    let b = dir.path().join("sub/../out.csv");
    std::fs::create_dir(dir.path().join("sub")).expect("mkdir");
    let err = check_distinct(&[], &[&a, &b]).expect_err("same new file");
    assert!(
        matches!(err, OutputError::SameOutputTwice { .. }),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("sub/../out.csv") && msg.contains(&a.display().to_string()),
        "{msg}"
    );
    std::fs::write(&a, b"x").expect("write");
    assert!(check_distinct(&[], &[&a, &b]).is_err(), "existing");
    check_distinct(&[], &[&a, &dir.path().join("out2.csv")]).expect("distinct");
}

#[test]
fn fifo_output_is_written_directly_and_stays_a_fifo() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().expect("tempdir");
    let fifo = dir.path().join("pipe");
    let ok = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(ok.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut got = Vec::new();
            std::fs::File::open(&fifo)
                .expect("open fifo")
                .read_to_end(&mut got)
                .expect("read fifo");
            got
        })
    };
    let payload: Vec<u8> = (0..200_000u32).map(|i| (i % 251) as u8).collect();
    let direct = write_through(&fifo, &payload).expect("write to fifo");
    assert!(direct);
    assert_eq!(reader.join().expect("reader"), payload);
    let kind = std::fs::symlink_metadata(&fifo).expect("stat").file_type();
    assert!(kind.is_fifo(), "the FIFO was replaced: {kind:?}");
    assert_eq!(names(dir.path()), ["pipe"], "no temporary file");
}

#[test]
fn character_device_output_is_written_directly_and_stays_a_device() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().expect("tempdir");
    let dev = dir.path().join("null");
    // Major 1, minor 3: a null device of our own (creating it needs root, as in CI).
    let made = Command::new("mknod")
        .arg(&dev)
        .args(["c", "1", "3"])
        .status()
        .expect("mknod");
    if !made.success() {
        crate::missing_environment("mknod failed (it needs root)");
        return;
    }
    let direct = write_through(&dev, b"time_ns,ia,ib,ic\n").expect("write to device");
    assert!(direct);
    let kind = std::fs::symlink_metadata(&dev).expect("stat").file_type();
    assert!(kind.is_char_device(), "the device was replaced: {kind:?}");
    assert_eq!(names(dir.path()), ["null"], "no temporary file");
}

#[test]
fn symlinked_output_replaces_the_links_target_and_keeps_the_link() {
    let dir = tempfile::tempdir().expect("tempdir");
    let data = dir.path().join("data");
    let links = dir.path().join("links");
    std::fs::create_dir(&data).expect("mkdir");
    std::fs::create_dir(&links).expect("mkdir");
    let real = data.join("run.csv");
    std::fs::write(&real, b"old").expect("write");
    let link = links.join("latest.csv");
    // A relative link, resolved from the link's folder.
    std::os::unix::fs::symlink("../data/run.csv", &link).expect("symlink");
    let mut f = AtomicFile::create(&link).expect("create");
    let temp_dir = f.temp_path().parent().expect("folder");
    assert_eq!(
        std::fs::canonicalize(temp_dir).expect("canonical"),
        std::fs::canonicalize(&data).expect("canonical"),
        "temp beside the target"
    );
    assert!(!f.is_direct());
    f.file().write_all(b"new").expect("write");
    f.commit().expect("commit");
    assert!(std::fs::symlink_metadata(&link)
        .expect("stat")
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read(&real).expect("read"), b"new");
    assert_eq!(names(&data), ["run.csv"]);
    assert_eq!(names(&links), ["latest.csv"]);
    // A dangling link creates its target.
    let dangling = links.join("next.csv");
    std::os::unix::fs::symlink("../data/next.csv", &dangling).expect("symlink");
    write_through(&dangling, b"first").expect("write");
    assert_eq!(
        std::fs::read(data.join("next.csv")).expect("read"),
        b"first"
    );
    assert!(std::fs::symlink_metadata(&dangling)
        .expect("stat")
        .file_type()
        .is_symlink());
}

#[test]
fn replaced_file_keeps_its_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out.csv");
    std::fs::write(&out, b"old").expect("write");
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o640)).expect("chmod");
    write_through(&out, b"new").expect("write");
    let mode = std::fs::metadata(&out).expect("stat").permissions().mode();
    assert_eq!(mode & 0o777, 0o640);
    assert_eq!(std::fs::read(&out).expect("read"), b"new");
}

#[test]
fn missing_output_folder_is_one_error_naming_the_folder() {
    let dir = tempfile::tempdir().expect("tempdir");
    let folder = dir.path().join("no/such");
    let err = AtomicFile::create(&folder.join("out.mcap")).expect_err("no folder");
    let msg = err.to_string();
    assert_eq!(
        msg,
        format!(
            "the folder {} does not exist; create it or write elsewhere",
            folder.display()
        )
    );
    assert!(std::error::Error::source(&err).is_none(), "reported once");
    // A file where the folder should be.
    let file = dir.path().join("file");
    std::fs::write(&file, b"").expect("write");
    let err = AtomicFile::create(&file.join("out.mcap")).expect_err("not a folder");
    assert!(err.to_string().contains("is not a folder"), "{err}");
    // The output is a folder.
    let err = AtomicFile::create(dir.path()).expect_err("a folder");
    assert!(matches!(err, OutputError::OutputIsFolder { .. }), "{err:?}");
}

#[test]
fn stale_temp_files_of_dead_processes_are_removed_and_live_ones_kept() {
    let dir = tempfile::tempdir().expect("tempdir");
    // pid_max is at most 2^22 on Linux: this process cannot exist. pid 1 always does.
    let dead = ".out.mcap.4194305.aB3xY9.tmp";
    let alive = ".out.mcap.1.aB3xY9.tmp";
    let other_target = ".other.mcap.4194305.aB3xY9.tmp";
    let not_ours = ".out.mcap.4194305.tmp";
    for n in [dead, alive, other_target, not_ours] {
        std::fs::write(dir.path().join(n), b"partial").expect("write");
    }
    write_through(&dir.path().join("out.mcap"), b"whole").expect("write");
    let left = names(dir.path());
    assert!(!left.contains(&dead.to_owned()), "{left:?}");
    for kept in [alive, other_target, not_ours, "out.mcap"] {
        assert!(left.contains(&kept.to_owned()), "{kept} removed: {left:?}");
    }
}

/// Set in the child process of [`sigint_and_sigterm_remove_the_temp_file_and_exit_128_plus_signal`].
const CHILD_ENV: &str = "MOTORDIAG_OUTPUT_SIGNAL_CHILD";

#[test]
fn sigint_and_sigterm_remove_the_temp_file_and_exit_128_plus_signal() {
    if let Ok(target) = std::env::var(CHILD_ENV) {
        // The child: a long write interrupted by the parent's signal.
        motordiag_output::install_cleanup_on_signal().expect("install");
        motordiag_output::install_cleanup_on_signal().expect("a second call is harmless");
        let mut f = AtomicFile::create(Path::new(&target)).expect("create");
        for _ in 0..600 {
            f.file().write_all(&[0u8; 4096]).expect("write");
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        panic!("no signal came");
    }
    let exe = std::env::current_exe().expect("exe");
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let dir = tempfile::tempdir().expect("tempdir");
        let target = dir.path().join("out.mcap");
        let mut child = Command::new(&exe)
            .args([
                "output::sigint_and_sigterm_remove_the_temp_file_and_exit_128_plus_signal",
                "--exact",
                "--nocapture",
                "--test-threads=1",
            ])
            .env(CHILD_ENV, &target)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("spawn");
        // The child's temporary file, once it exists.
        let mut temp = None;
        for _ in 0..300 {
            temp = std::fs::read_dir(dir.path())
                .expect("ls")
                .map(|e| e.expect("entry").path())
                .find(|p| p.to_string_lossy().ends_with(".tmp"));
            if temp.is_some() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        let Some(temp) = temp else {
            let _ = child.kill();
            panic!("the child made no temporary file in 15 s");
        };
        assert!(temp.exists(), "the temp file exists while writing");
        let killed = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .expect("kill");
        assert!(killed.success());
        let status = child.wait().expect("wait");
        assert_eq!(status.code(), Some(code), "SIG{signal}: {status:?}");
        assert!(!temp.exists(), "SIG{signal} left {}", temp.display());
        assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
    }
}

#[test]
fn write_atomic_replaces_whole_and_its_errors_name_the_path() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("model.json");
    std::fs::write(&out, b"old, longer than the new").expect("write");
    motordiag_output::write_atomic(&out, b"new").expect("write_atomic");
    assert_eq!(std::fs::read(&out).expect("read"), b"new");
    assert_eq!(names(dir.path()), ["model.json"], "no temporary file");
    // A missing folder: one error naming it, nothing made.
    let err = motordiag_output::write_atomic(&dir.path().join("no/model.json"), b"x")
        .expect_err("no folder");
    assert!(
        matches!(err, OutputError::OutputFolderMissing { .. }),
        "{err:?}"
    );
    assert_eq!(names(dir.path()), ["model.json"]);
    // A device that refuses every write (ENOSPC): written directly, the error names it
    // once, with the system's reason as its source.
    let full = Path::new("/dev/full");
    if !full.exists() {
        crate::missing_environment("no /dev/full");
        return;
    }
    let err = motordiag_output::write_atomic(full, b"x").expect_err("a full device");
    assert_eq!(err.to_string(), "writing /dev/full");
    let source = std::error::Error::source(&err).expect("the system's reason");
    assert!(source.to_string().contains("No space left"), "{source}");
}

#[test]
fn a_temp_folder_is_new_registered_and_removed_with_its_contents() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("work");
    let folder = motordiag_output::TempFolder::create(&path).expect("create");
    assert!(path.is_dir());
    let abs = std::path::absolute(&path).expect("absolute");
    assert!(motordiag_output::live_temp_folders().contains(&abs));
    std::fs::create_dir(path.join("sub")).expect("mkdir");
    std::fs::write(path.join("sub").join("log.mcap"), b"data").expect("write");
    // A second folder at the same path is refused: only our own folder is ever removed.
    let err = motordiag_output::TempFolder::create(&path).expect_err("exists");
    assert!(
        matches!(err, OutputError::TempFolderExists { .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("exists already"), "{err}");
    folder.remove().expect("remove");
    assert!(!path.exists());
    assert!(!motordiag_output::live_temp_folders().contains(&abs));
    // Dropped without remove(): removed too (an error path of the caller).
    let folder = motordiag_output::TempFolder::create(&path).expect("create again");
    std::fs::write(path.join("x"), b"x").expect("write");
    drop(folder);
    assert!(!path.exists());
    assert!(!motordiag_output::live_temp_folders().contains(&abs));
    // A path that is a file is refused and left alone.
    std::fs::write(&path, b"mine").expect("write");
    assert!(motordiag_output::TempFolder::create(&path).is_err());
    assert_eq!(std::fs::read(&path).expect("read"), b"mine");
}
