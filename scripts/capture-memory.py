#!/usr/bin/env python3
"""Peak memory of `wncs capture` on a long stream (docs/protocol.md, "Capturing a run").

Replays SECONDS of the link at 115200 baud (8N1: 11520 bytes/s, 1280 frames/s, i.e. 640 periods of a drive
frame and the speed frame acknowledging it) through a pseudo-terminal into `wncs capture --out --events`, as
fast as the capture reads (a replay: an hour of frames takes seconds), and prints the capture's peak RSS
(GNU time's "Maximum resident set size") and what it wrote. Not a test: run it by hand, e.g.
    scripts/capture-memory.py build/cli/wncs 60 3600
"""
import os
import pty
import subprocess
import sys
import tempfile
import termios
import time
import tty


def crc8(b):
    c = 0
    for x in b:
        c ^= x
        for _ in range(8):
            c = ((c << 1) ^ 0x07) & 0xFF if c & 0x80 else (c << 1) & 0xFF
    return c


def frame(typ, seq, ack, value):
    v = value & 0xFFFF
    body = bytes([typ, seq & 0xFF, seq >> 8, ack & 0xFF, ack >> 8, v & 0xFF, v >> 8])
    return b"\xa5" + body + bytes([crc8(body)])


def block():
    """65536 periods (one wrap of the 16-bit seq): drive k, then speed k + 1 acknowledging it."""
    out = bytearray()
    for k in range(65536):
        out += frame(0x44, k, 0xFFFF, 40 + (k * 37) % 200)
        out += frame(0x59, (k + 1) & 0xFFFF, k, (k * 131) % 20000)
    return bytes(out)


def run(exe, seconds, work):
    periods = int(seconds * 11520 / 9 / 2)
    data = block()
    per_block = 65536
    master, slave = pty.openpty()
    tty.setraw(slave)
    name = os.ttyname(slave)
    run_csv, log_csv = os.path.join(work, f"run-{seconds}.csv"), os.path.join(work, f"log-{seconds}.csv")
    for f in (run_csv, log_csv):
        if os.path.exists(f):
            os.remove(f)
    cmd = ["/usr/bin/time", "-v", exe, "capture", "--port", name, "--out", run_csv, "--events", log_csv, "--quiet",
           "--format", "json"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)  # the capture has opened the port
    os.close(slave)
    t0 = time.time()
    os.write(master, frame(0x59, 0, 0xFFFF, 0))
    left = periods
    while left > 0:
        n = min(left, per_block)
        view = memoryview(data)[: n * 18]
        while len(view):
            w = os.write(master, view[:65536])
            view = view[w:]
        left -= n
    time.sleep(0.5)
    os.close(master)  # the port closes: the capture ends
    out, err = p.communicate(timeout=600)
    wall = time.time() - t0
    rss = next(int(l.split(":")[1]) for l in err.splitlines() if "Maximum resident set size" in l)
    cpu = sum(float(l.split(":")[1]) for l in err.splitlines() if l.strip().startswith(("User time", "System time")))
    print(f"{seconds:>6} s of link ({periods} periods, {18 * periods + 9} bytes): peak RSS {rss} kB, "
          f"{cpu:.1f} s CPU (user+sys), {wall:.1f} s wall; run.csv {os.path.getsize(run_csv)} bytes, "
          f"log.csv {os.path.getsize(log_csv)} bytes")
    if p.returncode != 0:
        print(err)
    return rss


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else "build/cli/wncs"
    lengths = [float(a) for a in sys.argv[2:]] or [60, 3600]
    with tempfile.TemporaryDirectory() as work:
        for s in lengths:
            run(exe, s, work)


if __name__ == "__main__":
    main()
