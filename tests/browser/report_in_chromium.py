#!/usr/bin/env python3
"""report.html in a real browser: renders a study's report.md with the study's own code, opens the
page in headless Chromium and checks, through the DevTools protocol (--remote-debugging-pipe), that

  - every table of report.md is a <table> of the page, with its rows and columns;
  - every figure of report.md is an <img> that decodes (naturalWidth > 0);
  - the console logs no error (console.error, an uncaught exception, a failed load);
  - the page captured at 1280 px wide is not blank (not one colour) and no table is wider than the
    page or than the column it sits in.

Exit 0 if all hold, 1 (with what failed) if one does not, 2 on bad arguments, 77 (skipped, for
CTest) only when there is no chromium (Debian package chromium).

  report_in_chromium.py --render saunter_report_html --report docs/study/report.md --work DIR
  report_in_chromium.py --html page.html --report report.md --work DIR   (a page made elsewhere)
  report_in_chromium.py ... --self-test   (pages spoilt one way each must fail: the checks can fail)
"""
import argparse
import base64
import io
import json
import os
import pathlib
import re
import select
import shutil
import subprocess
import sys
import tempfile
import time

SKIPPED = 77
WIDTH, HEIGHT = 1280, 1000
DEADLINE_S = 90


def markdown_tables(md):
    """(header cells, delimiter cells, body rows) per pipe table of `md`, outside fenced code."""
    lines, tables, fenced = md.split("\n"), [], False
    delimiter = re.compile(r"^\|?\s*:?-+:?\s*(\|\s*:?-+:?\s*)*\|?\s*$")
    i = 0
    while i < len(lines):
        if lines[i].lstrip().startswith("```"):
            fenced = not fenced
        elif not fenced and i + 1 < len(lines) and "|" in lines[i] and delimiter.match(lines[i + 1]):
            cols = len(split_row(lines[i + 1]))
            rows = 0
            i += 2
            while i < len(lines) and lines[i].strip() and "|" in lines[i]:
                rows += 1
                i += 1
            tables.append({"cols": cols, "rows": rows + 1})
            continue
        i += 1
    return tables


def split_row(line):
    cells = re.split(r"(?<!\\)\|", line.strip())
    if cells and cells[0] == "":
        cells = cells[1:]
    if cells and cells[-1] == "":
        cells = cells[:-1]
    return cells


def markdown_images(md):
    return re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", md)


class Browser:
    """Headless Chromium driven over --remote-debugging-pipe: NUL-terminated JSON on fds 3 and 4."""

    def __init__(self, chromium, profile):
        to_child_r, self.to_child = os.pipe()
        self.from_child, from_child_w = os.pipe()

        def fds_3_and_4():  # in the child: the pipe ends where Chromium expects them
            r, w = os.dup2(to_child_r, 100), os.dup2(from_child_w, 101)
            os.dup2(r, 3)
            os.dup2(w, 4)
            os.close(r)
            os.close(w)

        self.stderr = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe",
             f"--user-data-dir={profile}", "--no-first-run", "--no-default-browser-check",
             "--disable-extensions", "--hide-scrollbars", "--mute-audio", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self.stderr,
            preexec_fn=fds_3_and_4, close_fds=False)
        os.close(to_child_r)
        os.close(from_child_w)
        self.buffer, self.next_id, self.events = b"", 0, []
        self.deadline = time.monotonic() + DEADLINE_S

    def _read_message(self):
        while b"\0" not in self.buffer:
            left = self.deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"chromium did not answer within {DEADLINE_S} s")
            ready, _, _ = select.select([self.from_child], [], [], left)
            if ready:
                chunk = os.read(self.from_child, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed its DevTools pipe:\n" + self.log())
                self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method, session=None, **params):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params}
        if session:
            message["sessionId"] = session
        os.write(self.to_child, json.dumps(message).encode() + b"\0")
        while True:
            m = self._read_message()
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def wait_for(self, method, session):
        for i, m in enumerate(self.events):
            if m.get("method") == method and m.get("sessionId") == session:
                return self.events.pop(i)
        while True:
            m = self._read_message()
            if m.get("method") == method and m.get("sessionId") == session:
                return m
            self.events.append(m)

    def log(self):
        self.stderr.seek(0)
        return self.stderr.read().decode(errors="replace")[-4000:]

    def close(self):
        try:
            self.call("Browser.close")
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self.to_child)
        os.close(self.from_child)


# Runs in the page after load: every image decoded, then what the checks need, as JSON.
MEASURE = """(async () => {
  const images = [...document.images];
  await Promise.all(images.map(i => i.decode().catch(() => null)));
  const page = document.documentElement.clientWidth;
  return JSON.stringify({
    page,
    scrollWidth: document.documentElement.scrollWidth,
    images: images.map(i => ({src: i.getAttribute('src').slice(0, 40), complete: i.complete,
                              width: i.naturalWidth, height: i.naturalHeight})),
    tables: [...document.querySelectorAll('table')].map(t => {
      const r = t.getBoundingClientRect(), column = t.parentElement.getBoundingClientRect();
      return {rows: t.rows.length, cols: [...t.rows].map(row => row.cells.length),
              left: r.left, right: r.right, columnRight: column.right,
              head: t.rows.length ? t.rows[0].cells[0].textContent.trim().slice(0, 40) : ''};
    }),
  });
})()"""


def console_errors(events):
    """The errors the page logged: console.error/assert, uncaught exceptions, the log's errors."""
    found = []
    for m in events:
        p = m.get("params", {})
        if m.get("method") == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            found.append("console." + p["type"] + ": " + " ".join(str(a.get("value", a.get("description", "")))
                                                                  for a in p.get("args", [])))
        elif m.get("method") == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            found.append("exception: " + d.get("exception", {}).get("description", d.get("text", "")))
        elif m.get("method") == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            e = p["entry"]
            found.append(f"log ({e.get('source')}): {e.get('text')} {e.get('url', '')}".strip())
    return found


def open_page(chromium, page, profile):
    """Loads `page` at WIDTH px; returns (the measurements, the screenshot's PNG bytes, errors logged)."""
    b = Browser(chromium, profile)
    try:
        target = b.call("Target.createTarget", url="about:blank")["targetId"]
        s = b.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        for method in ("Runtime.enable", "Log.enable", "Page.enable"):
            b.call(method, session=s)
        b.call("Emulation.setDeviceMetricsOverride", session=s, width=WIDTH, height=HEIGHT,
               deviceScaleFactor=1, mobile=False)
        b.call("Page.navigate", session=s, url=page.resolve().as_uri())
        b.wait_for("Page.loadEventFired", s)
        r = b.call("Runtime.evaluate", session=s, expression=MEASURE, awaitPromise=True, returnByValue=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"the measuring script failed: {r['exceptionDetails']}")
        measured = json.loads(r["result"]["value"])
        shot = base64.b64decode(b.call("Page.captureScreenshot", session=s, format="png")["data"])
        return measured, shot, console_errors(b.events)
    except (RuntimeError, TimeoutError) as e:
        raise RuntimeError(f"{e}\nchromium's stderr (end):\n{b.log()}") from e
    finally:
        b.close()


def screenshot_problems(png):
    from PIL import Image  # python3-pil (a dependency of python3-matplotlib)
    image = Image.open(io.BytesIO(png)).convert("RGB")
    problems = []
    if image.width != WIDTH:
        problems.append(f"the screenshot is {image.width} px wide, not {WIDTH}")
    extrema = image.getextrema()
    if all(lo == hi for lo, hi in extrema):
        problems.append(f"the screenshot is blank: every pixel is {tuple(lo for lo, _ in extrema)}")
    # Not nearly blank either: at 1280 px the top of the report holds a title, text and a table.
    colours = image.convert("L").point(lambda v: 255 if v > 250 else 0).histogram()
    ink = 1 - colours[255] / (image.width * image.height)
    if ink < 0.002:
        problems.append(f"the screenshot is nearly blank: {ink:.4%} of its pixels are not white")
    return problems


def check(md, measured, png, errors):
    problems = []
    expected = markdown_tables(md)
    got = measured["tables"]
    if len(got) != len(expected):
        problems.append(f"report.md has {len(expected)} tables, the page {len(got)} <table>")
    for k, (e, g) in enumerate(zip(expected, got)):
        if g["rows"] != e["rows"] or any(c != e["cols"] for c in g["cols"]):
            problems.append(f"table {k + 1} ('{g['head']}'): report.md has {e['rows']} rows of {e['cols']} "
                            f"cells, the page {g['rows']} rows of {sorted(set(g['cols']))}")
        if g["left"] < 0 or g["right"] > measured["page"] + 0.5:
            problems.append(f"table {k + 1} ('{g['head']}') overflows the {measured['page']} px page: "
                            f"{g['left']:.0f}..{g['right']:.0f} px")
        elif g["right"] > g["columnRight"] + 0.5:
            problems.append(f"table {k + 1} ('{g['head']}') overflows its column: right edge {g['right']:.0f} px, "
                            f"column {g['columnRight']:.0f} px")
    if measured["scrollWidth"] > measured["page"]:
        problems.append(f"the page scrolls sideways: {measured['scrollWidth']} px of {measured['page']}")
    images = markdown_images(md)
    if len(measured["images"]) != len(images):
        problems.append(f"report.md has {len(images)} figures, the page {len(measured['images'])} <img>")
    for i in measured["images"]:
        if not i["complete"] or i["width"] == 0:
            problems.append(f"an image does not decode: {i['src']}...")
        elif not i["src"].startswith("data:image/png;base64,"):
            problems.append(f"an image is not embedded: {i['src']}")
    problems += [f"the console logged an error: {e}" for e in errors]
    return problems + screenshot_problems(png)


# The checker's own test: a page that breaks one check must fail it, with that check's words.
BAD_PAGES = {
    "tables as text": (lambda h: h.replace("<table>", "<div>").replace("</table>", "</div>"), "<table>"),
    "an image that does not decode": (lambda h: h.replace("data:image/png;base64,iVBOR", "data:image/png;base64,AAAA", 1),
                                      "does not decode"),
    "a console error": (lambda h: h.replace("</body>", "<script>console.error('broken')</script></body>"),
                        "console logged an error"),
    "an uncaught exception": (lambda h: h.replace("</body>", "<script>null.x</script></body>"), "exception"),
    "a table wider than the page": (lambda h: h.replace("<table>", "<table style=\"width:3000px\">", 1), "overflows"),
    "a blank page": (lambda h: h.replace("<body>", "<body style=\"visibility:hidden\">"), "blank"),
}


def self_test(chromium, md, page, work):
    """0 if every bad variant of `page` fails the check it breaks (and only the good page passes)."""
    html, failed = page.read_text(encoding="utf-8"), []
    for name, (spoil, words) in BAD_PAGES.items():
        bad = work / (re.sub(r"\W+", "_", name) + ".html")
        bad.write_text(spoil(html), encoding="utf-8")
        if bad.read_text(encoding="utf-8") == html:
            failed.append(f"{name}: the page was not changed")
            continue
        measured, png, errors = open_page(chromium, bad, work / "profile")
        problems = check(md, measured, png, errors)
        if not any(words in p for p in problems):
            failed.append(f"{name}: not caught (problems: {problems})")
        else:
            print(f"caught {name}: {[p for p in problems if words in p][0]}")
    for f in failed:
        print("FAIL:", f)
    return 1 if failed else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--report", required=True, type=pathlib.Path, help="report.md (figures beside it)")
    ap.add_argument("--render", help="saunter_report_html, which renders --report as the study does")
    ap.add_argument("--html", type=pathlib.Path, help="a page made elsewhere, instead of --render")
    ap.add_argument("--work", required=True, type=pathlib.Path, help="a scratch folder (emptied)")
    ap.add_argument("--self-test", action="store_true", help="check that pages spoilt one way each fail")
    a = ap.parse_args()
    if (a.render is None) == (a.html is None):
        ap.error("give one of --render and --html")
    if not a.report.is_file():
        ap.error(f"{a.report} is not a file")
    chromium = os.environ.get("SAUNTER_CHROMIUM") or shutil.which("chromium")
    if not chromium:
        print("skipped: no chromium here (Debian package chromium)")
        return SKIPPED
    shutil.rmtree(a.work, ignore_errors=True)
    a.work.mkdir(parents=True)
    page = a.html
    if a.render:
        page = a.work / "report.html"
        subprocess.run([a.render, str(a.report), str(page)], check=True)
    md = a.report.read_text(encoding="utf-8")
    if a.self_test:
        return self_test(chromium, md, page, a.work)
    start = time.monotonic()
    measured, png, errors = open_page(chromium, page, a.work / "profile")
    (a.work / "screenshot.png").write_bytes(png)
    problems = check(md, measured, png, errors)
    print(f"{page}: {len(measured['tables'])} tables, {len(measured['images'])} images, page {measured['page']} px, "
          f"screenshot {a.work / 'screenshot.png'}; chromium {time.monotonic() - start:.1f} s")
    for p in problems:
        print("FAIL:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
