# bench_explore.py — `make bench-explore` (issue 30, "Speed"): the latencies of `cvr explore` on the
# NASA blunt fin (density) at 512x512, against the goals. Starts `cvr explore` (this
# build's, $CVR_BUILD, default build) on $CVR_DATA (default ../shared/data; a synthetic grid,
# named, when the NASA files are absent) and measures
#   (a) server side, over one keep-alive connection as a page's: N band-slider moves (incoherent,
#       only band= changing), N orbit preview frames (depthless at half the size, as the page asks
#       while dragging, a new azimuth each) and N full frames after release (incoherent 512x512, a
#       new view each): the server's own time (its X-Cvr-Time-Ms header: request headers to the
#       answer's bytes) and the client's round trip;
#   (b) in headless Chromium, the page's own Performance API figures (input event to decoded
#       image, window.cvrExplore.lat): band-slider moves, the previews of three orbit drags and
#       the frame after each release;
#   (c) `cvr render --timings` of the full frame (same options), run as a command, for the goal
#       "the full-quality frame after release as cvr render takes".
# Prints a table (median, p90, max, goal, MET / NOT MET), the machine and the load average at start
# and end. Bounded (a 110 s alarm; about 30 s), it stops its server and browser and removes its
# TMPDIR folder. Not a test and not in CI. Run: CVR_BUILD=build /usr/bin/python3 tools/bench/bench_explore.py
import http.client
import os
import platform
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

BUILD = os.environ.get("CVR_BUILD", "build")
CVR = os.path.abspath(os.path.join(BUILD, "cvr"))
DATA = os.environ.get("CVR_DATA", os.path.join("..", "shared", "data"))
N = int(os.environ.get("BENCH_N", "15"))  # requests per server-side step (the browser's: 10)
SIZE = 512
THREADS = 2
BAND_GOAL_MS, PREVIEW_GOAL_MS = 50.0, 33.0


class Timeout(Exception):
    pass


def on_alarm(signum, frame):
    raise Timeout()


def machine():
    model = "?"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return "%s, %d cores (nproc), %s" % (platform.machine(), os.cpu_count() or 0, model)


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def grid_args():
    xyz, q = os.path.join(DATA, "bluntfinxyz.bin"), os.path.join(DATA, "bluntfinq.bin")
    if os.path.exists(xyz) and os.path.exists(q):
        return ["--xyz", xyz, "--q", q], "NASA blunt fin (density)"
    print("bench-explore: %s and %s are absent (set CVR_DATA): the synthetic grid ogrid:40x32x32 instead "
          "(about the blunt fin's cell count)" % (xyz, q))
    return ["--grid", "ogrid:40x32x32"], "synthetic ogrid:40x32x32 (NASA files absent)"


def start_server(grid, env):
    p = subprocess.Popen([CVR, "explore", *grid, "--port", "0"], stdout=subprocess.PIPE, text=True, env=env)
    while True:
        line = p.stdout.readline()
        if not line:
            p.wait()
            raise RuntimeError("cvr explore printed no URL (exit status %s)" % p.returncode)
        if "open http://" in line:
            return p, line.split("open ", 1)[1].strip()


def pct(v, p):
    """the p-th percentile, nearest rank (the smallest value with at least p% at or below it)"""
    s = sorted(v)
    k = max(0, min(len(s) - 1, -(-len(s) * p // 100) - 1))
    return s[k]


class Client:
    """one keep-alive HTTP connection to the server, as a page's"""

    def __init__(self, url):
        hostport, self.token = url.split("//", 1)[1].split("/?token=")
        self.conn = http.client.HTTPConnection(hostport, timeout=30)

    def render(self, q, body=False):
        t0 = time.perf_counter()
        self.conn.request("GET", "/api/render.png?token=%s&%s" % (self.token, q))
        r = self.conn.getresponse()
        data = r.read()
        rt = 1e3 * (time.perf_counter() - t0)
        if r.status != 200:
            raise RuntimeError("%s: HTTP %d %s" % (q, r.status, data[:200]))
        ms = float(r.getheader("X-Cvr-Time-Ms"))
        return (ms, rt, data) if body else (ms, rt)


def server_side(url, grid, tmp):
    c = Client(url)
    base = "azimuth=%s&elevation=20&size=%dx%d&threads=%d"
    half = SIZE // 2
    res = {}
    # the page's first image (not timed), then band moves at that view: only band= changes
    c.render("method=incoherent&" + base % (30, SIZE, SIZE, THREADS))
    res["band"] = [c.render("method=incoherent&" + base % (30, SIZE, SIZE, THREADS) + "&band=%.2f%%2C0.1" % (0.2 + 0.04 * i))
                   for i in range(N)]
    # orbit previews: depthless at half the size, a new azimuth each (the drag's 0.5 degree a pixel)
    res["preview"] = [c.render("method=depthless&" + base % (31 + 3 * i, half, half, THREADS)) for i in range(N)]
    # full frames after release: incoherent at the full size, a new view each, each followed by
    # `cvr render` of the same frame (interleaved: a loaded machine's drift hits both alike)
    res["full"], res["cli_wall"], res["cli_inner"] = [], [], []
    for i in range(max(5, N // 2)):
        ms, rt, body = c.render("method=incoherent&" + base % (32 + 3 * i, SIZE, SIZE, THREADS), body=True)
        res["full"].append((ms, rt))
        wall, inner, png = cli_render(grid, tmp, i)
        if body != png:
            raise RuntimeError("the server's full frame %d differs from cvr render's bytes" % i)
        res["cli_wall"].append(wall)
        res["cli_inner"].append(inner)
    c.conn.close()
    return res


def cli_render(grid, tmp, i):
    """cvr render --timings of the full frame i: the wall time of the command and the sum of its timings (ms)"""
    out = os.path.join(tmp, "full.png")
    t0 = time.perf_counter()
    p = subprocess.run([CVR, "render", *grid, "--method", "incoherent", "--azimuth", str(32 + 3 * i), "--elevation", "20",
                        "--size", "%dx%d" % (SIZE, SIZE), "--threads", str(THREADS), "--timings", "-o", out],
                       check=True, stdout=subprocess.PIPE, text=True)
    wall = 1e3 * (time.perf_counter() - t0)
    w = next(x for x in p.stdout.splitlines() if x.startswith("timings:")).split()
    inner = 1e3 * sum(float(w[k]) for k in range(1, len(w) - 1) if w[k + 1] == "s")  # "NAME SECS s" ...
    with open(out, "rb") as f:
        png = f.read()
    os.remove(out)
    return wall, inner, png


def browser_side(url, n):
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    opts = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1300,900"):
        opts.add_argument(a)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)

    def wait(js, timeout=30):
        deadline = time.time() + timeout
        while time.time() < deadline:
            v = driver.execute_script(js)
            if v:
                return v
            time.sleep(0.02)
        raise RuntimeError("the page did not answer: " + js)

    centre = lambda i: str(round(0.2 + 0.04 * i, 2))  # noqa: E731  (as the range input writes it: 0.2, 0.24)
    settled = "const X = window.cvrExplore; return X.last && !X.last.preview && X.last.query === X.want"
    try:
        driver.get(url + "&method=incoherent&azimuth=30&elevation=20&size=%dx%d" % (SIZE, SIZE))
        wait(settled)
        for i in range(n):  # band-slider moves, each waited for
            driver.execute_script(
                "const on = document.getElementById('band-on'); on.checked = true;"
                "const c = document.getElementById('band-c'); c.value = arguments[0]; c.dispatchEvent(new Event('input'));",
                centre(i))
            wait(settled + " && X.last.query.includes('band=%s%%2C')" % centre(i))
        band = driver.execute_script("return window.cvrExplore.lat.band || []")
        driver.execute_script(
            "const on = document.getElementById('band-on'); on.checked = false; on.dispatchEvent(new Event('input'));")
        wait("return !location.search.includes('band')")
        wait(settled)
        img = driver.find_element(By.ID, "img")
        for d in range(3):  # three orbit drags: a move, time for its preview, the next; a release
            chain = ActionChains(driver).move_to_element(img).click_and_hold()
            for _ in range(max(1, n // 3)):
                chain = chain.move_by_offset(6, 2).pause(0.25)
            chain.release().perform()
            wait(settled + " && (X.lat.release || []).length > %d" % d)
        lat = driver.execute_script("return window.cvrExplore.lat")
        return band, lat.get("preview", []), lat.get("release", [])
    finally:
        driver.quit()


def row(name, v, goal, met):
    if not v:
        return "%-44s %8s %8s %8s  %-26s %s" % (name, "-", "-", "-", goal, "not measured")
    return "%-44s %8.1f %8.1f %8.1f  %-26s %s" % (name, statistics.median(v), pct(v, 90), max(v), goal,
                                                  "" if met is None else "MET" if met else "NOT MET")


def main():
    if not os.access(CVR, os.X_OK):
        print("bench-explore: no %s (build first: make)" % CVR)
        return 2
    have_browser = shutil.which("chromium") and os.path.exists("/usr/bin/chromedriver")
    try:
        import selenium  # noqa: F401
    except ImportError:
        have_browser = False
    signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(110)
    print("machine: %s" % machine())
    la0 = loadavg()
    print("load average at start: %s" % la0)
    grid, gname = grid_args()
    tmp = tempfile.mkdtemp(prefix="cvr-bench-explore-")
    env = dict(os.environ, TMPDIR=tmp)  # the server's and Chromium's temporaries, removed at the end
    server = None
    rc = 0
    try:
        server, url = start_server(grid, env)
        srv = server_side(url, grid, tmp)
        wall, inner = srv["cli_wall"], srv["cli_inner"]
        if have_browser:
            os.environ["TMPDIR"] = tmp
            bband, bprev, brel = browser_side(url, 10)
        else:
            print("bench-explore: no headless Chromium here (chromium, chromium-driver, python3-selenium: "
                  "`make test-browser` installs them): the browser rows are not measured")
            bband = bprev = brel = []
    except Timeout:
        print("bench-explore: stopped after 110 s")
        return 1
    finally:
        signal.alarm(0)
        if server:
            server.terminate()
            server.wait(timeout=10)
        shutil.rmtree(tmp, ignore_errors=True)
    la1 = loadavg()
    sv = lambda k: [a for a, _ in srv[k]]  # noqa: E731
    rt = lambda k: [b for _, b in srv[k]]  # noqa: E731
    cli_wall = statistics.median(wall)
    print()
    print("cvr explore on the %s, %dx%d (previews %dx%d), %d threads; %d requests a server-side step, 10 in the browser"
          % (gname, SIZE, SIZE, SIZE // 2, SIZE // 2, THREADS, N))
    print("%-44s %8s %8s %8s  %-26s %s" % ("step (ms)", "median", "p90", "max", "goal", ""))
    print(row("server: band move, incoherent", sv("band"), "<= %.0f ms" % BAND_GOAL_MS, statistics.median(sv("band")) <= BAND_GOAL_MS))
    print(row("  round trip (client)", rt("band"), "", None))
    print(row("server: orbit preview, depthless %d^2" % (SIZE // 2), sv("preview"), "<= %.0f ms" % PREVIEW_GOAL_MS,
              statistics.median(sv("preview")) <= PREVIEW_GOAL_MS))
    print(row("  round trip (client)", rt("preview"), "", None))
    print(row("server: full frame after release, incoherent", sv("full"), "<= cvr render (%.1f ms)" % cli_wall,
              statistics.median(sv("full")) <= cli_wall))
    print(row("  round trip (client)", rt("full"), "", None))
    print(row("cvr render --timings: the command (wall)", wall, "", None))
    print(row("cvr render --timings: sort+structures+render", inner, "", None))
    # The issue sets its goals server-side; the browser's figures (input event to decoded image,
    # Performance API) are reported beside them, as the issue asks, with no verdict of their own.
    print(row("browser: band move (input to decoded)", bband, "reported", None))
    print(row("browser: orbit preview (input to decoded)", bprev, "reported", None))
    print(row("browser: frame after release", brel, "reported", None))
    print("MET / NOT MET: the server-side median against the issue's goal. Browser: the page's default threads (0 = all %d cores)."
          % (os.cpu_count() or 0))
    print("load average at end: %s%s" % (la1, "  (a loaded machine: above 1.5)" if max(float(la0.split()[0]), float(la1.split()[0])) > 1.5 else ""))
    return rc


if __name__ == "__main__":
    sys.exit(main())
