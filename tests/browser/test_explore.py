# test_explore.py — `cvr explore` in a real browser (issue 30): headless Chromium driven by
# Debian's selenium and chromium-driver (run by `make test-browser` with /usr/bin/python3). The page
# loads; its first image has the bytes `cvr render` writes for the initial state; a band-slider
# move, a box-slider move and a drag give the images of the CLI line the page shows ("copy
# command"); a click shows cvr pick's rows; the oracle toggle shows an RMSE equal to cvr diff's;
# a reload comes back to the same state. Prints the browser-side latencies (Performance API).
import base64
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By

BUILD = os.environ.get("CVR_BUILD", "build")
CVR = os.path.abspath(os.path.join(BUILD, "cvr"))
GRID = ["--grid", "box:5x5x5"]


def start_server():
    p = subprocess.Popen([CVR, "explore", *GRID, "--port", "0"], stdout=subprocess.PIPE, text=True)
    deadline = time.time() + 30
    while time.time() < deadline:
        line = p.stdout.readline()
        if not line:
            break
        if "open http://" in line:
            return p, line.split("open ", 1)[1].strip()
    p.kill()
    raise RuntimeError("cvr explore printed no URL")


def cli_png(argv, tmp):
    """The bytes of the command line the page shows, run with this build's cvr."""
    args = shlex.split(argv)
    assert args[0] == "cvr" and args[1] == "render", argv
    out = os.path.join(tmp, "cli.png")
    i = args.index("-o")
    args[i + 1] = out
    subprocess.run([CVR] + args[1:], check=True, stdout=subprocess.DEVNULL)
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
    raise AssertionError("timed out waiting for: " + js)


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


def main():
    server, url = start_server()
    tmp = tempfile.mkdtemp(prefix="cvr-browser-")
    opts = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1300,900"):
        opts.add_argument(a)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    latencies = []
    try:
        driver.get(url)
        settled(driver)
        # 1. the first image: exactly cvr render's bytes for the initial state
        cmd = check_command(driver, tmp, "initial", latencies)
        initial = cli_png("cvr render --grid box:5x5x5 --method incoherent --azimuth 30 --elevation 20 "
                          "--size 256x256 -o x.png", tmp)
        assert last_bytes(driver) == initial, "the initial state is not the documented default: " + cmd
        # 2. a band-slider move
        driver.execute_script(
            "const on = document.getElementById('band-on'); on.checked = true;"
            "on.dispatchEvent(new Event('input'));"
            "const c = document.getElementById('band-c'); c.value = '0.3'; c.dispatchEvent(new Event('input'));")
        settled(driver, "band=0.3%2C0.1")
        cmd = check_command(driver, tmp, "band slider", latencies)
        assert "--band 0.3,0.1" in cmd, cmd
        # 3. a box-slider move (band still on)
        driver.execute_script(
            "const on = document.getElementById('box-on'); on.checked = true; on.dispatchEvent(new Event('input'));"
            "const x = document.getElementById('box-x1'); x.value = '0.6'; x.dispatchEvent(new Event('input'));")
        settled(driver, "box=0%2C0%2C0%2C0.6%2C1%2C1")
        cmd = check_command(driver, tmp, "box slider", latencies)
        assert "--box 0,0,0,0.6,1,1" in cmd, cmd
        driver.execute_script(
            "for (const id of ['box-on', 'band-on']) { const e = document.getElementById(id); e.checked = false;"
            " e.dispatchEvent(new Event('input')); }")
        wait(driver, "return !location.search.includes('band') && !location.search.includes('box')")
        settled(driver)
        # 4. a drag orbits; the image after release is the CLI's for the copied command
        img = driver.find_element(By.ID, "img")
        ActionChains(driver).move_to_element(img).click_and_hold().move_by_offset(40, 10).move_by_offset(40, 10) \
            .release().perform()
        settled(driver, "azimuth=")
        wait(driver, "return !location.search.includes('azimuth=30&')")
        settled(driver)
        cmd = check_command(driver, tmp, "drag", latencies)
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
        # 7. the URL holds the state: a reload comes back to the same image
        before = driver.find_element(By.ID, "cmd").text
        driver.refresh()
        settled(driver)
        assert driver.find_element(By.ID, "cmd").text == before
        check_command(driver, tmp, "reload", latencies)
        for what, ms in latencies:
            print("browser: %-12s request to image bytes %.1f ms (box:5x5x5, 256x256)" % (what, ms))
        print("test_explore.py: all passed")
    finally:
        driver.quit()
        server.terminate()
        server.wait(timeout=10)
        os.rmdir(tmp)


if __name__ == "__main__":
    sys.exit(main())
