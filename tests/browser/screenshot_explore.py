# screenshot_explore.py — the screenshot of docs/explore.md (data/readme/explore.png) and the
# browser-side latencies reported there: `cvr explore` on the NASA blunt fin (read only, from
# $CVR_DATA, default ../shared/data), headless Chromium at 1400 x 900. It measures, with the page's
# own Performance API numbers (input event to decoded image), a band-slider move (incoherent,
# 512x512) and the previews of an orbit drag (depthless 256x256), then shows the render beside the
# oracle and its error heatmap, picks a pixel, and saves the page. Not a test (no assertion on the
# times); run by hand: CVR_BUILD=build /usr/bin/python3 tests/browser/screenshot_explore.py [OUT.png]
import os
import statistics
import sys
import time

from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import test_explore as te  # noqa: E402  (its server start, waits and driver options)

DATA = os.environ.get("CVR_DATA", os.path.join("..", "shared", "data"))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("data", "readme", "explore.png")
    te.GRID[:] = ["--xyz", os.path.join(DATA, "bluntfinxyz.bin"), "--q", os.path.join(DATA, "bluntfinq.bin")]
    server, url = te.start_server()
    driver = te.chrome(1400, 900)
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",  # the page itself 1400 x 900
                           {"width": 1400, "height": 900, "deviceScaleFactor": 1, "mobile": False})
    try:
        driver.get(url + "&method=incoherent&azimuth=30&elevation=20&size=512x512")
        te.settled(driver, "size=512x512")
        bands = []
        for c in ("0.3", "0.35", "0.4", "0.45", "0.5"):  # band-slider moves, one image each
            driver.execute_script(
                "const on = document.getElementById('band-on'); on.checked = true;"
                "const c = document.getElementById('band-c'); c.value = arguments[0];"
                "c.dispatchEvent(new Event('input'));", c)
            te.settled(driver, "band=" + c + "%2C")
            bands.append(driver.execute_script("return window.cvrExplore.last.latency"))
        driver.execute_script(
            "const on = document.getElementById('band-on'); on.checked = false; on.dispatchEvent(new Event('input'));")
        te.wait(driver, "return !location.search.includes('band')")
        te.settled(driver)
        img = driver.find_element(By.ID, "img")
        chain = ActionChains(driver).move_to_element(img).click_and_hold()
        for _ in range(6):  # an orbit drag: a preview after each move
            chain = chain.move_by_offset(12, 3).pause(0.6)
        chain.release().perform()
        te.settled(driver)
        previews = driver.execute_script("return window.cvrExplore.lat.preview || []")
        full = driver.execute_script("return window.cvrExplore.last.latency")
        # the picture: the default view, the oracle and heatmap beside the render, a picked pixel
        driver.find_element(By.ID, "reset").click()
        te.settled(driver, "azimuth=30&elevation=20")
        driver.find_element(By.ID, "oracle-on").click()
        te.wait(driver, "return window.cvrExplore.heatmap || null", timeout=120)
        ActionChains(driver).move_to_element_with_offset(img, 30, -20).click().perform()
        te.wait(driver, "return window.cvrExplore.pick || null", timeout=60)
        time.sleep(0.5)
        driver.execute_script("document.getElementById('panel').scrollTop = 0")
        driver.save_screenshot(out)
        print("screenshot: %s" % out)
        print("blunt fin, browser, input event to decoded image: band move (incoherent 512x512) %s ms, median %.1f"
              % (", ".join("%.1f" % v for v in bands), statistics.median(bands)))
        print("blunt fin, browser, orbit preview (depthless 256x256) %s ms, median %.1f; full frame after release "
              "(incoherent 512x512) %.1f ms" % (", ".join("%.1f" % v for v in previews),
                                                statistics.median(previews) if previews else float("nan"), full))
    finally:
        driver.quit()
        server.terminate()
        server.wait(timeout=10)


if __name__ == "__main__":
    sys.exit(main())
