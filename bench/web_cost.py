#!/usr/bin/env python3
"""What the web view costs the run it watches: lockstep `pma run`s (as fast as possible), alternately without the
web view and with `--http` and BROWSERS headless Chromium pages open on its monitor's page (each opened before the
run, going to the page as soon as the monitor serves it, selecting the run and drawing it live), REPS times each. The figure is the plant's mean lockstep step
(summary.json: plant_summary.loop.period_mean_us), its median over the repetitions, and the ratio with/without.
Domain 207, shared memory only, loopback HTTP; every process started here is stopped by its PID."""

import argparse
import json
import os
import resource
import re
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.service import Service


def start(args, log_path):
    return subprocess.Popen(args, stdout=open(log_path, "w"), stderr=subprocess.STDOUT, start_new_session=True)


def stop(p):
    if p.poll() is None:
        p.send_signal(signal.SIGTERM)
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=5)


def wait_for(what, predicate, timeout_s):
    deadline = time.monotonic() + timeout_s
    while not (value := predicate()):
        if time.monotonic() > deadline:
            sys.exit(f"web_cost: timed out waiting for {what}")
        time.sleep(0.1)
    return value


def browser(profile):
    o = webdriver.ChromeOptions()
    o.binary_location = "/usr/bin/chromium"
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-dev-shm-usage",
                 "--window-size=1280,900", f"--user-data-dir={profile}"):
        o.add_argument(flag)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)


def sse_client(url, stop_flag, counts, i):
    """What a page asks of the monitor, without drawing: the run's stream (once the run is there), read to its end."""
    while not stop_flag.is_set():
        try:
            with urllib.request.urlopen(url + "api/stream?run=bench&after=-1", timeout=10) as r:
                for line in r:
                    if line.startswith(b"event: run"):
                        counts[i] += 1
                    if stop_flag.is_set():
                        return
        except (urllib.error.URLError, OSError):
            time.sleep(0.05)  # 404 until the run starts


WAITING_PAGE = """<!DOCTYPE html><html><body>waiting for the monitor<script>
// Opened before the run starts: goes to the monitor's page as soon as it answers.
const url = "%s";
(function poll() { fetch(url, {mode: "no-cors"}).then(() => { location.href = url; }, () => setTimeout(poll, 50)); })();
</script></body></html>"""


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class MonitorCpu:
    """The CPU time of `pma run`'s monitor child (its pid from the participants line on stderr), read from
    /proc/PID/stat every 20 ms while it lives: the last reading is its total, within one reading period."""

    def __init__(self, proc):
        self.proc, self.pid, self.seconds, self.stderr = proc, None, 0.0, []
        self.reader = threading.Thread(target=self.read, daemon=True)
        self.poller = threading.Thread(target=self.poll, daemon=True)
        self.reader.start()
        self.poller.start()

    def read(self):
        for line in self.proc.stderr:
            self.stderr.append(line)
            m = re.search(r"monitor=(\d+)", line)
            if m:
                self.pid = int(m.group(1))

    def poll(self):
        tick = os.sysconf("SC_CLK_TCK")
        while self.proc.poll() is None:
            if self.pid:
                try:
                    with open(f"/proc/{self.pid}/stat") as f:
                        fields = f.read().rsplit(")", 1)[1].split()
                    self.seconds = (int(fields[11]) + int(fields[12])) / tick  # utime, stime
                except (FileNotFoundError, ProcessLookupError, IndexError):
                    pass
            time.sleep(0.02)

    def join(self):
        self.reader.join(timeout=10)
        self.poller.join(timeout=10)


def one_run(a, work, rep, browsers):
    """One `pma run` (with its monitor); with browsers > 0 the monitor serves --http and the clients watch it."""
    tag = f"{'web' if browsers else 'plain'}{rep}"
    sse = a.clients == "sse"
    out = os.path.join(work, tag)
    dds = ["--domain", str(a.domain), "--transport", "shm"]
    args = [a.pma, "run", a.scenario, *dds, "--run-id", "bench", "--set", f"t_final={a.t_final}", "--out", out,
            "--no-plots", "--timeout", "120"]
    drivers, threads, stop_flag, counts = [], [], threading.Event(), [0] * browsers
    try:
        if browsers:
            url = f"http://127.0.0.1:{free_port()}/"
            args += ["--http", url[len("http://"):-1]]
            for i in range(browsers if sse else 0):
                threads.append(threading.Thread(target=sse_client, args=(url, stop_flag, counts, i), daemon=True))
                threads[-1].start()
            waiting = os.path.join(work, "waiting.html")
            with open(waiting, "w") as f:
                f.write(WAITING_PAGE % url)
            for i in range(0 if sse else browsers):
                d = browser(tempfile.mkdtemp(prefix="pma-chromium-", dir=work))
                drivers.append(d)
                d.get("file://" + os.path.abspath(waiting))
        # CPU time of `pma run` and the children it reaps (plant, controller, monitor): unlike the wall time of a
        # step, it does not depend on what else the machine runs. The clients' own CPU is not in it.
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        with open(os.path.join(work, tag + "-run.txt"), "w+") as out_file:
            proc = subprocess.Popen(args, stdout=out_file, stderr=subprocess.PIPE, text=True)
            monitor_cpu = MonitorCpu(proc)
            proc.wait(timeout=180)
            monitor_cpu.join()
            out_file.seek(0)
            stdout = out_file.read()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        run = subprocess.CompletedProcess(args, proc.returncode, stdout, "".join(monitor_cpu.stderr))
        if run.returncode != 0:
            sys.exit(f"web_cost: pma run failed: {run.stdout}{run.stderr}")
        steps = int(round(a.t_final * 100))
        for d in drivers:  # every page drew the run (the page outlives the monitor: its last update stays)
            last = d.execute_script("const p = document.getElementById('plots'); return p ? p.dataset.lastStep : null;")
            if last is None or int(last) <= 0:
                sys.exit(f"web_cost: a page did not draw the run (last step {last})")
        if threads and not all(c > 0 for c in counts):
            sys.exit(f"web_cost: a stream got no run event: {counts}")
        with open(os.path.join(out, "bench", "summary.json")) as f:
            loop = json.load(f)["plant_summary"]["loop"]
        return (loop["period_mean_us"], loop["period_p50_us"], loop["period_p99_us"], cpu_s / steps * 1e6,
                monitor_cpu.seconds / steps * 1e6)
    finally:
        stop_flag.set()
        for d in drivers:
            d.quit()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pma", required=True)
    ap.add_argument("--scenario", default="scenarios/01_open_loop.yaml")
    ap.add_argument("--t-final", type=float, default=200.0)  # 20 000 steps at h = 0.01
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--browsers", type=int, default=3)
    ap.add_argument("--domain", type=int, default=207)
    ap.add_argument("--clients", choices=["browser", "sse"], default="browser",
                    help="browser: headless Chromium pages; sse: the pages' event streams read without drawing")
    ap.add_argument("--work", default="build-webbench")
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    rows = {"plain": [], "web": []}
    for rep in range(a.reps):
        for kind, n in (("plain", 0), ("web", a.browsers)):
            mean, p50, p99, cpu, mon = one_run(a, a.work, rep, n)
            rows[kind].append((mean, p50, p99, cpu, mon))
            print(f"rep {rep} {kind:5s}: step mean {mean:8.1f} us  p50 {p50:8.1f}  p99 {p99:8.1f}  "
                  f"CPU {cpu:7.1f} us/step, of it the monitor {mon:6.1f}", flush=True)
    med = {k: [statistics.median(x[i] for x in v) for i in range(5)] for k, v in rows.items()}
    clients = f"{a.browsers} {'browsers' if a.clients == 'browser' else 'event streams'}"
    print("\n| monitor | lockstep step mean [us] | p50 [us] | p99 [us] | CPU, run's processes [us/step] | "
          "CPU, monitor [us/step] |")
    print("|---|---|---|---|---|---|")
    for kind, label in (("plain", "no web view"), ("web", f"--http, {clients}")):
        m = med[kind]
        print(f"| {label} | {m[0]:.1f} | {m[1]:.1f} | {m[2]:.1f} | {m[3]:.1f} | {m[4]:.2f} |")
    added = med["web"][4] - med["plain"][4]
    print(f"\nthe monitor's added CPU: {added:.2f} us/step = {100 * added / med['plain'][0]:.2f} % of the step mean "
          f"without the web view")
    print(f"\nratios with / without (medians of {a.reps}): step mean {med['web'][0] / med['plain'][0]:.3f}, "
          f"p50 {med['web'][1] / med['plain'][1]:.3f}, CPU per step {med['web'][3] / med['plain'][3]:.3f}")


if __name__ == "__main__":
    main()
