#!/usr/bin/env python3
"""End-to-end test of the workbench form in headless Chromium (Debian's chromium + chromium-driver).

User stories, in order, on one `lugdem serve` of its own (in-memory database, free loopback port):
 1. pick a built-in lug (type-2); choosing quick-preliminary fills in its 8 N / 6 N, and back;
    an edited load stays when the preset changes, "preset value" puts it back under the preset;
 2. clear the pull: the error is at the pull field and Run is disabled;
 3. a duration the API refuses: its 422 is shown at the duration field, and no job is made;
 4. run the built-in lug: Run is disabled while the job runs, then the figures, all six plots and
    the downloads are shown;
 5. reload the page and reopen that job from the history: the same figures;
 6. draw a lug, save it and run it; then run that stored lug again at another load: the second
    run asks for no name and GET /api/lugs shows no new lug.
Screenshots go to tests/browser/screenshots/ (gitignored).

    python3 tests/browser/form_test.py target/debug/lugdem
"""
import json
import os
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import Select, WebDriverWait

SHOTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "screenshots")
PRESET = "quick-preliminary"  # one bed for every run: settled once, then cached
DURATION = "0.5"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def get_json(base, path):
    return json.load(urllib.request.urlopen(base + path))


class Form:
    def __init__(self, driver):
        self.d = driver

    def el(self, id_):
        return self.d.find_element(By.ID, id_)

    def value(self, id_):
        return self.el(id_).get_attribute("value")

    def type(self, id_, text):
        # as a user does (select all, delete, type), so that the page sees its input events
        e = self.el(id_)
        e.send_keys(Keys.CONTROL, "a")
        e.send_keys(Keys.DELETE)
        if text:
            e.send_keys(text)

    def preset(self, name):
        Select(self.el("preset")).select_by_value(name)

    def error_at(self, id_):
        return self.el(f"{id_}-error").text

    def source(self, value):
        self.d.find_element(By.CSS_SELECTOR, f"input[name=source][value={value}]").find_element(
            By.XPATH, "..").click()

    def wait(self, what, timeout=240):
        return WebDriverWait(self.d, timeout, poll_frequency=0.1).until(lambda d: what())

    def run_and_wait(self, shot=None):
        """Clicks Run, checks that Run is disabled while the job runs, and waits for the end."""
        self.el("submit").click()
        saw_running = self.wait(lambda: self.el("status").text.startswith(("queued", "running")) or None, 30)
        assert saw_running
        assert not self.el("submit").is_enabled(), "Run is disabled while the job runs"
        if shot:
            self.wait(lambda: self.el("status").text.startswith("running") or None, 120)
            self.d.save_screenshot(os.path.join(SHOTS, shot))
        self.wait(lambda: self.el("status").text in ("done", "failed", "cancelled", "refused"))
        status = self.el("status").text
        assert status == "done", (status, self.el("error").text)
        assert self.el("submit").is_enabled(), "Run is enabled again once the job has ended"

    def figures(self):
        rows = self.d.find_elements(By.CSS_SELECTOR, "#figures tbody tr")
        return {r.get_attribute("data-figure"): r.find_element(By.CSS_SELECTOR, "td.value").text for r in rows}


def check_results(form, base, job_id):
    """The figures of job `job_id`, every plot loaded, the downloads there and answering."""
    d = form.d
    assert form.el("result-body").get_attribute("data-job") == str(job_id)
    figures = form.figures()
    result = get_json(base, f"/api/jobs/{job_id}/result")
    assert figures["lug.thrust_n"] == f"{result['lug']['thrust_n']:.3f}", (figures, result["lug"])
    assert figures["slip"] == f"{result['slip']:.3f}", figures
    tabs = d.find_elements(By.CSS_SELECTOR, ".tabs button[data-plot]")
    assert [t.get_attribute("data-plot") for t in tabs] == [
        "lug_forces_world", "lug_forces_wheel", "lug_thrust", "slip", "sinkage", "forces"]
    for t in tabs:
        t.click()
        form.wait(lambda: d.execute_script(
            "const i = document.getElementById('plot'); return i.complete && i.naturalWidth > 0 "
            "&& i.src.endsWith(arguments[0]);", f"/plots/{t.get_attribute('data-plot')}.svg"), 30)
    links = [a.get_attribute("href") for a in d.find_elements(By.CSS_SELECTOR, "#downloads a")]
    assert any(h.endswith(f"/api/jobs/{job_id}/result") for h in links), links
    assert any(h.endswith(f"/api/jobs/{job_id}/lug_forces.csv") for h in links), links
    for h in links:
        with urllib.request.urlopen(h) as r:
            assert r.status == 200 and r.read(1), h
    # the flags say why when R < 0 (F/T > 1 follows); none without
    flags = [f.get_attribute("title") for f in d.find_elements(By.CSS_SELECTOR, "#figures .flag")]
    negative = result["lug"]["rolling_resistance_n"] < 0
    assert any("R < 0" in f for f in flags) == negative, (flags, result["lug"])
    se = result.get("uncertainty", {}).get("standard_error")
    assert bool(d.find_elements(By.CSS_SELECTOR, "#figures td.se")) == bool(se)
    return figures


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else "target/debug/lugdem"
    os.makedirs(SHOTS, exist_ok=True)
    port = free_port()
    env = dict(os.environ, CI="1", LUGDEM_CACHE_DIR=tempfile.mkdtemp())
    server = subprocess.Popen(
        [binary, "serve", "--database", "sqlite::memory:", "--addr", f"127.0.0.1:{port}", "--workers", "1"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    passed = 0
    try:
        for _ in range(300):
            try:
                urllib.request.urlopen(base + "/healthz", timeout=1)
                break
            except OSError:
                time.sleep(0.1)
        options = webdriver.ChromeOptions()
        for flag in ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                     "--disable-background-networking", "--disable-component-update", "--disable-sync",
                     f"--user-data-dir={tempfile.mkdtemp()}", "--window-size=1500,1500"]:
            options.add_argument(flag)
        options.binary_location = "/usr/bin/chromium"
        driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
        form = Form(driver)
        try:
            driver.get(base + "/")
            form.wait(lambda: len(Select(form.el("lug-select")).options) == 4, 20)
            lugs_before = get_json(base, "/api/lugs")

            # 1. a built-in lug; the preset's own loads, kept until edited
            assert [o.text for o in Select(form.el("lug-select")).options] == ["type-1", "type-2", "type-3", "type-4"]
            Select(form.el("lug-select")).select_by_visible_text("type-2")
            assert (form.value("load"), form.value("pull")) == ("40", "7.4")
            form.preset(PRESET)
            assert (form.value("load"), form.value("pull"), form.value("duration")) == ("8", "6", "1.2")
            form.preset("quick-standard")
            assert (form.value("load"), form.value("pull")) == ("40", "7.4")
            form.type("load", "30")
            form.preset(PRESET)
            assert (form.value("load"), form.value("pull")) == ("30", "6"), "an edited load stays"
            form.el("load-preset").click()
            assert form.value("load") == "8", "preset value puts the load back under the preset"
            passed += 1

            # 2. an empty field is an error at the field, not 0 N
            form.type("pull", "")
            assert form.error_at("pull") == "Enter the pull (N).", form.error_at("pull")
            assert not form.el("submit").is_enabled()
            driver.save_screenshot(os.path.join(SHOTS, "1-empty-field.png"))
            form.type("pull", "6")
            assert form.error_at("pull") == "" and form.el("submit").is_enabled()
            passed += 1

            # 3. the API's 422 at the matching input, and no job made
            form.type("duration", "0.05")
            form.el("submit").click()
            form.wait(lambda: form.error_at("duration") != "", 20)
            assert "duration" in form.error_at("duration") or "passage" in form.error_at("duration"), form.error_at("duration")
            assert get_json(base, "/api/jobs") == []
            form.type("duration", DURATION)
            assert form.error_at("duration") == ""
            passed += 1

            # 4. run the built-in lug
            form.run_and_wait(shot="2-running.png")
            jobs = get_json(base, "/api/jobs?status=done")
            assert len(jobs) == 1 and jobs[0]["lug_id"] == 2, jobs
            assert jobs[0]["scenario"]["wheel"]["vertical_load_n"] == 8.0
            assert jobs[0]["scenario"]["run"]["duration_s"] == float(DURATION)
            first = check_results(form, base, jobs[0]["id"])
            driver.save_screenshot(os.path.join(SHOTS, "3-results.png"))
            passed += 1

            # 5. reopen it from the history after a reload
            driver.get(base + "/")
            form.wait(lambda: driver.find_elements(By.CSS_SELECTOR, f"[data-job='{jobs[0]['id']}']"), 20)
            driver.find_element(By.CSS_SELECTOR, f"[data-job='{jobs[0]['id']}']").click()
            form.wait(lambda: form.el("result-body").get_attribute("data-job") == str(jobs[0]["id"]), 20)
            assert check_results(form, base, jobs[0]["id"]) == first
            assert form.value("preset") == PRESET and form.value("load") == "8"
            passed += 1

            # 6. draw a lug, save it and run it
            form.source("draw")
            canvas = form.el("canvas")
            h = canvas.size["height"]
            base_y = h / 2 - 60  # the rim line is 60 px above the bottom; 8000 px per metre
            for dx, dy in [(-40, base_y + 4), (40, base_y + 4), (0, base_y - 120)]:
                ActionChains(driver).move_to_element_with_offset(canvas, dx, dy).click().perform()
            assert form.el("validation").text == "Valid lug.", form.el("validation").text
            assert form.el("submit").text == "Save lug and run"
            form.type("name", "browser-wedge")
            form.type("duration", DURATION)
            driver.save_screenshot(os.path.join(SHOTS, "4-drawn.png"))
            form.run_and_wait()
            lugs_after_draw = get_json(base, "/api/lugs")
            assert len(lugs_after_draw) == len(lugs_before) + 1, lugs_after_draw
            wedge = lugs_after_draw[-1]
            assert wedge["name"] == "browser-wedge" and not wedge["builtin"]
            assert form.el("submit").text == "Run", "the saved lug is now the selected stored lug"
            assert form.value("lug-select") == str(wedge["id"])

            # ... and run it again at another load: no name asked, no new lug
            form.type("load", "10")
            form.run_and_wait()
            assert get_json(base, "/api/lugs") == lugs_after_draw, "no new lug for a second run"
            done = get_json(base, f"/api/jobs?status=done&lug_id={wedge['id']}")
            assert sorted(j["scenario"]["wheel"]["vertical_load_n"] for j in done) == [8.0, 10.0], done
            check_results(form, base, done[-1]["id"])
            driver.save_screenshot(os.path.join(SHOTS, "5-second-run.png"))
            history = driver.find_elements(By.CSS_SELECTOR, "#history-jobs [data-job]")
            assert len(history) == 3, len(history)
            driver.set_window_size(1024, 1400)
            driver.save_screenshot(os.path.join(SHOTS, "6-at-1024px.png"))
            width = driver.execute_script("return document.documentElement.scrollWidth")
            assert width <= 1024, f"no horizontal scroll at 1024 px ({width})"
            passed += 1
        finally:
            driver.quit()
    finally:
        server.kill()
        server.wait()
    print(f"{passed} passed, 0 failed")


if __name__ == "__main__":
    main()
