//! The read-only SFTP subsystem of `serve --allow-save DIR`: a key's own export directory
//! ([`super::exports`]) shown as `/`, so `sftp -P PORT host` and `scp -P PORT
//! host:default-chart.svg .` (OpenSSH's scp speaks SFTP) fetch what that key's sessions saved
//! and exported. Reading, listing and stat are served; every write, delete, rename, mkdir,
//! setstat and link is refused (permission denied), and so are `..`, subdirectories, dot files
//! and symbolic links (files are opened with O_NOFOLLOW and checked to be regular after the
//! open). The protocol is russh-sftp's server; this module is its handler and its stream.
//!
//! Everything a client controls is bounded: input not yet processed ([`INPUT_LIMIT`]: beyond
//! it the connection is dropped), one read ([`READ_MAX`]), open handles ([`HANDLES_MAX`]),
//! a listing ([`LIST_MAX`] names, [`LIST_CHUNK`] per reply). Replies go out through the
//! channel's window-aware writer, so a client that stops reading stops its own requests;
//! a subsystem without traffic for the server's idle timeout is dropped.

use super::exports::{self, Refused, Target};
use russh::server::{Handle, Msg};
use russh::{ChannelId, ChannelWriteHalf};
use russh_sftp::protocol::{
    Attrs, Data, File, FileAttributes, Handle as SftpHandle, Name, OpenFlags, Status, StatusCode,
    Version,
};
use russh_sftp::server::StatusReply;
use std::collections::HashMap;
use std::path::PathBuf;
use std::pin::Pin;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Weak};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::sync::Notify;
use tokio::sync::mpsc::{UnboundedReceiver, UnboundedSender, unbounded_channel};

/// Client bytes received but not yet processed, at most (requests are tens of bytes; OpenSSH
/// keeps at most 64 reads in flight).
pub const INPUT_LIMIT: usize = 1 << 20;
/// The longest request packet accepted (no writes are served, so requests are small).
pub const PACKET_MAX: u32 = 64 << 10;
/// Bytes returned by one read, at most (OpenSSH asks for 32 KiB).
pub const READ_MAX: u32 = 64 << 10;
/// Open file and directory handles per subsystem, at most.
pub const HANDLES_MAX: usize = 16;
/// Names listed in a directory, at most.
pub const LIST_MAX: usize = 4096;
/// Names per directory reply (OpenSSH accepts replies up to 256 KiB).
pub const LIST_CHUNK: usize = 128;

/// The handler side of a running subsystem: where [`russh::server::Handler::data`] puts the
/// client's bytes. Dropping it ends the input (EOF), so the subsystem finishes and closes
/// the channel.
pub struct Input {
    tx: UnboundedSender<Vec<u8>>,
    queued: Arc<AtomicUsize>,
    activity: Arc<Activity>,
}

impl Input {
    /// Queue the client's bytes; false when more than [`INPUT_LIMIT`] would be waiting (the
    /// caller drops the connection).
    pub fn feed(&self, data: &[u8]) -> bool {
        self.activity.touch();
        let queued = self.queued.fetch_add(data.len(), Ordering::AcqRel) + data.len();
        if queued > INPUT_LIMIT {
            return false;
        }
        let _ = self.tx.send(data.to_vec());
        true
    }
}

/// Start the subsystem on `channel`, serving `root` (which need not exist yet: an empty
/// directory is shown). `kill` drops the whole connection (idle for `idle`).
pub fn start(
    id: u64,
    root: PathBuf,
    writer: ChannelWriteHalf<Msg>,
    handle: Handle,
    channel: ChannelId,
    idle: Duration,
    kill: Arc<Notify>,
) -> Input {
    let (tx, rx) = unbounded_channel();
    let queued = Arc::new(AtomicUsize::new(0));
    let activity = Arc::new(Activity::new());
    let stream = Stream {
        rx,
        buf: Vec::new(),
        pos: 0,
        queued: queued.clone(),
        out: Box::pin(writer.make_writer()),
        activity: activity.clone(),
        close: Some((handle, channel)),
    };
    tokio::spawn(idle_watchdog(id, Arc::downgrade(&activity), idle, kill));
    let config = russh_sftp::server::Config {
        max_client_packet_len: PACKET_MAX,
    };
    let served = ReadOnly {
        root,
        handles: HashMap::new(),
        next: 0,
    };
    tokio::spawn(russh_sftp::server::run_with_config(stream, served, config));
    Input {
        tx,
        queued,
        activity,
    }
}

/// The time of the last traffic in either direction.
struct Activity {
    epoch: Instant,
    last_ms: AtomicU64,
}

impl Activity {
    fn new() -> Self {
        Self {
            epoch: Instant::now(),
            last_ms: AtomicU64::new(0),
        }
    }

    fn touch(&self) {
        let ms = self.epoch.elapsed().as_millis() as u64;
        self.last_ms.store(ms, Ordering::Relaxed);
    }

    fn last(&self) -> Instant {
        self.epoch + Duration::from_millis(self.last_ms.load(Ordering::Relaxed))
    }
}

/// Drop the connection after `idle` without traffic; ends with the subsystem.
async fn idle_watchdog(id: u64, activity: Weak<Activity>, idle: Duration, kill: Arc<Notify>) {
    loop {
        let Some(a) = activity.upgrade() else { return };
        let deadline = a.last() + idle;
        drop(a);
        if Instant::now() >= deadline {
            super::log::log(format_args!(
                "#{id} sftp closed after {} s without traffic",
                idle.as_secs()
            ));
            kill.notify_one();
            return;
        }
        tokio::time::sleep_until(deadline.into()).await;
    }
}

/// The subsystem's byte stream: the client's bytes from [`Input`], replies into the channel
/// (waiting for the client's window). Dropped when the subsystem ends: then the channel is
/// closed.
struct Stream {
    rx: UnboundedReceiver<Vec<u8>>,
    buf: Vec<u8>,
    pos: usize,
    queued: Arc<AtomicUsize>,
    out: Pin<Box<dyn AsyncWrite + Send>>,
    activity: Arc<Activity>,
    close: Option<(Handle, ChannelId)>,
}

impl AsyncRead for Stream {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        out: &mut ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        let s = &mut *self;
        if s.pos == s.buf.len() {
            match s.rx.poll_recv(cx) {
                Poll::Ready(Some(bytes)) => {
                    s.queued.fetch_sub(bytes.len(), Ordering::AcqRel);
                    s.buf = bytes;
                    s.pos = 0;
                }
                // The client's EOF or close: the subsystem ends.
                Poll::Ready(None) => return Poll::Ready(Ok(())),
                Poll::Pending => return Poll::Pending,
            }
        }
        let n = out.remaining().min(s.buf.len() - s.pos);
        out.put_slice(&s.buf[s.pos..s.pos + n]);
        s.pos += n;
        Poll::Ready(Ok(()))
    }
}

impl AsyncWrite for Stream {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<std::io::Result<usize>> {
        let r = self.out.as_mut().poll_write(cx, buf);
        if matches!(r, Poll::Ready(Ok(_))) {
            self.activity.touch();
        }
        r
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        self.out.as_mut().poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        self.out.as_mut().poll_shutdown(cx)
    }
}

impl Drop for Stream {
    fn drop(&mut self) {
        if let Some((handle, channel)) = self.close.take()
            && let Ok(rt) = tokio::runtime::Handle::try_current()
        {
            rt.spawn(async move {
                let _ = handle.exit_status_request(channel, 0).await;
                let _ = handle.eof(channel).await;
                let _ = handle.close(channel).await;
            });
        }
    }
}

/// An open handle.
enum Open {
    File(std::fs::File),
    /// A listing, handed out [`LIST_CHUNK`] names at a time.
    Dir(Vec<File>),
}

/// The handler: `root` read-only.
struct ReadOnly {
    root: PathBuf,
    handles: HashMap<String, Open>,
    next: u64,
}

fn denied(what: &str) -> StatusReply {
    StatusCode::PermissionDenied.with_message(format!("{what}: this server's files are read-only"))
}

fn refused(r: Refused) -> StatusReply {
    let code = match r {
        Refused::Nested => StatusCode::NoSuchFile,
        _ => StatusCode::PermissionDenied,
    };
    code.with_message(r.to_string())
}

fn io_reply(e: &std::io::Error) -> StatusReply {
    match e.kind() {
        std::io::ErrorKind::NotFound => StatusCode::NoSuchFile.with_message("no such file"),
        _ if e.raw_os_error() == Some(libc::ELOOP) => {
            StatusCode::PermissionDenied.with_message("symbolic links are not served")
        }
        std::io::ErrorKind::PermissionDenied => {
            StatusCode::PermissionDenied.with_message("permission denied")
        }
        _ => StatusCode::Failure.with_message("cannot read the file"),
    }
}

fn not_regular() -> StatusReply {
    StatusCode::PermissionDenied.with_message("only regular files are served")
}

/// Attributes of a directory that does not exist yet (nothing exported): empty, read-only.
fn empty_dir() -> FileAttributes {
    FileAttributes {
        size: Some(0),
        permissions: Some(0o040500),
        ..FileAttributes::default()
    }
}

impl ReadOnly {
    /// The served directory's metadata; None when it does not exist yet. Anything but a real
    /// directory (a symbolic link, a file) is refused.
    fn root_meta(&self) -> Result<Option<std::fs::Metadata>, StatusReply> {
        match std::fs::symlink_metadata(&self.root) {
            Ok(m) if m.is_dir() => Ok(Some(m)),
            Ok(_) => Err(not_regular()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(io_reply(&e)),
        }
    }

    /// The metadata of a served file (not following a symbolic link).
    fn file_meta(&self, name: &str) -> Result<std::fs::Metadata, StatusReply> {
        if self.root_meta()?.is_none() {
            return Err(StatusCode::NoSuchFile.with_message("no such file"));
        }
        let m = std::fs::symlink_metadata(self.root.join(name)).map_err(|e| io_reply(&e))?;
        if m.file_type().is_symlink() {
            Err(StatusCode::PermissionDenied.with_message("symbolic links are not served"))
        } else if m.is_file() {
            Ok(m)
        } else {
            Err(not_regular())
        }
    }

    fn attrs(&self, path: &str) -> Result<FileAttributes, StatusReply> {
        match exports::resolve(path).map_err(refused)? {
            Target::Root => Ok(self
                .root_meta()?
                .map(|m| FileAttributes::from(&m))
                .unwrap_or_else(empty_dir)),
            Target::File(name) => Ok(FileAttributes::from(&self.file_meta(&name)?)),
        }
    }

    /// The directory's regular files (no dot files, no links), sorted, at most [`LIST_MAX`].
    fn listing(&self) -> Result<Vec<File>, StatusReply> {
        if self.root_meta()?.is_none() {
            return Ok(Vec::new());
        }
        let mut files = Vec::new();
        for entry in std::fs::read_dir(&self.root).map_err(|e| io_reply(&e))? {
            let Ok(entry) = entry else { continue };
            let Some(name) = entry.file_name().to_str().map(str::to_string) else {
                continue;
            };
            if name.starts_with('.') {
                continue;
            }
            match entry.metadata() {
                Ok(m) if m.is_file() => files.push(File::new(name, FileAttributes::from(&m))),
                _ => continue,
            }
            if files.len() >= LIST_MAX {
                break;
            }
        }
        files.sort_by(|a, b| a.filename.cmp(&b.filename));
        Ok(files)
    }

    fn add(&mut self, id: u32, open: Open) -> Result<SftpHandle, StatusReply> {
        if self.handles.len() >= HANDLES_MAX {
            return Err(StatusCode::Failure
                .with_message(format!("at most {HANDLES_MAX} open files per session")));
        }
        self.next += 1;
        let handle = self.next.to_string();
        self.handles.insert(handle.clone(), open);
        Ok(SftpHandle { id, handle })
    }

    fn open_file(&self, name: &str) -> Result<std::fs::File, StatusReply> {
        use std::os::unix::fs::OpenOptionsExt;
        if self.root_meta()?.is_none() {
            return Err(StatusCode::NoSuchFile.with_message("no such file"));
        }
        // O_NOFOLLOW: a symbolic link is never opened (ELOOP); O_NONBLOCK: a FIFO does not
        // block the open; the type is checked on the open file.
        let f = std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_NOCTTY)
            .open(self.root.join(name))
            .map_err(|e| io_reply(&e))?;
        match f.metadata() {
            Ok(m) if m.is_file() => Ok(f),
            Ok(_) => Err(not_regular()),
            Err(e) => Err(io_reply(&e)),
        }
    }
}

fn ok(id: u32) -> Status {
    Status {
        id,
        status_code: StatusCode::Ok,
        error_message: "Ok".to_string(),
        language_tag: "en-US".to_string(),
    }
}

impl russh_sftp::server::Handler for ReadOnly {
    type Error = StatusReply;

    fn unimplemented(&self) -> Self::Error {
        StatusCode::OpUnsupported.with_message("not supported by this server")
    }

    async fn init(
        &mut self,
        _version: u32,
        _extensions: HashMap<String, String>,
    ) -> Result<Version, Self::Error> {
        Ok(Version::new())
    }

    async fn open(
        &mut self,
        id: u32,
        filename: String,
        pflags: OpenFlags,
        _attrs: FileAttributes,
    ) -> Result<SftpHandle, Self::Error> {
        let writing = OpenFlags::WRITE
            | OpenFlags::APPEND
            | OpenFlags::CREATE
            | OpenFlags::TRUNCATE
            | OpenFlags::EXCLUDE;
        if pflags.intersects(writing) {
            return Err(denied("writing"));
        }
        let Target::File(name) = exports::resolve(&filename).map_err(refused)? else {
            return Err(not_regular());
        };
        let f = self.open_file(&name)?;
        self.add(id, Open::File(f))
    }

    async fn close(&mut self, id: u32, handle: String) -> Result<Status, Self::Error> {
        match self.handles.remove(&handle) {
            Some(_) => Ok(ok(id)),
            None => Err(StatusCode::Failure.with_message("no such handle")),
        }
    }

    async fn read(
        &mut self,
        id: u32,
        handle: String,
        offset: u64,
        len: u32,
    ) -> Result<Data, Self::Error> {
        use std::os::unix::fs::FileExt;
        let Some(Open::File(f)) = self.handles.get(&handle) else {
            return Err(StatusCode::Failure.with_message("no such file handle"));
        };
        let mut data = vec![0; len.min(READ_MAX) as usize];
        let n = f.read_at(&mut data, offset).map_err(|e| io_reply(&e))?;
        if n == 0 && !data.is_empty() {
            return Err(StatusCode::Eof.into());
        }
        data.truncate(n);
        Ok(Data { id, data })
    }

    async fn write(
        &mut self,
        _id: u32,
        _handle: String,
        _offset: u64,
        _data: Vec<u8>,
    ) -> Result<Status, Self::Error> {
        Err(denied("writing"))
    }

    async fn lstat(&mut self, id: u32, path: String) -> Result<Attrs, Self::Error> {
        Ok(Attrs {
            id,
            attrs: self.attrs(&path)?,
        })
    }

    async fn stat(&mut self, id: u32, path: String) -> Result<Attrs, Self::Error> {
        Ok(Attrs {
            id,
            attrs: self.attrs(&path)?,
        })
    }

    async fn fstat(&mut self, id: u32, handle: String) -> Result<Attrs, Self::Error> {
        let attrs = match self.handles.get(&handle) {
            Some(Open::File(f)) => FileAttributes::from(&f.metadata().map_err(|e| io_reply(&e))?),
            Some(Open::Dir(_)) => self.attrs("/")?,
            None => return Err(StatusCode::Failure.with_message("no such handle")),
        };
        Ok(Attrs { id, attrs })
    }

    async fn setstat(
        &mut self,
        _id: u32,
        _path: String,
        _attrs: FileAttributes,
    ) -> Result<Status, Self::Error> {
        Err(denied("changing attributes"))
    }

    async fn fsetstat(
        &mut self,
        _id: u32,
        _handle: String,
        _attrs: FileAttributes,
    ) -> Result<Status, Self::Error> {
        Err(denied("changing attributes"))
    }

    async fn opendir(&mut self, id: u32, path: String) -> Result<SftpHandle, Self::Error> {
        match exports::resolve(&path).map_err(refused)? {
            Target::Root => {
                let mut files = self.listing()?;
                // Handed out from the end: reverse so the sorted order is kept.
                files.reverse();
                self.add(id, Open::Dir(files))
            }
            Target::File(name) => {
                self.file_meta(&name)?;
                Err(StatusCode::NoSuchFile.with_message("not a directory"))
            }
        }
    }

    async fn readdir(&mut self, id: u32, handle: String) -> Result<Name, Self::Error> {
        let Some(Open::Dir(left)) = self.handles.get_mut(&handle) else {
            return Err(StatusCode::Failure.with_message("no such directory handle"));
        };
        if left.is_empty() {
            return Err(StatusCode::Eof.into());
        }
        let keep = left.len().saturating_sub(LIST_CHUNK);
        let mut files = left.split_off(keep);
        files.reverse();
        Ok(Name { id, files })
    }

    async fn remove(&mut self, _id: u32, _filename: String) -> Result<Status, Self::Error> {
        Err(denied("deleting"))
    }

    async fn mkdir(
        &mut self,
        _id: u32,
        _path: String,
        _attrs: FileAttributes,
    ) -> Result<Status, Self::Error> {
        Err(denied("creating directories"))
    }

    async fn rmdir(&mut self, _id: u32, _path: String) -> Result<Status, Self::Error> {
        Err(denied("deleting"))
    }

    async fn realpath(&mut self, id: u32, path: String) -> Result<Name, Self::Error> {
        let shown = match exports::resolve(&path).map_err(refused)? {
            Target::Root => "/".to_string(),
            Target::File(name) => format!("/{name}"),
        };
        Ok(Name {
            id,
            files: vec![File::dummy(shown)],
        })
    }

    async fn rename(
        &mut self,
        _id: u32,
        _oldpath: String,
        _newpath: String,
    ) -> Result<Status, Self::Error> {
        Err(denied("renaming"))
    }

    async fn readlink(&mut self, _id: u32, _path: String) -> Result<Name, Self::Error> {
        Err(StatusCode::PermissionDenied.with_message("symbolic links are not served"))
    }

    async fn symlink(
        &mut self,
        _id: u32,
        _linkpath: String,
        _targetpath: String,
    ) -> Result<Status, Self::Error> {
        Err(denied("creating links"))
    }
}
