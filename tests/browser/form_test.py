#!/usr/bin/env python3
"""End-to-end test of the browser form in headless Chromium (Debian's chromium + chromium-driver).

User story: a designer opens the form, draws a lug by clicking three vertices on the canvas, sees
it validated, runs it on a quick preset, waits for the job to finish, and reads the comparison
table. Starts its own `lugdem serve` on an in-memory database and a free loopback port.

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
from selenium.webdriver.support.ui import WebDriverWait


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else "target/debug/lugdem"
    port = free_port()
    cache = tempfile.mkdtemp()
    env = dict(os.environ, CI="1", LUGDEM_CACHE_DIR=cache)
    server = subprocess.Popen(
        [binary, "serve", "--database", "sqlite::memory:", "--addr", f"127.0.0.1:{port}", "--workers", "1"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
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
                     f"--user-data-dir={tempfile.mkdtemp()}", "--window-size=1200,1600"]:
            options.add_argument(flag)
        options.binary_location = "/usr/bin/chromium"
        driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
        try:
            driver.get(base + "/")
            canvas = driver.find_element(By.ID, "canvas")
            w, h = canvas.size["width"], canvas.size["height"]
            # three clicks relative to the canvas centre: base corners on the rim line and an apex
            # (the rim line is 60 px above the bottom; 8000 px per metre)
            base_y = h / 2 - 60
            for dx, dy in [(-40, base_y + 4), (40, base_y + 4), (0, base_y - 160)]:
                ActionChains(driver).move_to_element_with_offset(canvas, dx, dy).click().perform()
            validation = driver.find_element(By.ID, "validation").text
            assert validation == "Valid lug.", validation
            vertices = driver.find_element(By.ID, "vertices").get_attribute("value").splitlines()
            assert len(vertices) == 3, vertices
            assert driver.find_element(By.ID, "submit").is_enabled()
            name = driver.find_element(By.ID, "name")
            name.clear()
            name.send_keys("browser-wedge")
            duration = driver.find_element(By.ID, "duration")
            duration.clear()
            duration.send_keys("0.4")
            driver.find_element(By.ID, "submit").click()
            WebDriverWait(driver, 180).until(
                lambda d: d.find_element(By.ID, "status").text in ("done", "failed"))
            status = driver.find_element(By.ID, "status").text
            assert status == "done", (status, driver.find_element(By.ID, "error").text)
            rows = driver.find_elements(By.CSS_SELECTOR, "#comparison tbody tr")
            assert len(rows) == 1, len(rows)
            cells = [c.text for c in rows[0].find_elements(By.TAG_NAME, "td")]
            assert cells[0] == "1" and cells[1] == "browser-wedge", cells
            assert cells[6].endswith("%"), cells
            assert "thrust" in driver.find_element(By.ID, "summary").text
            # the server agrees with what the page shows
            jobs = json.load(urllib.request.urlopen(base + "/api/jobs?status=done"))
            assert len(jobs) == 1 and jobs[0]["scenario"]["run"]["duration_s"] == 0.4, jobs
        finally:
            driver.quit()
    finally:
        server.kill()
        server.wait()
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
