//! A session's output: the ratatui backend writes into a [`ChannelWriter`]; each flush queues
//! the bytes for the connection's sender task, which hands them to the SSH channel (waiting for
//! the client's window). The queue is bounded in bytes: a client that stops reading fills it,
//! the next flush fails and the session is dropped, so nobody else waits for it. Each flush
//! (a frame) is also counted ([`OutQueue::frames`]): the input side waits for the next frame
//! when it has given the explorer its share of events (see `session`).

use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use tokio::sync::mpsc::{UnboundedReceiver, UnboundedSender, unbounded_channel};
use tokio::sync::watch;

/// What the sender task does next.
#[derive(Debug, PartialEq, Eq)]
pub enum Out {
    /// Bytes for the channel.
    Data(Vec<u8>),
    /// Send the exit status, EOF and close the channel.
    Exit(u32),
}

/// The queue shared by a session's writers and its sender task.
#[derive(Debug)]
pub struct OutQueue {
    tx: UnboundedSender<Out>,
    queued: AtomicUsize,
    limit: usize,
    overflowed: AtomicBool,
    frames: watch::Sender<u64>,
    ended: AtomicBool,
}

impl OutQueue {
    /// A queue holding at most `limit` unsent bytes, and the receiving end for the sender task.
    pub fn new(limit: usize) -> (Arc<Self>, UnboundedReceiver<Out>) {
        let (tx, rx) = unbounded_channel();
        let q = Arc::new(Self {
            tx,
            queued: AtomicUsize::new(0),
            limit,
            overflowed: AtomicBool::new(false),
            frames: watch::Sender::new(0),
            ended: AtomicBool::new(false),
        });
        (q, rx)
    }

    /// The sender task has sent `n` bytes.
    pub fn sent(&self, n: usize) {
        self.queued.fetch_sub(n, Ordering::AcqRel);
    }

    /// True once a flush was refused because the client stopped reading.
    pub fn overflowed(&self) -> bool {
        self.overflowed.load(Ordering::Acquire)
    }

    /// Ask the sender task to end the channel with `code` after the queued bytes (the
    /// explorer has ended: [`OutQueue::ended`], and the frame count changes once more).
    pub fn exit(&self, code: u32) {
        self.ended.store(true, Ordering::Release);
        self.frames.send_modify(|f| *f += 1);
        let _ = self.tx.send(Out::Exit(code));
    }

    /// True once [`OutQueue::exit`] was called.
    pub fn ended(&self) -> bool {
        self.ended.load(Ordering::Acquire)
    }

    /// The number of flushes so far, changing with each (closed when the queue is dropped,
    /// that is when the session's explorer and sender task have ended).
    pub fn frames(&self) -> watch::Receiver<u64> {
        self.frames.subscribe()
    }

    fn push(&self, bytes: Vec<u8>) -> io::Result<()> {
        let n = bytes.len();
        self.frames.send_modify(|f| *f += 1);
        if self.overflowed() {
            return Err(full());
        }
        if self.queued.fetch_add(n, Ordering::AcqRel) + n > self.limit {
            self.queued.fetch_sub(n, Ordering::AcqRel);
            self.overflowed.store(true, Ordering::Release);
            return Err(full());
        }
        self.tx.send(Out::Data(bytes)).map_err(|_| {
            self.queued.fetch_sub(n, Ordering::AcqRel);
            io::Error::new(io::ErrorKind::BrokenPipe, "the SSH channel is closed")
        })
    }
}

fn full() -> io::Error {
    io::Error::new(
        io::ErrorKind::WouldBlock,
        "the client stopped reading (output queue full)",
    )
}

/// An `io::Write` into a session's [`OutQueue`]: buffers until `flush`.
#[derive(Debug)]
pub struct ChannelWriter {
    buf: Vec<u8>,
    queue: Arc<OutQueue>,
}

impl ChannelWriter {
    /// A writer into `queue`.
    pub fn new(queue: Arc<OutQueue>) -> Self {
        Self {
            buf: Vec::new(),
            queue,
        }
    }
}

impl Clone for ChannelWriter {
    /// Another writer into the same queue, with its own (empty) buffer.
    fn clone(&self) -> Self {
        Self::new(self.queue.clone())
    }
}

impl io::Write for ChannelWriter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.buf.extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if self.buf.is_empty() {
            return Ok(());
        }
        self.queue.push(std::mem::take(&mut self.buf))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn flushes_queue_bytes_and_a_full_queue_refuses() {
        let (q, mut rx) = OutQueue::new(10);
        let mut w = ChannelWriter::new(q.clone());
        w.write_all(b"hello").unwrap();
        assert!(rx.try_recv().is_err(), "nothing before flush");
        w.flush().unwrap();
        assert_eq!(rx.try_recv().unwrap(), Out::Data(b"hello".to_vec()));
        // 5 bytes still count as queued (not sent yet): 6 more exceed the limit of 10.
        w.write_all(b"world!").unwrap();
        let e = w.flush().unwrap_err();
        assert!(e.to_string().contains("stopped reading"), "{e}");
        assert!(q.overflowed());
        // Once overflowed, the session is being dropped: nothing more is queued.
        q.sent(5);
        w.write_all(b"x").unwrap();
        assert!(w.flush().is_err());
        assert!(rx.try_recv().is_err());
    }

    #[test]
    fn sent_bytes_free_the_queue() {
        let (q, mut rx) = OutQueue::new(10);
        let mut w = ChannelWriter::new(q.clone());
        let mut frames = q.frames();
        assert!(!frames.has_changed().unwrap());
        for _ in 0..5 {
            w.write_all(b"12345678").unwrap();
            w.flush().unwrap();
            let Out::Data(d) = rx.try_recv().unwrap() else {
                panic!("data")
            };
            q.sent(d.len());
        }
        assert!(frames.has_changed().unwrap());
        assert_eq!(*frames.borrow_and_update(), 5);
        q.exit(0);
        assert_eq!(rx.try_recv().unwrap(), Out::Exit(0));
        assert!(!q.overflowed());
    }
}
