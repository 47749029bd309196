# test_explore.py — `cvr explore` in a real browser (issue 30): headless Chromium driven by
# Debian's selenium and chromium-driver (run by `make test-browser` with /usr/bin/python3). The page
# loads; its first image has the bytes `cvr render` writes for the initial state; a band-slider
# move, a box-slider move and a drag give the images of the CLI line the page shows ("copy
# command"); a click shows cvr pick's rows; the oracle toggle shows an RMSE equal to cvr diff's;
# a reload comes back to the same state; the band's own colour and opacity, play (started and
# stopped), the box's cell list, the transfer-function editor (drag, double-click to add and to
# remove a point: the command pipes the inline TF to --tf -) and a preset of --presets give the
# CLI's images; the oracle toggle shows the error heatmap. Prints the browser-side latencies
# (Performance API: input event to decoded image) of a band move and an orbit preview.
import base64
import json
import os
import shlex
import subprocess
import sys
import shutil
import tempfile
import time

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select

BUILD = os.environ.get("CVR_BUILD", "build")
CVR = os.path.abspath(os.path.join(BUILD, "cvr"))
GRID = ["--grid", "box:5x5x5"]
PRESETS = "data/tf/cool-warm.json"  # relative: the test runs from the project root, as the server


def start_server():
    p = subprocess.Popen([CVR, "explore", *GRID, "--presets", PRESETS, "--port", "0"], stdout=subprocess.PIPE, text=True)
    deadline = time.time() + 30
    while time.time() < deadline:
        line = p.stdout.readline()
        if not line:
            break
        if "open http://" in line:
            return p, line.split("open ", 1)[1].strip()
    p.kill()
    raise RuntimeError("cvr explore printed no URL")


def cli_png(cmd, tmp):
    """The bytes of the command line the page shows, run by bash as it is (a `printf ... |` of an
    inline TF included) with this build's cvr first on PATH, its `-o out.png` into tmp."""
    assert cmd.startswith("cvr render ") or (cmd.startswith("printf ") and " | cvr render " in cmd), cmd
    assert cmd.endswith(" -o out.png"), cmd
    out = os.path.join(tmp, "cli.png")
    env = dict(os.environ, PATH=os.path.dirname(CVR) + os.pathsep + os.environ.get("PATH", ""))
    subprocess.run(["bash", "-c", cmd[:-len("out.png")] + shlex.quote(out)], check=True, stdout=subprocess.DEVNULL, env=env)
    with open(out, "rb") as f:
        data = f.read()
    os.remove(out)
    return data


def wait(driver, js, timeout=30):
    deadline = time.time() + timeout
    while time.time() < deadline:
        v = driver.execute_script(js)
        if v:
            return v
        time.sleep(0.05)
    state = driver.execute_script("const X = window.cvrExplore; return JSON.stringify({want: X.want, last: X.last && "
                                  "X.last.query, preview: X.last && X.last.preview, errors: X.errors, error: X.lastError})")
    raise AssertionError("timed out waiting for: " + js + "; the page: " + state)


def last_bytes(driver):
    b64 = driver.execute_script(
        "const b = window.cvrExplore.last.bytes; let s = '';"
        "for (let i = 0; i < b.length; i += 8192) s += String.fromCharCode.apply(null, b.subarray(i, i + 8192));"
        "return btoa(s);")
    return base64.b64decode(b64)


def settled(driver, must_contain=None):
    """Wait for the full (not preview) image of the page's current state; its query."""
    js = ("const X = window.cvrExplore;"
          "return X.last && !X.last.preview && X.last.query === X.want"
          + (" && X.last.query.includes(%s)" % json.dumps(must_contain) if must_contain else "")
          + " ? X.last.query : null")
    return wait(driver, js)


def check_command(driver, tmp, what, latencies):
    cmd = driver.find_element(By.ID, "cmd").text
    got = last_bytes(driver)
    want = cli_png(cmd, tmp)
    assert got == want, "%s: the page's image differs from `%s` (%d vs %d bytes)" % (what, cmd, len(got), len(want))
    latencies.append((what, driver.execute_script("return window.cvrExplore.last.ms")))
    return cmd


def chrome(width, height):
    opts = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=%d,%d" % (width, height)):
        opts.add_argument(a)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)


def main():
    server, url = start_server()
    tmp = tempfile.mkdtemp(prefix="cvr-browser-")
    # Chromium leaves folders in $TMPDIR (org.chromium.Chromium.*): it gets one of its own, removed
    # at the end, so the caller's TMPDIR is left as it was (rule T2)
    browser_tmp = tempfile.mkdtemp(prefix="cvr-chromium-")
    os.environ["TMPDIR"] = browser_tmp
    driver = chrome(1300, 900)
    latencies = []
    try:
        driver.get(url)
        settled(driver)
        # 1. the first image: exactly cvr render's bytes for the initial state
        cmd = check_command(driver, tmp, "initial", latencies)
        initial = cli_png("cvr render --grid box:5x5x5 --method incoherent --azimuth 30 --elevation 20 "
                          "--size 256x256 -o out.png", tmp)
        assert last_bytes(driver) == initial, "the initial state is not the documented default: " + cmd
        # 2. a band-slider move
        driver.execute_script(
            "const on = document.getElementById('band-on'); on.checked = true;"
            "on.dispatchEvent(new Event('input'));"
            "const c = document.getElementById('band-c'); c.value = '0.3'; c.dispatchEvent(new Event('input'));")
        settled(driver, "band=0.3%2C0.1")
        cmd = check_command(driver, tmp, "band slider", latencies)
        assert "--band 0.3,0.1" in cmd, cmd
        band_move = driver.execute_script("return window.cvrExplore.last.latency")
        # 2b. the band's own colour and opacity: C,W,R,G,B,A (the picker's 8 bits / 255, 3 decimals)
        driver.execute_script(
            "const o = document.getElementById('band-own'); o.checked = true; o.dispatchEvent(new Event('input'));"
            "const c = document.getElementById('band-rgb'); c.value = '#ff8000'; c.dispatchEvent(new Event('input'));"
            "const a = document.getElementById('band-a'); a.value = '2'; a.dispatchEvent(new Event('input'));")
        settled(driver, "band=0.3%2C0.1%2C1%2C0.502%2C0%2C2")
        cmd = check_command(driver, tmp, "band colour", latencies)
        assert "--band 0.3,0.1,1,0.502,0,2" in cmd, cmd
        # 2c. play cycles the centre, one --band frame after the other; a second click stops it
        play = driver.find_element(By.ID, "play")
        play.click()
        wait(driver, "return window.cvrExplore.playFrames >= 3")
        play.click()
        frames = driver.execute_script("return window.cvrExplore.playFrames")
        time.sleep(0.5)
        assert driver.execute_script("return window.cvrExplore.playFrames") == frames, "play did not stop"
        assert play.text == "play"
        settled(driver)
        cmd = check_command(driver, tmp, "play", latencies)
        assert "--band 0.3,0.1" not in cmd and "--band 0." in cmd, cmd
        # 3. a box-slider move (band still on)
        driver.execute_script(
            "const on = document.getElementById('box-on'); on.checked = true; on.dispatchEvent(new Event('input'));"
            "const x = document.getElementById('box-x1'); x.value = '0.6'; x.dispatchEvent(new Event('input'));")
        settled(driver, "box=0%2C0%2C0%2C0.6%2C1%2C1")
        cmd = check_command(driver, tmp, "box slider", latencies)
        assert "--box 0,0,0,0.6,1,1" in cmd, cmd
        # 3b. the box's cell list: the lines of cvr render --box B --list-cells 50
        cells = wait(driver, "const c = window.cvrExplore.cells; return c && c.box === '0,0,0,0.6,1,1' ? c.lines : null")
        lc = subprocess.run([CVR, "render", *GRID, "--box", "0,0,0,0.6,1,1", "--list-cells", "50", "--method", "depthless",
                             "--size", "16x16", "-o", os.path.join(tmp, "c.png")], check=True, stdout=subprocess.PIPE, text=True)
        os.remove(os.path.join(tmp, "c.png"))
        assert cells == [x for x in lc.stdout.splitlines() if x and not x.startswith("wrote:")], (cells, lc.stdout)
        assert driver.find_element(By.ID, "cells").text.splitlines() == cells
        driver.execute_script(
            "for (const id of ['box-on', 'band-on']) { const e = document.getElementById(id); e.checked = false;"
            " e.dispatchEvent(new Event('input')); }")
        wait(driver, "return !location.search.includes('band') && !location.search.includes('box')")
        settled(driver)
        # 3c. the transfer-function editor: drag the middle point (at the canvas's centre), then a
        # double-click adds a point and one on it removes it; the command pipes the TF to --tf -
        tfc = driver.find_element(By.ID, "tfc")
        ActionChains(driver).move_to_element(tfc).click_and_hold().pause(0.1).move_by_offset(30, -20).pause(0.3) \
            .release().perform()
        settled(driver, "tf=")
        cmd = check_command(driver, tmp, "tf drag", latencies)
        assert cmd.startswith("printf 'space normalized\\n0 0 0 1 0\\n") and " --tf - " in cmd, cmd
        assert driver.execute_script("return window.cvrExplore.tfPoints()") == 3
        ActionChains(driver).move_to_element_with_offset(tfc, -100, -40).double_click().perform()
        wait(driver, "return window.cvrExplore.tfPoints() === 4")
        settled(driver)
        check_command(driver, tmp, "tf add", latencies)
        ActionChains(driver).move_to_element_with_offset(tfc, -100, -40).double_click().perform()
        wait(driver, "return window.cvrExplore.tfPoints() === 3")
        settled(driver)
        check_command(driver, tmp, "tf remove", latencies)
        # 3d. a preset of --presets: cvr render --tf FILE --preset NAME
        Select(driver.find_element(By.ID, "tf-src")).select_by_value("p:Black-Body Radiation")
        settled(driver, "preset=Black-Body")
        cmd = check_command(driver, tmp, "preset", latencies)
        assert "--tf %s --preset 'Black-Body Radiation'" % PRESETS in cmd and "printf" not in cmd, cmd
        Select(driver.find_element(By.ID, "tf-src")).select_by_value("")
        wait(driver, "return !location.search.includes('preset')")
        settled(driver)
        # 4. a drag orbits; the image after release is the CLI's for the copied command
        img = driver.find_element(By.ID, "img")
        ActionChains(driver).move_to_element(img).click_and_hold().move_by_offset(40, 10).pause(0.5) \
            .move_by_offset(40, 10).pause(0.5).release().perform()
        settled(driver, "azimuth=")
        wait(driver, "return !location.search.includes('azimuth=30&')")
        settled(driver)
        cmd = check_command(driver, tmp, "drag", latencies)
        previews = driver.execute_script("return window.cvrExplore.lat.preview || []")
        assert previews, "no orbit preview was shown"
        assert "--azimuth 30 " not in cmd, cmd
        # 5. a click shows cvr pick's rows for that pixel
        ActionChains(driver).move_to_element(img).click().perform()
        pick = wait(driver, "return window.cvrExplore.pick || null")
        rows = driver.find_elements(By.CSS_SELECTOR, "#pick tr")
        assert len(rows) == len(pick["records"]) + 1 and pick["fragments"] > 0, pick
        # 6. the oracle toggle: the RMSE of cvr diff
        driver.find_element(By.ID, "oracle-on").click()
        oracle = wait(driver, "return window.cvrExplore.oracle || null")
        cmd = driver.find_element(By.ID, "cmd").text
        args = shlex.split(cmd)[2:]
        png, exr = os.path.join(tmp, "r.png"), os.path.join(tmp, "t.exr")
        args[args.index("-o") + 1] = png
        subprocess.run([CVR, "render"] + args, check=True, stdout=subprocess.DEVNULL)
        m = args.index("--method")
        ra = args[:m] + ["--method", "raycast"] + args[m + 2:]
        ra[ra.index("-o") + 1] = exr
        subprocess.run([CVR, "render"] + ra, check=True, stdout=subprocess.DEVNULL)
        d = subprocess.run([CVR, "diff", png, exr, "--channels", "rgb", "--json"], stdout=subprocess.PIPE, text=True)
        os.remove(png)
        os.remove(exr)
        want = json.loads(d.stdout)["overall"]["rmse"]
        assert oracle["overall"]["rmse"] == want, (oracle["overall"], want)
        assert "%.6f" % want in driver.find_element(By.ID, "rmse").text
        heat = wait(driver, "return window.cvrExplore.heatmap || null")  # the error heatmap beside it
        assert heat["width"] == 256 and driver.find_element(By.ID, "side").is_displayed(), heat
        # 7. the URL holds the state: a reload comes back to the same image
        before = driver.find_element(By.ID, "cmd").text
        driver.refresh()
        settled(driver)
        assert driver.find_element(By.ID, "cmd").text == before
        check_command(driver, tmp, "reload", latencies)
        for what, ms in latencies:
            print("browser: %-12s request to image bytes %.1f ms (box:5x5x5, 256x256)" % (what, ms))
        print("browser: input event to decoded image: band move %.1f ms (incoherent 256x256); orbit preview %s ms "
              "(depthless 128x128; box:5x5x5)" % (band_move, ", ".join("%.1f" % v for v in previews)))
        print("test_explore.py: all passed")
    finally:
        driver.quit()
        server.terminate()
        server.wait(timeout=10)
        os.rmdir(tmp)
        shutil.rmtree(browser_tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
