"""Drives headless Chromium over the pages scripts/browser-test.sh wrote (docs/viewer.md).

Checks: each page loads with no console error; moving the slider moves the robot, to the
position the page embeds and the simulator printed (`replan view --json --at-step`); a
screenshot at 1366x768 and 1920x1080 is not blank; the report's view links open a view page.
"""

import argparse
import io
import json
import pathlib
import sys
import tempfile

from PIL import Image
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

TOL_M = 0.006  # the page rounds to centimetres


def fail(msg):
    print(f"browser-test: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def driver(size, profile):
    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for flag in [
        "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--disable-dev-shm-usage", f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}",
        "--hide-scrollbars",
    ]:
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)


def console_errors(d):
    return [e for e in d.get_log("browser") if e.get("level") == "SEVERE"]


def not_blank(png, name):
    img = Image.open(io.BytesIO(png)).convert("RGB")
    w, h = img.size
    bg = img.getpixel((w - 2, h - 2))
    samples = [img.getpixel((x * w // 40, y * h // 30)) for x in range(40) for y in range(30)]
    differ = sum(1 for p in samples if sum(abs(a - b) for a, b in zip(p, bg)) > 60)
    colours = len(set(samples))
    if differ < 30 or colours < 6:
        fail(f"{name}: screenshot looks blank ({differ} of {len(samples)} samples differ, {colours} colours)")
    return differ, colours


def robot(d, i):
    el = d.find_element(By.ID, f"robot-{i}")
    get = el.get_attribute
    return {
        "x": float(get("data-x")), "y": float(get("data-y")), "step": int(get("data-step")),
        "cx": float(get("cx")), "cy": float(get("cy")), "rect": el.rect,
    }


def check_view(d, page, sim, shots, tag):
    d.get(page.as_uri())
    data = json.loads(d.find_element(By.ID, "replan-data").get_attribute("textContent"))
    errs = console_errors(d)
    if errs:
        fail(f"view page console errors: {errs}")
    steps = sim["at_step"]
    for i, ep in enumerate(sim["episodes"]):
        seen = []
        for k, (sx, sy) in zip(steps, ep["robot_at"]):
            d.execute_script(
                "const s = document.getElementById('slider'); s.value = arguments[0];"
                "s.dispatchEvent(new Event('input'));", k)
            r = robot(d, i)
            kk = min(k, len(data["episodes"][i]["robot"]) - 1)
            ex, ey = data["episodes"][i]["robot"][kk][:2]
            if r["step"] != kk:
                fail(f"{ep['strategy']}: slider at {k}, robot shows step {r['step']}")
            if abs(r["x"] - ex) > 1e-9 or abs(r["y"] - ey) > 1e-9:
                fail(f"{ep['strategy']} step {k}: DOM ({r['x']}, {r['y']}) against embedded ({ex}, {ey})")
            if abs(r["x"] - sx) > TOL_M or abs(r["y"] - sy) > TOL_M:
                fail(f"{ep['strategy']} step {k}: DOM ({r['x']}, {r['y']}) against simulator ({sx}, {sy})")
            if abs(r["cx"] - r["x"]) > 1e-9 or abs(r["cy"] + r["y"]) > 1e-9:
                fail(f"{ep['strategy']} step {k}: circle at ({r['cx']}, {r['cy']}) is not the data position")
            seen.append(r)
        moved = [abs(a["rect"]["x"] - b["rect"]["x"]) + abs(a["rect"]["y"] - b["rect"]["y"])
                 for a, b in zip(seen, seen[1:])]
        if not moved or max(moved) < 2:
            fail(f"{ep['strategy']}: the robot did not move on screen ({moved} px)")
        print(f"browser-test: {tag} {ep['strategy']}: robot at the simulator's position at steps "
              f"{steps}, moved {max(moved):.0f} px on screen")
    # The arrow key steps forward by one.
    before = robot(d, 0)["step"]
    d.find_element(By.TAG_NAME, "body").send_keys(Keys.ARROW_RIGHT)
    after = robot(d, 0)["step"]
    if after != min(before + 1, len(data["episodes"][0]["robot"]) - 1):
        fail(f"arrow right: step {before} -> {after}")
    d.execute_script("replanView.setStep(arguments[0])", steps[-1])
    png = d.get_screenshot_as_png()
    (shots / f"view-{tag}.png").write_bytes(png)
    differ, colours = not_blank(png, f"view {tag}")
    errs = console_errors(d)
    if errs:
        fail(f"view page console errors after interaction: {errs}")
    print(f"browser-test: {tag} view screenshot: {differ} of 1200 samples differ from the background, {colours} colours")


def check_report(d, page, shots, tag):
    d.get(page.as_uri())
    errs = console_errors(d)
    if errs:
        fail(f"report console errors: {errs}")
    if not d.find_elements(By.CSS_SELECTOR, "svg.forest .ci"):
        fail("report: no interval in the forest plot")
    if not d.find_elements(By.CSS_SELECTOR, "table.results tbody tr"):
        fail("report: no table row")
    png = d.get_screenshot_as_png()
    (shots / f"report-{tag}.png").write_bytes(png)
    not_blank(png, f"report {tag}")
    d.execute_script("document.getElementById('forest').scrollIntoView()")
    (shots / f"report-forest-{tag}.png").write_bytes(d.get_screenshot_as_png())
    links = [a.get_attribute("href") for a in d.find_elements(By.CSS_SELECTOR, "table.worst a")]
    if not links:
        fail("report: no link to a view page")
    d.get(links[0])
    if not d.find_elements(By.ID, "robot-0"):
        fail(f"report link {links[0]}: no robot on the view page")
    errs = console_errors(d)
    if errs:
        fail(f"linked view page console errors: {errs}")
    print(f"browser-test: {tag} report: forest plot, tables, {len(links)} view links (first opens)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--view", type=pathlib.Path, required=True)
    ap.add_argument("--sim", type=pathlib.Path, required=True)
    ap.add_argument("--report", type=pathlib.Path, required=True)
    ap.add_argument("--shots", type=pathlib.Path, required=True)
    a = ap.parse_args()
    sim = json.loads(a.sim.read_text())
    for size in [(1366, 768), (1920, 1080)]:
        tag = f"{size[0]}x{size[1]}"
        with tempfile.TemporaryDirectory() as profile:
            d = driver(size, profile)
            try:
                check_view(d, a.view.resolve(), sim, a.shots, tag)
                check_report(d, a.report.resolve(), a.shots, tag)
            finally:
                d.quit()


if __name__ == "__main__":
    main()
