#!/usr/bin/python3
"""`run`, `video` and `mc` progress (io/progress.h): with stderr on a terminal (a pty from
python3's pty module) the redrawn bar with elapsed time and ETA appears; with stderr a pipe,
`run` and `video` print no progress at all and `mc` its plain "mc: N/M runs done" lines.

usage: test_progress_tty.py --shapetrack BIN --source SRC --work DIR
"""
import argparse
import os
import pty
import re
import shutil
import subprocess
import sys

# "[####......] 12/500 scans, 00:01 elapsed, ETA 00:03" (after a carriage return)
BAR = r"\r\[[#.]+\] (\d+)/(\d+) {unit}[^\r\n]*, \d\d:\d\d elapsed, ETA (\d\d:\d\d|--:--)"


def run_on_pty(cmd):
    """Runs cmd with stdin/stdout/stderr on a new pty; returns (exit code, all output)."""
    pid, fd = pty.fork()
    if pid == 0:
        try:
            os.execv(cmd[0], cmd)
        finally:
            os._exit(127)
    chunks = []
    while True:
        try:
            data = os.read(fd, 65536)
        except OSError:  # EIO: the child closed the pty
            break
        if not data:
            break
        chunks.append(data)
    _, status = os.waitpid(pid, 0)
    os.close(fd)
    return os.waitstatus_to_exitcode(status), b"".join(chunks).decode("utf-8", "replace")


def run_on_pipe(cmd):
    p = subprocess.run(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    return p.returncode, p.stderr.decode("utf-8", "replace")


def check_bar(name, text, unit):
    bars = re.findall(BAR.format(unit=unit), text)
    if not bars:
        sys.exit(f"FAIL {name}: no '[###...] N/M {unit}, ... elapsed, ETA ...' bar on the terminal:\n{text}")
    done, total, _ = bars[-1]
    if done != total:
        sys.exit(f"FAIL {name}: the last {unit} bar shows {done}/{total}, not the end:\n{text}")
    print(f"ok   {name}: {len(bars)} bar redraws, last {done}/{total} {unit}")


def check_no_progress(name, text):
    if "ETA" in text or "\r" in text:
        sys.exit(f"FAIL {name}: progress on a pipe (expected none):\n{text}")
    print(f"ok   {name}: no progress on a pipe")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shapetrack", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    scen = os.path.join(a.source, "scenarios", "crossing-cars.yaml")
    fast = ["--particles", "20"]

    for mode, runner in (("tty", run_on_pty), ("pipe", run_on_pipe)):
        out = os.path.join(a.work, mode)
        rc, text = runner([a.shapetrack, "run", scen, "--no-grids", *fast, "--out", out + "-run"])
        if rc != 0:
            sys.exit(f"FAIL run on a {mode}: exit {rc}:\n{text}")
        if mode == "tty":
            check_bar("run on a terminal", text, "scans")
        else:
            check_no_progress("run", text)
        if "run: crossing-cars seed 1" not in text:
            sys.exit(f"FAIL run on a {mode}: the final line is missing:\n{text}")

        rc, text = runner([a.shapetrack, "video", scen, "--fps", "5", "--size", "320x180", *fast,
                           "--out", out + ".mp4"])
        if rc != 0:
            sys.exit(f"FAIL video on a {mode}: exit {rc}:\n{text}")
        if mode == "tty":
            check_bar("video on a terminal (the run)", text, "scans")
            check_bar("video on a terminal (the frames)", text, "frames")
        else:
            check_no_progress("video", text)

        rc, text = runner([a.shapetrack, "mc", scen, "--runs", "2", "--jobs", "1", *fast, "--out", out + "-mc"])
        if rc != 0:
            sys.exit(f"FAIL mc on a {mode}: exit {rc}:\n{text}")
        if mode == "tty":
            check_bar("mc on a terminal", text, "runs")
        else:  # mc's plain lines, unchanged
            if not re.search(r"^mc: 2/2 runs done, 0 failed, elapsed \d\d:\d\d, ETA \d\d:\d\d$", text, re.M):
                sys.exit(f"FAIL mc on a pipe: no 'mc: 2/2 runs done' line:\n{text}")
            if "\r" in text:
                sys.exit(f"FAIL mc on a pipe: a redrawn bar:\n{text}")
            print("ok   mc on a pipe: plain lines")
    print("progress: all checks passed")


if __name__ == "__main__":
    main()
