"""The HTML report in a real browser: headless Chromium opens results/report.html from
disk, and through the DevTools protocol the test walks the single-page app like a reader:
every category, every result's "eye" button; each figure must load as an image (decoded,
non-zero size), the headline table must render with every claim, and the provenance
table must show the code version and config hash. The report is the one of the fault run
(tests/test_faults.py), so the failed cases and their claims must show as not computed.
Skips only when Chromium is absent."""

import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request

import pytest
import websocket  # websocket-client: the DevTools protocol client
import wfutil

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or (
    "/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None)

pytestmark = [
    pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt-get install chromium)"),
    pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed"),
]

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]


class Chromium:
    """A headless Chromium with a fresh profile, driven over the DevTools protocol."""

    def __init__(self):
        self.profile = tempfile.mkdtemp(prefix="chromium-profile-")
        self.proc = subprocess.Popen([CHROMIUM, *FLAGS, f"--user-data-dir={self.profile}",
                                      "--remote-debugging-port=0", "about:blank"],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = os.path.join(self.profile, "DevToolsActivePort")
        t0 = time.time()
        while not (os.path.exists(port_file) and open(port_file).read().strip()):
            assert self.proc.poll() is None, "chromium exited"
            assert time.time() - t0 < 60, "chromium did not open its DevTools port"
            time.sleep(0.05)
        port = int(open(port_file).read().split()[0])
        targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=30))
        page = next(t for t in targets if t["type"] == "page")
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=60, suppress_origin=True)
        self.n = 0
        self.events = []

    def call(self, method, **params):
        self.n += 1
        self.ws.send(json.dumps({"id": self.n, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.n:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def wait_event(self, name, timeout=60):
        t0 = time.time()
        while time.time() - t0 < timeout:
            for i, msg in enumerate(self.events):
                if msg.get("method") == name:
                    return self.events.pop(i)
            self.events.append(json.loads(self.ws.recv()))
        raise TimeoutError(name)

    def js(self, expr, context=None):
        params = {"expression": expr, "awaitPromise": True, "returnByValue": True}
        if context is not None:
            params["contextId"] = context
        r = self.call("Runtime.evaluate", **params)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expr[:80]}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def until(self, expr, timeout=30):
        t0 = time.time()
        while time.time() - t0 < timeout:
            value = self.js(expr)
            if value:
                return value
            time.sleep(0.05)
        raise TimeoutError(expr)

    def frame_js(self, expr, name):
        """Evaluate in the child frame that shows the file ``name`` (the report shows HTML
        results in an iframe)."""
        tree = self.call("Page.getFrameTree")["frameTree"]
        frames = [f["frame"] for f in tree.get("childFrames", []) if f"filename={name};" in f["frame"].get("url", "")]
        assert frames, f"no iframe shown for {name}"
        world = self.call("Page.createIsolatedWorld", frameId=frames[-1]["id"])
        return self.js(expr, context=world["executionContextId"])

    def frame_until(self, expr, name, timeout=30):
        """Poll `expr` in the frame showing `name` until it is truthy: an iframe element exists
        before its document has loaded, so one evaluation can see an empty page."""
        t0 = time.time()
        while True:
            try:
                value = self.frame_js(expr, name)
            except (AssertionError, RuntimeError):  # the frame not attached yet, or navigating
                value = None
            if value:
                return value
            if time.time() - t0 > timeout:
                raise TimeoutError(f"{name}: {expr}")
            time.sleep(0.05)

    def close(self):
        try:
            self.ws.close()
        finally:
            self.proc.terminate()
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
            shutil.rmtree(self.profile, ignore_errors=True)


CLICK = """(t) => { const el = [...document.querySelectorAll('a, button')]
  .find(e => e.innerText && e.innerText.trim() === t); if (!el) return false; el.click(); return true; }"""
EYE = """(f) => { const td = [...document.querySelectorAll('td')].find(e => e.innerText.trim() === f);
  if (!td) return false; td.parentElement.querySelector('a[iconname=eye]').click(); return true; }"""
IMAGE = """(name) => { const im = [...document.querySelectorAll('img')]
  .find(i => (i.src || '').includes('filename=' + name + ';'));
  return im && im.complete && im.naturalWidth > 100 && im.naturalHeight > 100 ? [im.naturalWidth, im.naturalHeight] : null; }"""


@pytest.fixture(scope="module")
def report(faults_run):
    d, _ = faults_run
    return d / "results" / "report.html"


def open_category(b, category, subcategory=None):
    if not b.js(f"({CLICK})({json.dumps(category)})"):
        assert b.js(f"({CLICK})('Results')")
        assert b.until(f"({CLICK})({json.dumps(category)})")
    b.until(f"[...document.querySelectorAll('nav')].some(n => n.innerText.includes({json.dumps(category)}))")
    if subcategory is not None:  # a category with subcategories (a reading's) lists them first
        b.until(f"({CLICK})({json.dumps(subcategory)})")


def test_report_in_chromium(report):
    b = Chromium()
    try:
        b.call("Page.enable")
        b.call("Page.navigate", url=report.resolve().as_uri())
        b.wait_event("Page.loadEventFired")
        b.until("typeof results === 'object' && document.querySelector('nav') !== null")
        entries = b.js("Object.keys(results)")
        figures = [e for e in entries if e.startswith("results/readings/physical/figures/") and e.endswith(".png")]
        assert len(figures) == len(wfutil.SMALL_FIGURES), entries
        # the app's own index: category -> subcategory -> files
        categories = b.js("categories")
        by_file = {f: (cat, sub) for cat, subs in categories.items() for sub, files in subs.items() for f in files}
        assert "0 Headline" in categories and set(figures) <= set(by_file), categories
        assert "Reading physical" in categories, categories  # one category per reading

        loaded = {}
        for fig in figures:
            open_category(b, *by_file[fig])
            assert b.until(f"({EYE})({json.dumps(fig)})"), fig
            loaded[fig] = b.until(f"({IMAGE})({json.dumps(os.path.basename(fig))})")
        assert len(loaded) == len(figures)

        open_category(b, "0 Headline")
        assert b.until(f"({EYE})('results/tables/headline.html')")
        rows = b.frame_until("(() => { const r = [...document.querySelectorAll('table tr')].map(r => r.innerText);"
                             " return r.length > 1 ? r : null; })()", "headline.html")
        ids = {r.split("\t")[0] for r in rows[1:]}
        assert {"P1", "M1", "S1a", "S2a", "S3a", "A1", "E1"} <= ids, ids
        assert any("not computed" in r for r in rows)  # the failed cases' claims
        assert any("verdict" in r for r in rows[:2]) and "physical" in rows[0]  # a column group per reading

        provenance = "results/readings/physical/tables/provenance.html"
        open_category(b, *by_file[provenance])
        assert b.until(f"({EYE})({json.dumps(provenance)})")
        text = b.frame_until("document.body && document.body.innerText.includes('config hash') && document.body.innerText",
                             "provenance.html")
        assert "config hash" in text and "workflow code version" in text
        for case in wfutil.FAULTS:
            assert case in text
        assert "not computed" in text
    finally:
        b.close()
    (report.parent / "browser-check.json").write_text(json.dumps({"figures": loaded, "headline_rows": len(rows)}))


def test_reproduction_document_in_chromium(clean_run, tmp_path):
    """results/reproduction.html, copied alone into another folder (it must need no other file),
    opened from disk: every image decodes, every claim of the registry has its section with the
    paper's sentences and a row per reading, every row not reproduced names an outcome and a
    cause, and nothing on the page points outside it."""
    from geldp.study import claims as C

    page = tmp_path / "elsewhere" / "reproduction.html"
    page.parent.mkdir()
    shutil.copy(clean_run / "results" / "reproduction.html", page)
    b = Chromium()
    try:
        b.call("Page.enable")
        b.call("Page.navigate", url=page.resolve().as_uri())
        b.wait_event("Page.loadEventFired")
        images = b.until("(() => { const ims = [...document.images]; return ims.length && ims.every(i => i.complete) ? "
                         "ims.map(i => [i.naturalWidth, i.naturalHeight, i.src.slice(0, 22)]) : null; })()")
        assert images and all(w > 100 and h > 100 and src.startswith("data:image/png") for w, h, src in images), images
        outside = b.js("[...document.querySelectorAll('[src],[href]')].map(e => e.getAttribute('src') || "
                       "e.getAttribute('href')).filter(u => !u.startsWith('data:') && !u.startsWith('#'))")
        assert outside == [], outside
        sections = b.js("[...document.querySelectorAll('section.claim')].map(s => s.id)")
        assert sections == [f"claim-{c}" for c in C.PAPER_ORDER], sections
        quotes = b.js("document.querySelectorAll('section.claim blockquote').length")
        assert quotes == sum(len(c.quotes) for c in C.CLAIMS.values())
        rows = b.js("[...document.querySelectorAll('table.claim-rows tr[id]')].map(r => "
                    "[...r.cells].map(c => c.innerText))")
        assert rows and all(len(r) == 6 for r in rows)
        misses = [r for r in rows if r[2] in ("differs", "absent")]
        assert misses and all(r[4].strip() and r[4] != "-" for r in misses), misses  # every miss has a cause
        assert all("from: results/readings/" in r[5] for r in rows)  # every number names its file
    finally:
        b.close()
