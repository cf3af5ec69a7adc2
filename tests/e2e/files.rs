//! Output files: atomic replacement, special files, the input protected, closed pipes.

use std::os::unix::fs::FileTypeExt;
use std::process::{Command, Stdio};

use motion_tests::{assert_error, assert_ok, bin, cli};

use crate::Scratch;

#[test]
fn a_failed_run_leaves_the_old_output_and_no_temporary() {
    let s = Scratch::new();
    s.file("out.csv", "precious\n");
    let before = s.listing();
    let run = cli!(s; "fit", "--degree", "9", "-o", "out.csv", "poses.txt");
    assert_error!(run, "--degree: degree 9 is out of range");
    assert_eq!(s.read("out.csv"), "precious\n");
    assert_eq!(s.listing(), before, "no temporary left behind");
    // an error found while writing (the rotation vanishes half-way) also leaves it alone
    let vanishing = s.file("opposed.txt", "0 0 0 1\n0 0 0 -1\n1 0 0 0\n2 0 0 0\n");
    let run = cli!(s; "bspline", "--degree", "1", "--no-align", "--resolution", "2", "-o", "out.csv", &vanishing);
    assert_error!(
        run,
        "-o out.csv: opposed.txt: the curve's rotation part vanishes at u = 0.5"
    );
    assert_eq!(s.read("out.csv"), "precious\n");
    assert_eq!(
        s.listing().len(),
        before.len() + 1,
        "only the new input file"
    );
}

#[test]
fn replacing_keeps_permissions_and_writes_whole_files() {
    use std::os::unix::fs::PermissionsExt;
    let s = Scratch::new();
    s.file("out.csv", "old\n");
    std::fs::set_permissions(s.join("out.csv"), std::fs::Permissions::from_mode(0o640)).unwrap();
    let run = cli!(s; "fit", "-o", "out.csv", "poses.txt");
    assert_ok!(run);
    assert_eq!(
        std::fs::metadata(s.join("out.csv"))
            .unwrap()
            .permissions()
            .mode()
            & 0o777,
        0o640
    );
    assert_eq!(s.read("out.csv"), cli!(s; "fit", "poses.txt").stdout);
    let fresh = cli!(s; "fit", "-o", "sub-new.csv", "poses.txt");
    assert_ok!(fresh);
    assert!(
        std::fs::metadata(s.join("sub-new.csv"))
            .unwrap()
            .permissions()
            .mode()
            & 0o644
            == 0o644
    );
}

#[test]
fn the_input_is_never_overwritten() {
    let s = Scratch::new();
    let before = s.read("poses.txt");
    let run = cli!(s; "fit", "-o", "poses.txt", "poses.txt");
    assert_error!(run, "-o poses.txt: that is the input file");
    let run = cli!(s; "fit", "-o", "./poses.txt", "poses.txt");
    assert_error!(run, "-o ./poses.txt: that is the input file");
    assert_eq!(s.read("poses.txt"), before);
}

#[test]
fn special_files_are_written_not_replaced() {
    let s = Scratch::new();
    let run = cli!(s; "fit", "-o", "/dev/null", "poses.txt");
    assert_ok!(run);
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    let run = cli!(s; "fit", "-o", ".", "poses.txt");
    assert_error!(run, "-o .: is a directory");
}

#[test]
fn a_named_pipe_is_written_directly() {
    let s = Scratch::new();
    let fifo = s.join("fifo");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    let reader = std::thread::spawn({
        let fifo = fifo.clone();
        move || std::fs::read_to_string(fifo).expect("read fifo")
    });
    let run = cli!(s; "fit", "-o", "fifo", "--resolution", "3", "poses.txt");
    assert_ok!(run);
    let text = reader.join().expect("reader");
    assert_eq!(text.lines().count(), 5);
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let s = Scratch::new();
    for format in ["csv", "json", "tum"] {
        let mut child = Command::new(bin("motion-cli"))
            .current_dir(s.path())
            .args([
                "fit",
                "--resolution",
                "2000000",
                "--format",
                format,
                "poses.txt",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start");
        // read a little, then close our end, like `| head -c 100`
        let mut stdout = child.stdout.take().unwrap();
        let mut buf = [0u8; 100];
        std::io::Read::read_exact(&mut stdout, &mut buf).expect("some output");
        drop(stdout);
        let out = child.wait_with_output().expect("finish");
        assert_eq!(
            out.status.code(),
            Some(0),
            "{format}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.stderr.is_empty(),
            "{format}: quiet, got {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
