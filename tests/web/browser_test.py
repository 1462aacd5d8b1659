#!/usr/bin/env python3
"""The web view in a real browser: headless Chromium (Debian's, driven by Selenium through chromedriver) loads the
page of a `pma monitor --http` while a paced lockstep run goes, and checks that the runs table and the plots update,
that a disturbance injected with `pma disturb` shows at exactly its steps, that a finished run is opened after the
fact by a new monitor over the same output folder; with --part controls, the page's own controls against a run and a
100 000-step run; with --part campaign, the campaign view. Screenshots go
to WORK/screenshots/. Every wait is bounded; only the processes this script started are stopped, by PID."""

import argparse
import json
import os
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By

STARTED = []


def log(*args):
    print("browser_test:", *args, flush=True)


def start(args, log_path):
    out = open(log_path, "w")
    p = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
    STARTED.append(p)
    log("started", p.pid, " ".join(args))
    return p


def stop(p):
    if p.poll() is None:
        p.send_signal(signal.SIGTERM)
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=5)


def wait_for(what, predicate, timeout_s, period_s=0.1):
    """The predicate's first truthy value within timeout_s; fails the test naming `what` otherwise."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(period_s)


def web_url(log_path, timeout_s=20):
    def find():
        try:
            with open(log_path) as f:
                m = re.search(r"web: (http://127\.0\.0\.1:\d+/)", f.read())
                return m.group(1) if m else None
        except FileNotFoundError:
            return None
    return wait_for("the monitor's web address in " + log_path, find, timeout_s)


def browser(profile_dir):
    o = webdriver.ChromeOptions()
    o.binary_location = "/usr/bin/chromium"
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-dev-shm-usage",
                 "--window-size=1280,900", f"--user-data-dir={profile_dir}"):
        o.add_argument(flag)
    d = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)
    d.set_page_load_timeout(20)
    d.set_script_timeout(10)
    return d


def dataset(driver, element_id, key):
    return driver.execute_script(
        f"const e = document.getElementById('{element_id}'); return e ? e.dataset.{key} : null;")


def row_of(driver, run_id):
    return driver.execute_script(
        "const r = document.querySelector(`#runs tbody tr[data-run='" + run_id + "']`);"
        "return r ? {step: Number(r.dataset.step), status: r.dataset.status,"
        " cells: [...r.cells].map(c => c.textContent)} : null;")


def error_in(api, lo, hi):
    """The largest |xi - xi*| over the steps lo..hi of a run's series (GET /api/runs/ID)."""
    return max(max(abs(x[i] - r[i]) for x, r in zip(api["xi"], api["ref"]))
               for i, k in enumerate(api["k"]) if lo <= k <= hi)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pma", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--domain", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--readme-shot", help="also write the run's screenshot here (for the README)")
    ap.add_argument("--part", choices=["run", "controls", "campaign"], default="run")
    a = ap.parse_args()
    if a.part == "campaign":
        return campaign_part(a)
    if a.part == "controls":
        return controls_part(a)

    shutil.rmtree(a.work, ignore_errors=True)
    shots = os.path.join(a.work, "screenshots")
    os.makedirs(shots)
    out = os.path.join(a.work, "out")
    run_id = "web1"
    steps = 1000  # t_final 10 s at h = 0.01, paced at 100 steps/s
    dds = ["--domain", a.domain, "--transport", "shm"]

    monitor = start([a.pma, "monitor", *dds, "--out", out, "--no-status", "--no-plots", "--http", "127.0.0.1:0"],
                    os.path.join(a.work, "monitor.log"))
    url = web_url(os.path.join(a.work, "monitor.log"))
    log("page at", url)
    profile = tempfile.mkdtemp(prefix="pma-chromium-", dir=a.work)
    t0 = time.monotonic()
    d = browser(profile)
    try:
        d.get(url)
        wait_for("the page's stream", lambda: d.find_element(By.ID, "conn").text == "live", 20)
        log(f"browser up and page live in {time.monotonic() - t0:.1f} s")
        # The run starts once the page is open, so the page sees it from its first steps.
        run = start([a.pma, "run", a.scenario, *dds, "--no-monitor", "--pace", "100", "--set", "t_final=10",
                     "--run-id", run_id, "--out", os.path.join(a.work, "run_out"), "--timeout", "60"],
                    os.path.join(a.work, "run.log"))
        # The table: the run appears and its step grows while the page stays open.
        first = wait_for("run web1 in the table", lambda: row_of(d, run_id), 30)
        log("first row", first)
        assert first["cells"][1] == "lockstep", first
        grown = wait_for("the table's step to grow",
                         lambda: (r := row_of(d, run_id)) and r["step"] > first["step"] and r, 20)
        log("later row", grown)
        # The plots: points arrive, in step order, from several stream updates.
        p0 = int(wait_for("points in the plots",
                          lambda: int(dataset(d, "plots", "points") or 0) > 0 and dataset(d, "plots", "points"), 20))
        u0 = int(dataset(d, "plots", "updates"))
        t0 = time.monotonic()
        wait_for("more points", lambda: int(dataset(d, "plots", "points")) > p0, 20)
        time.sleep(1.0)
        u1 = int(dataset(d, "plots", "updates"))
        assert u1 > u0, (u0, u1)
        log(f"plot updates: {(u1 - u0) / (time.monotonic() - t0):.1f} a second")  # informative: not asserted
        charts = d.find_elements(By.CSS_SELECTOR, "#plots canvas")
        assert len(charts) == 4, f"expected 2 axes, the phase plane and the ISE: {len(charts)} charts"  # d = 2
        # A disturbance from the command line, about 2 s ahead of the run: shown at exactly its steps.
        now = int(dataset(d, "plots", "lastStep"))
        t_a, t_b = (now + 200) * 0.01, (now + 240) * 0.01
        assert now + 260 < steps, f"the run is too far already (step {now})"
        injected = subprocess.run([a.pma, "disturb", *dds, "--run", run_id, "--profile", "step",
                                   "--window", f"{t_a:.2f}:{t_b:.2f}", "--amplitude", "3", "--timeout-ms", "10000"],
                                  capture_output=True, text=True, timeout=30)
        log("pma disturb:", injected.stdout.strip(), injected.stderr.strip())
        assert injected.returncode == 0, injected
        m = re.search(r"steps (\d+)\.\.(\d+)\): accepted", injected.stdout)
        assert m, injected.stdout
        first_step, last_step = int(m.group(1)), int(m.group(2))
        marker = wait_for("the disturbance window in the page", lambda: d.execute_script(
            "const e = document.querySelector('#markers li.disturbance');"
            "return e && Number(e.dataset.last) >= " + str(last_step) + " && e.parentNode.querySelectorAll('li.disturbance').length === 1 "
            "? [Number(e.dataset.first), Number(e.dataset.last)] : null;"), 30)
        assert marker == [first_step, last_step], \
            f"page marks steps {marker}, pma disturb said {first_step}..{last_step}"
        d.save_screenshot(os.path.join(shots, "run_disturbed.png"))
        # A gains change from the command line (k_beta 0.1 -> 0.2), marked at the step it applies from.
        # 3 s ahead at 100 steps/s: pma gains joins the domain first, and the page's last step lags the plant's.
        now = int(dataset(d, "plots", "lastStep"))
        ahead = 300
        assert now + ahead + 50 < steps, f"the run is too far already (step {now})"
        gains = subprocess.run([a.pma, "gains", *dds, "--run", run_id, "--gains", "1", "20", "100", "0.2",
                                "--from-step", str(now + ahead), "--timeout-ms", "10000"],
                               capture_output=True, text=True, timeout=30)
        log("pma gains:", gains.stdout.strip(), gains.stderr.strip())
        m = re.search(r"accepted: applied from step (\d+)", gains.stdout)
        assert gains.returncode == 0 and m, gains
        applied = int(m.group(1))
        assert applied == now + ahead, (applied, now)
        marked = wait_for("the gains change in the page", lambda: d.execute_script(
            "return [...document.querySelectorAll('#markers li.gains')].map(e => Number(e.dataset.step));"), 20)
        assert marked == [applied], (marked, applied)
        done = wait_for("the run's end in the table",
                        lambda: (r := row_of(d, run_id)) and r["status"] != "recording" and r, 40)
        log("finished row", done)
        assert done["status"] == "ok", done
        assert done["cells"][4] == f"{steps}/{steps}", done
        assert done["cells"][7] == "0" and done["cells"][8] == "0", done  # late, missing: the plant's, lockstep
        wait_for("the run's last step in the plots", lambda: dataset(d, "plots", "lastStep") == str(steps), 20)
        d.save_screenshot(os.path.join(shots, "run_finished.png"))
        if a.readme_shot:
            shutil.copyfile(os.path.join(shots, "run_finished.png"), a.readme_shot)
        with open(os.path.join(out, run_id, "summary.json")) as f:
            summary = json.load(f)
        ise = summary["metrics"]["ise"]
        page_ise = float(done["cells"][5])  # 5 significant digits
        assert abs(page_ise - ise) <= 1e-4 * ise, (page_ise, ise)
        # The series' ISE at the last step is the snapshot's own accumulation over the rows: bit for bit the
        # recorder's.
        with urllib.request.urlopen(url + "api/runs/" + run_id, timeout=10) as r:
            api = json.load(r)
        assert api["k"][-1] == steps and api["ise"][-1] == ise, (api["k"][-1], api["ise"][-1], ise)
        # The plotted xi leaves the reference in the window: the disturbance is in the data, not only marked.
        before, during = error_in(api, first_step - 100, first_step - 1), error_in(api, first_step, last_step + 1)
        log(f"max |xi - xi*| before the window {before:.3g}, in it {during:.3g}")
        assert during > 2 * before, (before, during)
        stop(run)
        stop(monitor)

        # After the fact: a new monitor over the same folder serves the stored run, plots and marker included.
        again = start([a.pma, "monitor", *dds, "--out", out, "--no-status", "--no-plots", "--http", "127.0.0.1:0"],
                      os.path.join(a.work, "monitor2.log"))
        url2 = web_url(os.path.join(a.work, "monitor2.log"))
        d.get(url2 + "#run=" + run_id)
        stored = wait_for("the stored run in the table", lambda: row_of(d, run_id), 20)
        assert stored["status"] == "ok" and stored["cells"][4] == f"{steps}/{steps}", stored
        wait_for("the stored run's plots", lambda: dataset(d, "plots", "lastStep") == str(steps), 20)
        marker = d.execute_script("const e = document.querySelector('#markers li.disturbance');"
                                  "return e ? [Number(e.dataset.first), Number(e.dataset.last)] : null;")
        assert marker == [first_step, last_step], marker
        d.save_screenshot(os.path.join(shots, "run_stored.png"))
        stop(again)
    finally:
        d.quit()
        for p in STARTED:
            stop(p)
    log("passed")


def control_message(driver, what, before):
    """The page's answer to its control `what` once it replaced `before` (each click writes one line)."""
    return wait_for(f"the page's answer to {what}", lambda: (t := driver.find_element(By.ID, "ctlmsg").text)
                    and t != before and t.startswith(what + ":") and t, 20)


def click_control(driver, button, what):
    before = driver.find_element(By.ID, "ctlmsg").text
    driver.find_element(By.ID, button).click()
    return control_message(driver, what, before)


def type_into(driver, element_id, text):
    e = driver.find_element(By.ID, element_id)
    e.clear()
    e.send_keys(text)
    driver.execute_script(f"document.getElementById('{element_id}').dispatchEvent(new Event('change'));")


def controls_part(a):
    """`pma monitor --http --http-controls`: the page's own controls, clicked in Chromium during a paced lockstep
    run. Without the token, and with a wrong one, the page says refused and nothing reaches the run; with the token
    printed at start-up, a disturbance typed into the page is applied by the plant at the steps the page reports, a
    gains change is marked at the step the controller applied it from, and stop ends the run as stopped, short of
    its steps. Then a 100 000-step run, opened in the page once recorded: every chart stays within the page's point
    budget and the series reaches the last step with the ISE of summary.json."""
    shutil.rmtree(a.work, ignore_errors=True)
    shots = os.path.join(a.work, "screenshots")
    os.makedirs(shots)
    out = os.path.join(a.work, "out")
    run_id = "webctl"
    steps = 2000  # t_final 20 s at h = 0.01, paced at 100 steps/s: time for three controls
    dds = ["--domain", a.domain, "--transport", "shm"]
    monitor_log = os.path.join(a.work, "monitor.log")
    monitor = start([a.pma, "monitor", *dds, "--out", out, "--no-status", "--no-plots", "--http", "127.0.0.1:0",
                     "--http-controls"], monitor_log)
    url = web_url(monitor_log)
    with open(monitor_log) as f:
        m = re.search(r"controls enabled; token (\S+)\)", f.read())
    assert m, "no token printed at start-up"
    token = m.group(1)
    d = browser(tempfile.mkdtemp(prefix="pma-chromium-", dir=a.work))
    try:
        d.get(url)
        wait_for("the page's stream", lambda: d.find_element(By.ID, "conn").text == "live", 20)
        run = start([a.pma, "run", a.scenario, *dds, "--no-monitor", "--pace", "100", "--set", f"t_final={steps // 100}",
                     "--run-id", run_id, "--out", os.path.join(a.work, "run_out"), "--timeout", "90"],
                    os.path.join(a.work, "run.log"))
        wait_for("run webctl in the table", lambda: row_of(d, run_id), 30)
        wait_for("the page's controls", lambda: d.find_element(By.ID, "controls").is_displayed(), 20)
        wait_for("points in the plots", lambda: int(dataset(d, "plots", "points") or 0) > 0, 20)

        def window_ahead(seconds, length):
            now = max(int(dataset(d, "plots", "lastStep")), row_of(d, run_id)["step"])
            assert now + int((seconds + length) * 100) + 100 < steps, f"the run is too far already (step {now})"
            return (now / 100 + seconds, now / 100 + seconds + length)

        # Refused: no token (401), a wrong one (403); the run gets no disturbance.
        t_a, t_b = window_ahead(3.0, 0.4)
        type_into(d, "d-window", f"{t_a:.2f}:{t_b:.2f}")
        type_into(d, "d-amplitude", "3")
        type_into(d, "token", "")
        said = click_control(d, "d-send", "disturb")
        assert "refused (401)" in said, said
        type_into(d, "token", "0" * len(token) if token != "0" * len(token) else "1" * len(token))
        said = click_control(d, "d-send", "disturb")
        assert "refused (403)" in said, said
        # Accepted with the token: the plant's steps, in the page's answer and its marker.
        type_into(d, "token", token)
        t_a, t_b = window_ahead(4.0, 0.4)
        type_into(d, "d-window", f"{t_a:.2f}:{t_b:.2f}")
        said = click_control(d, "d-send", "disturb")
        log("page:", said)
        m = re.search(r"steps (\d+)\.\.(\d+)\) accepted", said)
        assert m, said
        first_step, last_step = int(m.group(1)), int(m.group(2))
        # The window typed into the page (2 decimals), in steps: strict, t_a < k h < t_b at h = 0.01 (docs/math.md).
        a_k, b_k = round(t_a * 100), round(t_b * 100)
        assert (first_step, last_step) == (a_k + 1, b_k - 1), (said, t_a, t_b)
        # The page marks the steps the plant reported disturbed so far: the whole window once the run passed it.
        marker = wait_for("the disturbance window in the page", lambda: (m := d.execute_script(
            "return [...document.querySelectorAll('#markers li.disturbance')]"
            ".map(x => [Number(x.dataset.first), Number(x.dataset.last)]);")) and m[-1][1] >= last_step and m, 30)
        assert marker == [[first_step, last_step]], (marker, first_step, last_step)
        # Gains k_beta 0.1 -> 0.2 from the page: marked at the step the controller applied them from.
        for element_id, value in (("g-kp", "1"), ("g-ki", "20"), ("g-ka", "100"), ("g-kb", "0.2")):
            type_into(d, element_id, value)
        said = click_control(d, "g-send", "gains")
        log("page:", said)
        m = re.search(r"accepted: applied from step (\d+)", said)
        assert m, said
        applied = int(m.group(1))
        marked = wait_for("the gains change in the page", lambda: d.execute_script(
            "return [...document.querySelectorAll('#markers li.gains')].map(e => Number(e.dataset.step));"), 20)
        assert marked == [applied], (marked, applied)
        # The disturbance is in the plant's data: xi leaves the reference in the window.
        wait_for("the window's steps in the plots", lambda: int(dataset(d, "plots", "lastStep")) > last_step + 20, 30)
        with urllib.request.urlopen(url + "api/runs/" + run_id, timeout=10) as r:
            api = json.load(r)
        before, during = error_in(api, first_step - 100, first_step - 1), error_in(api, first_step, last_step + 1)
        log(f"max |xi - xi*| before the window {before:.3g}, in it {during:.3g}")
        assert during > 2 * before, (before, during)
        d.save_screenshot(os.path.join(shots, "controls_used.png"))
        # Stop from the page: the run ends as stopped, short of its steps, and pma run says so.
        said = click_control(d, "s-send", "stop")
        log("page:", said)
        assert "the run ended (stopped)" in said, said
        try:
            row = wait_for("the stopped row", lambda: (r := row_of(d, run_id)) and r["status"] != "recording" and r, 20)
        except AssertionError:
            d.save_screenshot(os.path.join(shots, "controls_not_stopped.png"))
            log("row at the timeout:", row_of(d, run_id), "stream:", d.find_element(By.ID, "conn").text)
            raise
        assert row["status"] == "stopped" and row["step"] < steps, row
        run.wait(timeout=30)
        # A run that did not end ok is recorded beside the good ones: OUT/<run>.failed-<time>-<pid>/.
        kept = [e for e in os.listdir(out) if e.startswith(run_id + ".failed-")]
        assert len(kept) == 1, os.listdir(out)
        with open(os.path.join(out, kept[0], "summary.json")) as f:
            summary = json.load(f)
        assert summary["status"] == "stopped" and summary["plant_summary"]["steps"] == row["step"], (summary, row)
        # What the page's clicks did, as the monitor recorded it: one disturbance and one gains change acknowledged.
        assert (summary["monitor"]["disturbance_acks"], summary["monitor"]["gains_acks"]) == (1, 1), summary["monitor"]

        stop(monitor)
        # A 100 000-step run, recorded by its own monitor as fast as the loop goes, then opened in the page: every
        # chart stays within the page's point budget, and the series ends at the last step with summary.json's ISE.
        # (Watched live at such rates, a monitor sharing 2 loaded cores with Chromium falls behind the plant by
        # more than the stream's depth and loses samples: docs/web.md, "Cost".)
        big, big_steps = "webbig", 100000
        big_out = os.path.join(a.work, "big_out")
        made = subprocess.run([a.pma, "run", "scenarios/01_open_loop.yaml", *dds, "--set", "t_final=1000",
                               "--run-id", big, "--out", big_out, "--timeout", "240"],
                              capture_output=True, text=True, timeout=300)
        assert made.returncode == 0, made
        with open(os.path.join(big_out, big, "summary.json")) as f:
            summary = json.load(f)
        assert summary["monitor"]["rows"] == big_steps + 1, summary["monitor"]
        ise = summary["metrics"]["ise"]
        stored = start([a.pma, "monitor", *dds, "--out", big_out, "--no-status", "--no-plots", "--http",
                        "127.0.0.1:0"], os.path.join(a.work, "monitor_big.log"))
        d.get(web_url(os.path.join(a.work, "monitor_big.log")) + "#run=" + big)
        wait_for("the 100 000th step in the page", lambda: dataset(d, "plots", "lastStep") == str(big_steps), 30)
        points = d.execute_script("return [...document.querySelectorAll('#plots canvas')]"
                                  ".map(c => Number(c.dataset.points || 0));")
        log("points per chart for the 100 000-step run:", points)
        assert len(points) == 4 and all(0 < p <= 1500 for p in points), points
        api_url = web_url(os.path.join(a.work, "monitor_big.log")) + "api/runs/" + big
        with urllib.request.urlopen(api_url, timeout=10) as r:
            api = json.load(r)
        assert api["k"][-1] == big_steps and api["ise"][-1] == ise, (api["k"][-1], api["ise"][-1], ise)
        d.save_screenshot(os.path.join(shots, "run_100k.png"))
        stop(stored)
    finally:
        d.quit()
        for p in STARTED:
            stop(p)
    log("passed")


CAMPAIGN = """campaign: {{name: webc, workers: 1, worker_timeout: 1.0, request_timeout: 20, capacity: 2}}
defaults:
  scenario: {scenario}
  backend: inproc
  set: ["h=0.00001"]
  optimizer: {{max_evaluations: {budget}, max_time: 10}}
studies:
  - name: ms
    algorithm: multistart_bfo
    seed: 1
  - name: sbplx
    algorithm: LN_SBPLX
"""


def studies_of(driver):
    return driver.execute_script(
        "return [...document.querySelectorAll('#studies tbody tr')].map(r => ({id: r.dataset.study,"
        " evaluations: Number(r.dataset.evaluations), cells: [...r.cells].map(c => c.textContent)}));")


def campaign_part(a):
    """`pma optimize CAMPAIGN --http`: the page shows both studies' evaluations growing, their best-so-far curves and
    the pool's worker; once the campaign is over, `pma monitor --http` over the same folder shows it stored."""
    shutil.rmtree(a.work, ignore_errors=True)
    shots = os.path.join(a.work, "screenshots")
    os.makedirs(shots)
    out = os.path.join(a.work, "out")
    # Each study stops at 10 s (max_time) or when it converges: at h = 1e-5 (300 000 steps an episode, some 20
    # evaluations a second) the page reads it several times before.
    budget = 100000
    yaml_file = os.path.join(a.work, "webc.yaml")
    with open(yaml_file, "w") as f:
        f.write(CAMPAIGN.format(scenario=os.path.abspath(a.scenario), budget=budget))
    dds = ["--domain", a.domain, "--transport", "shm"]
    profile = tempfile.mkdtemp(prefix="pma-chromium-", dir=a.work)
    d = browser(profile)
    try:
        opt = start([a.pma, "optimize", yaml_file, *dds, "--out", out, "--no-plots", "--quiet", "--http", "127.0.0.1:0"],
                    os.path.join(a.work, "optimize.log"))
        url = web_url(os.path.join(a.work, "optimize.log"))
        d.get(url + "#campaigns")
        first = wait_for("both studies with evaluations", lambda: (s := studies_of(d)) and len(s) == 2 and
                         all(x["evaluations"] > 0 for x in s) and s, 30)
        log("studies", first)
        assert [x["cells"][1] for x in first] == ["multistart_bfo", "LN_SBPLX"], first
        wait_for("the evaluations to grow", lambda: (s := studies_of(d)) and len(s) == 2 and
                 sum(x["evaluations"] for x in s) > sum(x["evaluations"] for x in first), 30)
        workers = wait_for("the pool's worker", lambda: d.execute_script(
            "return [...document.querySelectorAll('#workers tbody tr')].map(r => [r.dataset.worker, r.dataset.state]);"), 10)
        log("workers", workers)
        assert len(workers) == 1 and workers[0][0].startswith("webc-"), workers
        assert dataset(d, "c-best", "series") == "2", dataset(d, "c-best", "series")
        d.save_screenshot(os.path.join(shots, "campaign_live.png"))
        assert opt.wait(timeout=120) == 0, "pma optimize failed"
        # After the fact: the stored campaign from the output folder.
        mon = start([a.pma, "monitor", *dds, "--out", out, "--no-status", "--no-plots", "--http", "127.0.0.1:0"],
                    os.path.join(a.work, "monitor.log"))
        d.get(web_url(os.path.join(a.work, "monitor.log")) + "#campaigns")
        done = wait_for("the stored campaign", lambda: (s := studies_of(d)) and len(s) == 2 and
                        all(x["cells"][5] == "done" for x in s) and s, 20)
        log("stored studies", done)
        db = sqlite3.connect(os.path.join(out, "webc_campaign", "campaign.sqlite"))
        for x in done:
            stored = db.execute("SELECT COUNT(*) FROM evaluations WHERE study = ?", (x["id"],)).fetchone()[0]
            assert 0 < x["evaluations"] == stored <= budget, (x, stored)
        db.close()
        d.save_screenshot(os.path.join(shots, "campaign_stored.png"))
        stop(mon)
    finally:
        d.quit()
        for p in STARTED:
            stop(p)
    log("passed")


if __name__ == "__main__":
    try:
        main()
    except AssertionError as ex:
        print("browser_test: FAILED:", ex, flush=True)
        sys.exit(1)
