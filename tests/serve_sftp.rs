//! `sleigh-roll serve --allow-save DIR`: exports reach their owner. Over loopback with the
//! system OpenSSH clients: a session exports (`e`), then `sftp host:FILE`, `sftp -b` and `scp`
//! with the same key fetch the files; another key sees only its own directory; writes, `..`,
//! absolute paths and symbolic links out are refused; an overwrite in a served session is
//! asked about and works.

#[path = "support/ssh.rs"]
mod ssh;

use ssh::{Client, Server, TempDir, keygen, wait_child, wait_until};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

const LONG: Duration = Duration::from_secs(60);

/// The default preset (its exports are `default-*`) on a cheap 60 x 30 chart.
const CHEAP: &[&str] = &["--set", "chart.grid=[60,30]"];

#[track_caller]
fn expect_text(c: &Client, needle: &str) -> String {
    c.wait_for(LONG, |t| t.contains(needle))
        .unwrap_or_else(|| panic!("{needle:?} not shown: {}", c.contents()))
}

/// Wait until `pred` holds for the screen (fails with the screen after `LONG`).
#[track_caller]
fn wait_text(c: &Client, what: &str, pred: impl Fn(&str) -> bool) -> String {
    c.wait_for(LONG, pred)
        .unwrap_or_else(|| panic!("{what}: not shown: {}", c.contents()))
}

/// The chart and the trajectory are drawn (export needs both).
fn ready(text: &str) -> bool {
    text.contains("Stability: epsilon vs delta") && text.contains("unstable")
}

/// The client options the tests use, for sftp and scp (`-P PORT`).
fn opts(server: &Server, key: &Path) -> Vec<String> {
    let mut v: Vec<String> = [
        "-F",
        "/dev/null",
        "-o",
        "StrictHostKeyChecking=no",
        "-o",
        "UserKnownHostsFile=/dev/null",
        "-o",
        "IdentitiesOnly=yes",
        "-o",
        "BatchMode=yes",
        "-o",
        "LogLevel=ERROR",
        "-i",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    v.push(key.display().to_string());
    v.push("-P".into());
    v.push(server.port.to_string());
    v
}

/// Run a program to completion in `cwd` with a deadline: (exit code, stdout, stderr).
fn run(program: &str, args: &[String], cwd: &Path, stdin: &str) -> (Option<i32>, String, String) {
    use std::io::Write;
    let mut child = Command::new(program)
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{program}: {e}"));
    let mut input = child.stdin.take().unwrap();
    let _ = input.write_all(stdin.as_bytes());
    drop(input);
    let pid = child.id() as i32;
    let killer = std::thread::spawn(move || {
        let t0 = Instant::now();
        while t0.elapsed() < LONG {
            std::thread::sleep(Duration::from_millis(100));
            // Still running: no zombie yet means kill(pid, 0) succeeds.
            if unsafe { libc::kill(pid, 0) } != 0 {
                return;
            }
        }
        unsafe { libc::kill(pid, libc::SIGKILL) };
    });
    let out = child.wait_with_output().unwrap();
    drop(killer);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `sftp -b -` with `batch` as the commands (stops at the first failing one, exit 1).
fn sftp(server: &Server, key: &Path, cwd: &Path, batch: &str) -> (Option<i32>, String, String) {
    let mut args = opts(server, key);
    args.extend(["-b".into(), "-".into(), "127.0.0.1".into()]);
    run("/usr/bin/sftp", &args, cwd, batch)
}

/// `sftp` with `key` gets the server's file `original` by its name into `cwd` (exit 0), byte
/// for byte.
#[track_caller]
fn assert_fetched(server: &Server, key: &Path, cwd: &Path, original: &Path) {
    let name = original.file_name().unwrap().to_str().unwrap();
    let (code, out, err) = sftp(server, key, cwd, &format!("get {name}\n"));
    assert_eq!(code, Some(0), "{out}{err}");
    assert_eq!(
        std::fs::read(cwd.join(name)).unwrap(),
        std::fs::read(original).unwrap()
    );
}

fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The export directory of a key: `SHA256-` and its fingerprint's base64, `/` and `+` as `_`
/// and `-` (computed here with ssh-keygen, independently of the server).
fn owner_dir(saves: &Path, key: &Path) -> PathBuf {
    let out = Command::new("ssh-keygen")
        .arg("-lf")
        .arg(key.with_extension("pub"))
        .output()
        .unwrap();
    let line = String::from_utf8(out.stdout).unwrap();
    let fp = line.split_whitespace().nth(1).unwrap();
    let b64 = fp.strip_prefix("SHA256:").unwrap();
    saves.join(format!(
        "SHA256-{}",
        b64.replace('/', "_").replace('+', "-")
    ))
}

struct Setup {
    dir: Arc<TempDir>,
    server: Server,
    saves: PathBuf,
    alice: PathBuf,
    bob: PathBuf,
}

fn setup() -> Setup {
    let dir = Arc::new(TempDir::new("serve-sftp"));
    let alice = keygen(&dir.0, "alice");
    let bob = keygen(&dir.0, "bob");
    let keys = [&alice, &bob]
        .iter()
        .map(|k| std::fs::read_to_string(k.with_extension("pub")).unwrap())
        .collect::<String>();
    std::fs::write(dir.0.join("authorized_keys"), keys).unwrap();
    let saves = dir.0.join("saves");
    std::fs::create_dir(&saves).unwrap();
    let s = saves.display().to_string();
    let server = Server::start_in(
        dir.clone(),
        alice.clone(),
        &[CHEAP, &["--allow-save", &s]].concat(),
    );
    Setup {
        dir,
        server,
        saves,
        alice,
        bob,
    }
}

/// An explorer session with `key`, its chart drawn.
fn explorer(server: &Server, key: &Path) -> Client {
    let c = Client::spawn(&server.ssh_args(key), 120, 40);
    assert!(c.wait_for(LONG, ready).is_some(), "{}", c.contents());
    c
}

/// Press `key` (`e`) until the screen shows `needle`. `e` needs the chart and trajectory
/// finished; before that it says "export: ..." and does nothing. Each press's answer is seen
/// before the next (a second `e` after a slow first one would ask about the files the first
/// wrote): Esc clears the refusal, and the next press waits for the message to be gone.
#[track_caller]
fn press_until(c: &mut Client, key: &[u8], needle: &str) -> String {
    let t0 = Instant::now();
    loop {
        c.send(key);
        let answer = c
            .wait_for(LONG, |t| t.contains(needle) || t.contains("| export: "))
            .unwrap_or_else(|| panic!("no answer to {key:?}: {}", c.contents()));
        if answer.contains(needle) {
            return answer;
        }
        assert!(
            t0.elapsed() < LONG,
            "{needle:?} not shown: {}",
            c.contents()
        );
        std::thread::sleep(Duration::from_millis(200));
        c.send(b"\x1b");
        assert!(
            c.wait_for(LONG, |t| !t.contains("| export: ")).is_some(),
            "{}",
            c.contents()
        );
    }
}

#[test]
fn an_export_is_fetched_with_sftp_and_scp_by_its_key_and_no_other() {
    let Setup {
        dir,
        server,
        saves,
        alice,
        bob,
    } = setup();
    let mut a = explorer(&server, &alice);
    let said = press_until(
        &mut a,
        b"e",
        "exported default-chart.csv, default-chart.svg",
    );
    // The message names the files, not the server's directories.
    assert!(!said.contains(&saves.display().to_string()), "{said}");
    let adir = owner_dir(&saves, &alice);
    let svg = adir.join("default-chart.svg");
    assert!(svg.is_file(), "{:?}", names(&saves));
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&adir).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o700, "the key's directory is private");
    }

    // sftp with the same key: `/` is that directory; get fetches the export byte for byte.
    let local = TempDir::new("sftp-local");
    let (code, out, err) = sftp(
        &server,
        &alice,
        &local.0,
        "pwd\nls -1\nget default-chart.svg\n",
    );
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(out.contains("Remote working directory: /"), "{out}");
    assert!(out.contains("default-chart.csv") && out.contains("default-chart.svg"));
    let fetched = std::fs::read(local.0.join("default-chart.svg")).unwrap();
    assert_eq!(fetched, std::fs::read(&svg).unwrap());
    assert!(String::from_utf8_lossy(&fetched).contains("<svg"));

    // `sftp -P PORT host:default-chart.svg` as a user types it (no batch: sftp fetches the
    // named file into the working directory and exits 0).
    let got = TempDir::new("sftp-get");
    let mut args = opts(&server, &alice);
    args.push("127.0.0.1:default-chart.svg".into());
    let (code, out, err) = run("/usr/bin/sftp", &args, &got.0, "");
    assert_eq!(code, Some(0), "{out}{err}");
    assert_eq!(names(&got.0), ["default-chart.svg"]);
    assert_eq!(
        std::fs::read(got.0.join("default-chart.svg")).unwrap(),
        std::fs::read(&svg).unwrap()
    );

    // scp (SFTP underneath): host:default-chart.csv.
    let mut args = opts(&server, &alice);
    args.extend(["127.0.0.1:default-chart.csv".into(), "copy.csv".into()]);
    let (code, out, err) = run("/usr/bin/scp", &args, &local.0, "");
    assert_eq!(code, Some(0), "{out}{err}");
    assert_eq!(
        std::fs::read(local.0.join("copy.csv")).unwrap(),
        std::fs::read(adir.join("default-chart.csv")).unwrap()
    );

    // Another key: its own (empty) directory; alice's files are not there.
    let (code, out, err) = sftp(&server, &bob, &local.0, "ls -1\n");
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(
        !out.contains("default-chart"),
        "bob sees alice's files: {out}"
    );
    let (code, _, err) = sftp(&server, &bob, &local.0, "get default-chart.svg bob.svg\n");
    assert_eq!(code, Some(1), "{err}");
    assert!(!local.0.join("bob.svg").exists());
    let mut args = opts(&server, &bob);
    args.push("127.0.0.1:default-chart.svg".into());
    let bobs = TempDir::new("sftp-get-bob");
    let (code, out, err) = run("/usr/bin/sftp", &args, &bobs.0, "");
    assert_ne!(code, Some(0), "bob fetched alice's file: {out}{err}");
    assert!(names(&bobs.0).is_empty(), "{:?}", names(&bobs.0));
    // Bob exports the same names: not asked about alice's files, written to his directory.
    let mut b = explorer(&server, &bob);
    let said = press_until(&mut b, b"e", "exported default-chart.csv");
    assert!(!said.contains("files exist"), "{said}");
    let bdir = owner_dir(&saves, &bob);
    assert!(bdir.join("default-chart.svg").is_file());
    assert_ne!(adir, bdir);
    assert_eq!(names(&saves).len(), 2, "{:?}", names(&saves));
    // A second export by alice (the cursor moved) is asked about, her own files only, and
    // `y` overwrites them.
    let old_svg = std::fs::read(&svg).unwrap();
    a.send(b"llll");
    press_until(&mut a, b"e", "files exist");
    expect_text(&a, "default-chart.svg");
    a.send(b"y");
    // (The result closes any overlay: wait for it before the next dialog.)
    wait_text(&a, "the export done, its dialog closed", |t| {
        t.contains("exported default-chart.csv") && !t.contains("Export: files exist")
    });
    assert!(
        wait_until(LONG, || std::fs::read(&svg).unwrap() != old_svg),
        "not overwritten: {}",
        a.contents()
    );

    // Saving: the name is asked, the file lands in the key's directory; saving the same name
    // again asks before overwriting, and confirming works.
    a.send(b"s");
    expect_text(&a, "Save scenario");
    a.send(b"\r");
    expect_text(&a, "saved default-copy.toml");
    let saved = adir.join("default-copy.toml");
    let first = std::fs::read_to_string(&saved).unwrap();
    a.send(b"llll");
    a.send(b"s");
    expect_text(&a, "Save scenario");
    a.send(b"\r");
    expect_text(&a, "default-copy.toml exists. Overwrite?");
    a.send(b"y");
    assert!(
        wait_until(LONG, || std::fs::read_to_string(&saved).unwrap() != first),
        "not overwritten: {}",
        a.contents()
    );
    let said = expect_text(&a, "saved default-copy.toml");
    assert!(!said.contains("give a plain file name"), "{said}");
    assert_fetched(&server, &alice, &local.0, &adir.join("default-copy.toml"));
    a.send(b"q");
    b.send(b"q");
    let _ = (a.wait_exit(LONG), b.wait_exit(LONG));
    drop(dir);
}

#[test]
fn sftp_refuses_writes_parent_and_absolute_paths_and_symlinks_out() {
    let Setup {
        dir,
        server,
        saves,
        alice,
        bob: _,
    } = setup();
    // Alice's directory with one export, a link out, a FIFO and a dot file; a secret outside.
    let adir = owner_dir(&saves, &alice);
    std::fs::create_dir(&adir).unwrap();
    std::fs::write(adir.join("mine.csv"), "a,b\n1,2\n").unwrap();
    let secret = dir.0.join("secret.txt");
    std::fs::write(&secret, "secret\n").unwrap();
    std::os::unix::fs::symlink(&secret, adir.join("out.txt")).unwrap();
    std::os::unix::fs::symlink("../../secret.txt", adir.join("rel.txt")).unwrap();
    let c = std::ffi::CString::new(adir.join("pipe").to_str().unwrap()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    std::fs::write(adir.join(".hidden"), "x").unwrap();
    let before = names(&adir);
    let local = TempDir::new("sftp-refused");
    std::fs::write(local.0.join("up.txt"), "upload\n").unwrap();

    // The listing shows only the regular file.
    let (code, out, err) = sftp(&server, &alice, &local.0, "ls -1a\n");
    assert_eq!(code, Some(0), "{out}{err}");
    for hidden in ["out.txt", "rel.txt", "pipe", ".hidden"] {
        assert!(!out.contains(hidden), "{hidden} listed: {out}");
    }
    assert!(out.contains("mine.csv"), "{out}");

    // Each of these fails (sftp -b exits 1 at the failing command) and fetches nothing.
    let secret_path = secret.display().to_string();
    let refused = [
        "get ../secret.txt".to_string(),
        "get ../../secret.txt".into(),
        format!("get {secret_path}"),
        "get /etc/passwd".into(),
        "get out.txt".into(),
        "get rel.txt".into(),
        "get pipe".into(),
        "get .hidden".into(),
        "cd ..".into(),
        "ls ..".into(),
        "put up.txt".into(),
        "put up.txt mine.csv".into(),
        "rm mine.csv".into(),
        "rename mine.csv other.csv".into(),
        "mkdir sub".into(),
        "chmod 777 mine.csv".into(),
        "ln -s mine.csv l.csv".into(),
    ];
    for cmd in &refused {
        let (code, out, err) = sftp(&server, &alice, &local.0, &format!("{cmd}\n"));
        assert_eq!(code, Some(1), "{cmd:?} was not refused: {out}{err}");
    }
    // Error messages for the clearest cases.
    let (_, _, err) = sftp(&server, &alice, &local.0, "put up.txt\n");
    assert!(err.contains("Permission denied"), "{err}");
    let (_, _, err) = sftp(&server, &alice, &local.0, "cd ..\n");
    assert!(err.contains("'..' is not allowed"), "{err}");
    assert_eq!(names(&local.0), ["up.txt"], "something was fetched");
    assert_eq!(names(&adir), before, "the directory changed");
    assert_eq!(std::fs::read_to_string(&secret).unwrap(), "secret\n");
    assert_eq!(
        std::fs::read_to_string(adir.join("mine.csv")).unwrap(),
        "a,b\n1,2\n"
    );
    // And the regular file is still served.
    let (code, out, err) = sftp(&server, &alice, &local.0, "get mine.csv\n");
    assert_eq!(code, Some(0), "{out}{err}");
    assert_eq!(
        std::fs::read_to_string(local.0.join("mine.csv")).unwrap(),
        "a,b\n1,2\n"
    );
}

#[test]
fn without_allow_save_s_and_e_say_so_leave_the_hint_bar_and_the_help_and_sftp_is_refused() {
    let dir = Arc::new(TempDir::new("serve-nosave"));
    let key = keygen(&dir.0, "client");
    std::fs::copy(key.with_extension("pub"), dir.0.join("authorized_keys")).unwrap();
    let server = Server::start_in(dir.clone(), key.clone(), CHEAP);
    let before = names(&dir.0);
    let mut c = Client::spawn(&server.ssh_args(&key), 120, 40);
    // The screen shows whole frames only (support/ssh.rs): the hint bar is read in the same
    // frame as the chart.
    let screen = c
        .wait_for(LONG, |t| ready(t) && t.contains("p presets"))
        .unwrap_or_else(|| panic!("{}", c.contents()));
    assert!(
        !screen.contains("s save") && !screen.contains("e export"),
        "{screen}"
    );
    c.send(b"s");
    let said = c
        .wait_for(LONG, |t| {
            t.contains("saving and export are disabled on this server")
        })
        .unwrap_or_else(|| panic!("{}", c.contents()));
    // No file-name dialog was opened (in the frame that answered `s`).
    assert!(!said.contains("default-copy.toml"), "{said}");
    // Esc clears the message (its answer seen before `e`, or the two bytes would be Alt-e).
    c.send(b"\x1b");
    assert!(
        c.wait_for(LONG, |t| t.contains("p presets")
            && !t.contains("disabled on this"))
            .is_some(),
        "{}",
        c.contents()
    );
    c.send(b"e");
    expect_text(&c, "saving and export are disabled on this server");
    // The help (`?`) says so too: s and e are listed as disabled, not by what they would do.
    c.send(b"\x1b");
    assert!(
        c.wait_for(LONG, |t| t.contains("p presets")
            && !t.contains("disabled on this"))
            .is_some(),
        "{}",
        c.contents()
    );
    c.send(b"?");
    let disabled = "disabled on this server (it was started without --allow-save)";
    let help = wait_text(&c, "the help", |t| {
        t.contains(" Keys") && t.matches(disabled).count() == 2
    });
    // (A help line is "...┃  KEY   TEXT ┃...": the key is the first word inside the border.)
    let keys: Vec<&str> = help
        .lines()
        .filter(|l| l.contains(disabled))
        .filter_map(|l| l.split('┃').nth(1)?.split_whitespace().next())
        .collect();
    assert_eq!(keys, ["s", "e"], "{help}");
    assert!(
        !help.contains("save the scenario") && !help.contains("export chart CSV"),
        "{help}"
    );
    c.send(b"\x1b");
    assert!(
        c.wait_for(LONG, |t| !t.contains(" Keys")).is_some(),
        "{}",
        c.contents()
    );
    let local = TempDir::new("sftp-nosave");
    let (code, out, err) = sftp(&server, &key, &local.0, "ls\n");
    assert_ne!(code, Some(0), "{out}{err}");
    assert!(err.contains("started without --allow-save"), "{out}{err}");
    c.send(b"q");
    assert_eq!(c.wait_exit(LONG).and_then(|s| s.code()), Some(0));
    assert_eq!(names(&dir.0), before, "a file appeared");
}

/// An SFTP packet: length, type, body.
fn packet(kind: u8, body: &[u8]) -> Vec<u8> {
    let mut p = ((body.len() + 1) as u32).to_be_bytes().to_vec();
    p.push(kind);
    p.extend_from_slice(body);
    p
}

fn string(s: &[u8]) -> Vec<u8> {
    let mut v = (s.len() as u32).to_be_bytes().to_vec();
    v.extend_from_slice(s);
    v
}

#[test]
fn a_client_that_floods_requests_without_reading_replies_is_dropped() {
    use std::io::Write;
    let Setup {
        dir: _dir,
        server,
        saves,
        alice,
        bob,
    } = setup();
    let adir = owner_dir(&saves, &alice);
    std::fs::create_dir(&adir).unwrap();
    std::fs::write(adir.join("big.csv"), vec![b'x'; 1 << 20]).unwrap();
    // Raw SFTP through `ssh -s`: init, open big.csv (handle "1": handles are numbered), then
    // 60,000 reads of 32 KiB (1.9 GB of replies asked, 1.6 MB of requests) while ssh's stdout
    // is never read, so the replies stop at the client's window and the requests pile up.
    let mut bytes = packet(1, &3u32.to_be_bytes());
    let mut open = 1u32.to_be_bytes().to_vec();
    open.extend(string(b"big.csv"));
    open.extend(1u32.to_be_bytes());
    open.extend(0u32.to_be_bytes());
    bytes.extend(packet(3, &open));
    for id in 2..60_002u32 {
        let mut read = id.to_be_bytes().to_vec();
        read.extend(string(b"1"));
        read.extend(0u64.to_be_bytes());
        read.extend(32768u32.to_be_bytes());
        bytes.extend(packet(5, &read));
    }
    let mut args = server.ssh_args(&alice);
    args.retain(|a| a != "-tt");
    args.insert(0, "-s".into());
    args.push("sftp".into());
    let mut child = Command::new("/usr/bin/ssh")
        .args(&args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let _stdout = child.stdout.take().unwrap();
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&bytes);
        // Keep stdin open: the connection must end by the server's decision, not an EOF.
        std::thread::sleep(LONG);
    });
    assert!(
        server.wait_log(
            "dropped: more than 1048576 bytes of sftp requests unanswered",
            LONG
        ),
        "{}",
        server.log_text()
    );
    assert!(
        wait_child(&mut child, LONG).is_some(),
        "ssh still connected"
    );
    drop(writer);
    // The server still serves: another key lists its (empty) directory.
    let local = TempDir::new("sftp-flood");
    let (code, out, err) = sftp(&server, &bob, &local.0, "ls\n");
    assert_eq!(code, Some(0), "{out}{err}");
}

#[test]
fn an_export_dir_option_in_authorized_keys_names_the_keys_directory() {
    // Two keys of one user share the directory their authorized_keys lines name; a third key
    // without the option keeps its fingerprint's.
    let dir = Arc::new(TempDir::new("serve-named"));
    let (k1, k2, other) = (
        keygen(&dir.0, "laptop"),
        keygen(&dir.0, "desktop"),
        keygen(&dir.0, "other"),
    );
    let line = |k: &Path, extra: &str| {
        let l = std::fs::read_to_string(k.with_extension("pub")).unwrap();
        format!("{} {extra}\n", l.trim_end())
    };
    let keys = line(&k1, "export-dir=alice") + &line(&k2, "export-dir=alice") + &line(&other, "");
    std::fs::write(dir.0.join("authorized_keys"), keys).unwrap();
    let saves = dir.0.join("saves");
    std::fs::create_dir(&saves).unwrap();
    let s = saves.display().to_string();
    let server = Server::start_in(
        dir.clone(),
        k1.clone(),
        &[CHEAP, &["--allow-save", &s]].concat(),
    );
    let mut a = explorer(&server, &k1);
    press_until(&mut a, b"e", "exported default-chart.csv");
    let named = saves.join("alice");
    assert!(
        named.join("default-chart.svg").is_file(),
        "{:?}",
        names(&saves)
    );
    assert_eq!(
        names(&saves),
        ["alice"],
        "no fingerprint directory for a named key"
    );
    // The other key of the same user fetches it; the third key does not see it.
    let local = TempDir::new("sftp-named");
    assert_fetched(&server, &k2, &local.0, &named.join("default-chart.svg"));
    let (code, out, err) = sftp(&server, &other, &local.0, "ls -1\n");
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(!out.contains("default-chart"), "{out}");
    a.send(b"q");
    let _ = a.wait_exit(LONG);
    // A bad name is refused at start, naming the line.
    std::fs::write(dir.0.join("authorized_keys"), line(&k1, "export-dir=../up")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args(["serve", "--listen", "127.0.0.1:0", "--host-key"])
        .arg(dir.0.join("host_key"))
        .arg("--authorized-keys")
        .arg(dir.0.join("authorized_keys"))
        .args(["--allow-save", &s])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("authorized_keys:1: export-dir=\"../up\": an export directory name is"),
        "{err}"
    );
}
