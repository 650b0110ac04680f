#!/usr/bin/env python3
"""Bytes the explorer writes per cursor move, over a pseudo-terminal (issue 8).

Runs the real binary under a pty of the given sizes (default 120x40 and 200x60), waits until the
first chart has settled (no output for a while), then presses an arrow key 50 times (right and
left alternately, so the cursor stays in the window), each time collecting the bytes written until
the output is quiet again. Prints the median and the max per move.

    cargo build --release
    python3 benches/bytes_per_move.py [--bin target/release/sleigh-roll] [--preset NAME]

Not a test: it measures, the numbers go into the README.
"""

import argparse
import fcntl
import os
import pty
import select
import statistics
import struct
import termios
import time


def read_until_quiet(fd, quiet, limit):
    """All bytes from fd until nothing arrives for `quiet` seconds (or `limit` seconds pass)."""
    out = b""
    start = time.monotonic()
    last = start
    while True:
        now = time.monotonic()
        if now - last >= quiet or now - start >= limit:
            return out
        r, _, _ = select.select([fd], [], [], min(quiet - (now - last), 0.05))
        if r:
            try:
                chunk = os.read(fd, 65536)
            except OSError:
                return out
            if not chunk:
                return out
            out += chunk
            last = time.monotonic()


def measure(binary, preset, cols, rows, moves, env_extra):
    pid, fd = pty.fork()
    if pid == 0:
        fcntl.ioctl(0, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
        env = dict(os.environ)
        env.update(env_extra)
        os.execve(binary, [binary, "--preset", preset], env)
    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    first = read_until_quiet(fd, quiet=3.0, limit=120.0)
    sizes = []
    for k in range(moves):
        key = b"\x1b[C" if k % 2 == 0 else b"\x1b[D"
        os.write(fd, key)
        sizes.append(len(read_until_quiet(fd, quiet=0.5, limit=10.0)))
    os.write(fd, b"q")
    read_until_quiet(fd, quiet=0.5, limit=5.0)
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:
        pass
    return len(first), sizes


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="target/release/sleigh-roll")
    ap.add_argument("--preset", default="default")
    ap.add_argument("--moves", type=int, default=50)
    ap.add_argument("--sizes", default="120x40,200x60")
    args = ap.parse_args()
    env = {"TERM": "xterm-256color", "COLORTERM": "truecolor", "LANG": "C.UTF-8"}
    for size in args.sizes.split(","):
        cols, rows = (int(v) for v in size.split("x"))
        first, sizes = measure(args.bin, args.preset, cols, rows, args.moves, env)
        print(
            f"{args.preset} {cols}x{rows}: first frames {first} B; per cursor move over "
            f"{len(sizes)} moves: median {statistics.median(sizes):.0f} B, max {max(sizes)} B, "
            f"min {min(sizes)} B"
        )


if __name__ == "__main__":
    main()
