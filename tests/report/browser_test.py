#!/usr/bin/python3
"""The report page in a real browser: headless Chromium driven over the DevTools protocol.

Writes the report of committed databases (a statistical Table 4, a probability study and a
bisection, on one page), of an empty database, of a half-finished one that a "sweep" holds
locked and of one shard of a small sweep, loads each page and checks: no console error or uncaught exception, no request leaves the
file, the matrix shows every cell with the value its database holds, a click on a cell shows that
cell's runs and draws its charts (two, three with first-break curves). Screenshots are kept in the work folder.

Exit 0 passed, 1 failed, 77 skipped (no Chromium or no websocket module: the reason is printed
as a line starting with SKIP:).

usage: browser_test.py HOPPERFLOW SOURCE_DIR WORK_DIR
"""
import base64
import fcntl
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
import urllib.request

SKIP = 77
BROWSERS = ("chromium-headless-shell", "chromium", "chromium-browser")


def skip(reason):
    print("SKIP: report browser test: " + reason)
    sys.exit(SKIP)


try:
    import websocket  # Debian: python3-websocket
except ImportError:
    skip("the Python module websocket is missing (apt-get install python3-websocket; ./tools/test does)")


class Failure(Exception):
    pass


def check(condition, what):
    if not condition:
        raise Failure(what)


class Browser:
    """One headless Chromium and one page of it, driven over the DevTools protocol."""

    def __init__(self, executable, profile):
        self.process = subprocess.Popen(
            [executable, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--remote-debugging-port=0", "--remote-allow-origins=*", "--user-data-dir=" + profile,
             "--window-size=1500,1100", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        port_file = os.path.join(profile, "DevToolsActivePort")
        deadline = time.time() + 30
        while not os.path.exists(port_file) or not open(port_file).read().strip():
            if time.time() > deadline or self.process.poll() is not None:
                self.close()
                raise Failure("Chromium did not start its DevTools endpoint within 30 s")
            time.sleep(0.1)
        port = int(open(port_file).read().split()[0])
        deadline = time.time() + 10
        while True:
            targets = json.load(urllib.request.urlopen("http://127.0.0.1:%d/json/list" % port, timeout=10))
            pages = [t for t in targets if t.get("type") == "page"]
            if pages or time.time() > deadline:
                break
            time.sleep(0.1)
        check(pages, "Chromium has no page target")
        self.ws = websocket.create_connection(pages[0]["webSocketDebuggerUrl"], timeout=30)
        self.next_id = 0
        self.events = []
        for domain in ("Runtime", "Log", "Page", "Network"):
            self.call(domain + ".enable")

    def call(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            message = json.loads(self.ws.recv())
            if message.get("id") == self.next_id:
                if "error" in message:
                    raise Failure("%s: %s" % (method, message["error"]))
                return message.get("result", {})
            self.events.append(message)

    def evaluate(self, expression):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            raise Failure("script %r threw: %s" % (expression[:80], result["exceptionDetails"]))
        return result["result"].get("value")

    def open(self, url):
        self.events = []
        self.call("Page.navigate", url=url)
        deadline = time.time() + 60
        while self.evaluate("document.readyState === 'complete' && document.body.dataset.ready === 'true'") is not True:
            check(time.time() < deadline, url + ": the page did not finish its script within 60 s")
            time.sleep(0.1)

    def click(self, selector):
        """A real mouse click at the middle of the element (scrolled into view first)."""
        box = self.evaluate(
            "(() => { const e = document.querySelector(%s); if (!e) return null; e.scrollIntoView({block: 'center'});"
            " const r = e.getBoundingClientRect(); return [r.left + r.width / 2, r.top + r.height / 2]; })()"
            % json.dumps(selector))
        check(box is not None, "no element " + selector + " to click")
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", type=kind, x=box[0], y=box[1], button="left", clickCount=1)

    def problems(self):
        """Console errors, uncaught exceptions and requests for anything but a file: URL."""
        found = []
        for e in self.events:
            method, params = e.get("method"), e.get("params", {})
            if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
                found.append("console error: %s" % [a.get("value", a.get("description")) for a in params.get("args", [])])
            elif method == "Runtime.exceptionThrown":
                found.append("uncaught exception: %s" % params.get("exceptionDetails", {}).get("text"))
            elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
                found.append("browser error: %s" % params["entry"].get("text"))
            elif method == "Network.requestWillBeSent":
                url = params.get("request", {}).get("url", "")
                if not url.startswith(("file:", "data:", "about:")):
                    found.append("request left the file: " + url)
        return found

    def screenshot(self, path):
        metrics = self.call("Page.getLayoutMetrics")
        size = metrics.get("cssContentSize") or metrics["contentSize"]
        shot = self.call("Page.captureScreenshot", format="png", captureBeyondViewport=True,
                         clip={"x": 0, "y": 0, "width": size["width"], "height": min(size["height"], 6000), "scale": 1})
        with open(path, "wb") as f:
            f.write(base64.b64decode(shot["data"]))

    def close(self):
        try:
            self.ws.close()
        except Exception:
            pass
        # Chromium's renderer, GPU and utility processes are its children: the whole process group
        # goes, or they outlive the test.
        self.signal_group(signal.SIGTERM)
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.signal_group(signal.SIGKILL)
            self.process.wait(timeout=10)
        deadline = time.time() + 10
        while time.time() < deadline and self.signal_group(0):
            time.sleep(0.1)
        self.signal_group(signal.SIGKILL)

    def signal_group(self, sig):
        """Sends sig to Chromium's process group; False once no process of it is left."""
        try:
            os.killpg(self.process.pid, sig)
            return True
        except ProcessLookupError:
            return False


def report(hopperflow, out, *args):
    run = subprocess.run([hopperflow, "report", "--out", out, *args], capture_output=True, text=True)
    check(run.returncode == 0, "hopperflow report %s exited %d: %s" % (" ".join(args), run.returncode, run.stderr))
    return "file://" + os.path.abspath(os.path.join(out, "index.html"))


def shown_cells(browser, section):
    """Every matrix cell of a database's section: id, text, and its row and column headers."""
    return browser.evaluate(
        "[...document.querySelectorAll('#%s td.cell')].map(td => { const tr = td.parentElement;"
        " const table = tr.closest('table'); const j = [...tr.children].indexOf(td);"
        " return {id: Number(td.dataset.cell), text: td.querySelector('.dem').textContent,"
        " row: tr.querySelector('th').textContent, column: table.querySelector('thead tr').children[j].textContent}; })"
        % section)


def check_matrix(browser, section, db, expected_text):
    """The section shows each cell of `db` once, under its B and h, with the text expected_text(cell)."""
    con = sqlite3.connect(db)
    cells = con.execute("SELECT cell_id, B, h, status, f_crit FROM cells ORDER BY cell_id").fetchall()
    shown = {c["id"]: c for c in shown_cells(browser, section)}
    check(sorted(shown) == [c[0] for c in cells],
          "%s: the page shows cells %s, the database holds %s" % (db, sorted(shown), [c[0] for c in cells]))
    for cell_id, B, h, status, f_crit in cells:
        c = shown[cell_id]
        check(c["row"] == "B = %g" % B and c["column"] == "h = %g" % h,
              "%s: cell %d (B %g, h %g) is shown under %r, %r" % (db, cell_id, B, h, c["row"], c["column"]))
        want = expected_text(con, cell_id, status, f_crit)
        check(c["text"] == want, "%s: cell %d shows %r, the database holds %r" % (db, cell_id, c["text"], want))
    return len(cells)


def fcrit_text(con, cell_id, status, f_crit):
    return f_crit if status == "done" else "..."


def check_click(browser, section, index, db, cell_id):
    """A click on the cell opens its panel with its runs, as stored, and its drawn charts."""
    browser.click("#%s td.cell[data-cell='%d']" % (section, cell_id))
    deadline = time.time() + 10
    while browser.evaluate("document.getElementById('detail-%d').dataset.cell" % index) != str(cell_id):
        check(time.time() < deadline, "%s: a click on cell %d opened no panel" % (db, cell_id))
        time.sleep(0.05)
    # The columns f, Gamma, v (mm/s), cycles, seed, class.
    cols = browser.evaluate(
        "[...document.querySelectorAll('#detail-%d tr.run')].map(tr => [...tr.children].slice(0, 6).map(td => td.textContent))"
        % index)
    rows = [[c[0], c[4], c[5]] for c in cols]
    con = sqlite3.connect(db)
    records = list(con.execute(
        "SELECT f, seed, flow, gamma, peak_speed, cycles FROM runs WHERE cell_id = ? ORDER BY f, seed",
        (cell_id,)))
    stored = [["%g" % f, str(seed), flow] for f, seed, flow, _, _, _ in records]
    check(rows == stored, "%s: cell %d's panel lists %d runs %s..., the database %d %s..."
          % (db, cell_id, len(rows), rows[:3], len(stored), stored[:3]))
    for c, (_, _, _, gamma, speed, cycles) in zip(cols, records):
        shown = [float(c[1]), float(c[2]), float(c[3])]
        check(abs(shown[0] - gamma) < 6e-4 and abs(shown[1] - 1e3 * speed) < 6e-4
              and abs(shown[2] - cycles) < 0.06,
              "%s: cell %d's panel shows Gamma, v, cycles %s, the database %s"
              % (db, cell_id, c[1:4], (gamma, 1e3 * speed, cycles)))
    if stored:
        drawn = browser.evaluate(
            "[...document.querySelectorAll('#detail-%d canvas')].map(c => { const ch = Chart.getChart(c);"
            " return ch ? ch.data.datasets.reduce((n, d) => n + d.data.length, 0) : -1; })" % index)
        # Statistical and probability cells add their first-break curves.
        definition = json.loads(con.execute("SELECT definition FROM sweep").fetchone()[0])
        timed = definition.get("mode") == "probability" or (
            definition.get("mode") == "fcrit" and definition.get("fcrit", {}).get("method") == "statistical")
        counted = con.execute("SELECT COUNT(*) FROM runs WHERE cell_id = ? AND status = 'ok'",
                              (cell_id,)).fetchone()[0]
        charts = 3 if timed and counted > 0 else 2
        check(len(drawn) == charts and min(drawn) > 0,
              "%s: cell %d's %d charts drew %s points" % (db, cell_id, charts, drawn))
    return len(stored)


def empty_copy(source, target):
    """A copy of a database as a sweep leaves it before its first run finishes."""
    shutil.copy(source, target)
    con = sqlite3.connect(target)
    con.executescript("DELETE FROM curves; DELETE FROM runs; DELETE FROM fit_curves;"
                      " UPDATE cells SET status = 'pending', kind = NULL, f_crit = NULL, finished_at = NULL;")
    con.commit()


def half_copy(source, target):
    """A copy whose later half of the cells is unsettled, with some of their runs done."""
    shutil.copy(source, target)
    con = sqlite3.connect(target)
    n = con.execute("SELECT COUNT(*) FROM cells").fetchone()[0]
    con.executescript(
        "UPDATE cells SET status = 'pending', kind = NULL, f_crit = NULL, finished_at = NULL, estimate = NULL,"
        " ci_lo = NULL, ci_hi = NULL, p_edge = NULL, p_edge_lo = NULL, p_edge_hi = NULL WHERE cell_id >= %d;"
        " DELETE FROM fit_curves WHERE cell_id >= %d;"
        " DELETE FROM curves WHERE run_id IN (SELECT run_id FROM runs WHERE cell_id >= %d AND seed %% 2 = 0);"
        " DELETE FROM runs WHERE cell_id >= %d AND seed %% 2 = 0;" % (n // 2, n // 2, n // 2, n // 2))
    con.commit()
    return n - n // 2


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 2
    hopperflow, source, work = sys.argv[1:]
    executable = next((shutil.which(b) for b in BROWSERS if shutil.which(b)), None)
    if not executable:
        skip("no headless Chromium (apt-get install chromium-headless-shell; ./tools/test does)")
    os.makedirs(work, exist_ok=True)
    results = os.path.join(source, "results")
    statistical = os.path.join(results, "table4-2d.sqlite")
    probability = os.path.join(results, "fig11-3d.sqlite")
    bisection = os.path.join(results, "table4-2d-bisection.sqlite")
    empty = os.path.join(work, "empty.sqlite")
    half = os.path.join(work, "half.sqlite")
    empty_copy(bisection, empty)
    pending = half_copy(statistical, half)

    profile = tempfile.mkdtemp(prefix="hopperflow-chromium-")
    browser = Browser(executable, profile)
    try:
        # 1. Three committed databases side by side.
        url = report(hopperflow, os.path.join(work, "full"), "--db", statistical, probability, bisection)
        browser.open(url)
        names = browser.evaluate("[...document.querySelectorAll('section.database')].map(s => s.dataset.name)")
        stored = [sqlite3.connect(d).execute("SELECT name FROM sweep").fetchone()[0]
                  for d in (statistical, probability, bisection)]
        check(names == stored, "sections %s, the databases' sweeps %s" % (names, stored))
        n = check_matrix(browser, "db-0", statistical, fcrit_text)
        prob_con = sqlite3.connect(probability)
        shown = {c["id"]: c["text"] for c in shown_cells(browser, "db-1")}
        for cell_id, in prob_con.execute("SELECT cell_id FROM cells"):
            k, m = prob_con.execute("SELECT SUM(flow = 'total'), COUNT(*) FROM runs WHERE cell_id = ? AND status = 'ok'",
                                    (cell_id,)).fetchone()
            check(" %d/%d;" % (k, m) in shown.get(cell_id, ""), "fig11-3d cell %d shows %r, runs say %d/%d"
                  % (cell_id, shown.get(cell_id), k, m))
        check_matrix(browser, "db-2", bisection, fcrit_text)
        runs = check_click(browser, "db-0", 0, statistical, 7)
        check_click(browser, "db-1", 1, probability, 2)
        check(browser.evaluate("!!document.querySelector('#db-0 details.definition pre')"), "no definition shown")
        problems = browser.problems()
        check(not problems, "full report: " + "; ".join(problems))
        browser.screenshot(os.path.join(work, "report.png"))
        print("full report: %d cells of table4-2d as stored; cell 7's %d runs listed and drawn; screenshot %s"
              % (n, runs, os.path.join(work, "report.png")))

        # 2. An empty database: every cell pending, a click says no run is stored.
        url = report(hopperflow, os.path.join(work, "empty"), "--db", empty)
        browser.open(url)
        check_matrix(browser, "db-0", empty, fcrit_text)
        check(check_click(browser, "db-0", 0, empty, 0) == 0, "the empty database has runs")
        text = browser.evaluate("document.getElementById('detail-0').textContent")
        check("No run of this cell is stored yet." in text, "empty cell panel says " + repr(text[:200]))
        check("0 of 20 cells settled; 0 runs" in browser.evaluate("document.querySelector('.progress').textContent"),
              "empty database's progress line")
        problems = browser.problems()
        check(not problems, "empty report: " + "; ".join(problems))
        browser.screenshot(os.path.join(work, "report-empty.png"))

        # 3. A half-finished database that a sweep holds: pending cells, the running badge, reload.
        with open(half + ".lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            url = report(hopperflow, os.path.join(work, "half"), "--db", half, "--refresh", "600")
        browser.open(url)
        check_matrix(browser, "db-0", half, fcrit_text)
        check(browser.evaluate("document.querySelector('#db-0 .badge').textContent") == "a sweep is writing it now",
              "no running badge on the locked database")
        check(browser.evaluate("document.querySelector('meta[http-equiv=refresh]').content") == "600", "no reload")
        summary = browser.evaluate("document.querySelector('#db-0 .pending-list summary').textContent")
        check(summary == "%d cells pending" % pending, "pending list says %r, %d pending" % (summary, pending))
        check_click(browser, "db-0", 0, half, 19)  # pending, with half of its runs
        problems = browser.problems()
        check(not problems, "half-finished report: " + "; ".join(problems))
        browser.screenshot(os.path.join(work, "report-half.png"))

        # 4. A shard's database: the other shards' cells are pending, and a click on one says so.
        shard = os.path.join(work, "shard.sqlite")
        for leftover in (shard, shard + "-wal", shard + "-shm"):
            if os.path.exists(leftover):
                os.remove(leftover)
        made = subprocess.run([hopperflow, "sweep", os.path.join(source, "tests/data/sweeps/tiny.json"),
                               "--shard", "0/3", "--db", shard, "--quiet"], capture_output=True, text=True)
        check(made.returncode == 0, "the shard sweep failed: " + made.stderr)
        browser.open(report(hopperflow, os.path.join(work, "shard"), "--db", shard))
        held = {row[0] for row in sqlite3.connect(shard).execute("SELECT cell_id FROM cells")}
        others = [c["id"] for c in shown_cells(browser, "db-0") if c["id"] not in held]
        check(len(held) == 2 and len(others) == 4, "shard 0/3 of 6 cells holds %s" % sorted(held))
        browser.click("#db-0 td.cell[data-cell='%d']" % others[0])
        text = browser.evaluate("document.getElementById('detail-0').textContent")
        check("another shard holds it" in text, "a click on another shard's cell shows %r" % text[:120])
        check_click(browser, "db-0", 0, shard, min(held))
        problems = browser.problems()
        check(not problems, "shard report: " + "; ".join(problems))
    except Failure as e:
        print("FAILED: " + str(e))
        return 1
    finally:
        browser.close()
        shutil.rmtree(profile, ignore_errors=True)
    print("report browser test: 4 pages, no console error, no request left the files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
