"""Every report.html under a folder, loaded in headless chromium with the network cut off: no
console errors, no uncaught exceptions, no failed or non-local requests, and every <img> decoded.
Talks the DevTools protocol over --remote-debugging-pipe (NUL-separated JSON on fds 3 and 4), so
it needs only the standard library. Optionally saves a screenshot of the first report.

    report_browser_test.py <folder> [--screenshot out.png] [--chromium path]

Exit 0: all pass; 1: a report failed (each problem printed); 77: chromium is not installed (the
skip code ctest is told about).
"""
import argparse
import base64
import json
import os
import pathlib
import queue
import shutil
import subprocess
import sys
import tempfile
import threading
import time

SKIP = 77
TIMEOUT_S = 30


class Browser:
    def __init__(self, executable):
        self.profile = tempfile.mkdtemp(prefix="vkslam-chromium-")
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()

        def wire_fds():  # the child's fd 3 reads commands, fd 4 writes replies
            a, b = os.dup(to_chrome_r), os.dup(from_chrome_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        args = [executable, "--headless", "--remote-debugging-pipe", "--no-sandbox",
                "--disable-gpu", "--no-first-run", "--no-default-browser-check",
                "--disable-extensions", "--disable-background-networking", "--disable-sync",
                "--disable-component-update", "--disable-default-apps", "--mute-audio",
                "--host-resolver-rules=MAP * ~NOTFOUND", "--user-data-dir=" + self.profile,
                "about:blank"]
        self.process = subprocess.Popen(args, preexec_fn=wire_fds, pass_fds=(3, 4),
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._next_id = 0
        self._replies = {}
        self._events = queue.Queue()
        self._lock = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        buffer = b""
        while True:
            chunk = os.read(self._from_chrome, 1 << 16)
            if not chunk:
                with self._lock:
                    self._replies[None] = "chromium closed the pipe"
                    self._lock.notify_all()
                return
            buffer += chunk
            while b"\0" in buffer:
                raw, buffer = buffer.split(b"\0", 1)
                message = json.loads(raw)
                if "id" in message:
                    with self._lock:
                        self._replies[message["id"]] = message
                        self._lock.notify_all()
                else:
                    self._events.put(message)

    def call(self, method, params=None, session=None):
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + TIMEOUT_S
        with self._lock:
            while self._next_id not in self._replies:
                if None in self._replies:
                    raise RuntimeError(self._replies[None])
                if not self._lock.wait(timeout=deadline - time.monotonic()):
                    raise RuntimeError(method + ": no reply from chromium in %d s" % TIMEOUT_S)
            reply = self._replies.pop(self._next_id)
        if "error" in reply:
            raise RuntimeError(method + ": " + json.dumps(reply["error"]))
        return reply.get("result", {})

    def events(self, until_method, session, timeout_s=TIMEOUT_S):
        """Every event up to and including the first `until_method` of `session`."""
        seen = []
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                event = self._events.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                raise RuntimeError("no %s within %d s" % (until_method, timeout_s))
            seen.append(event)
            if event.get("method") == until_method and event.get("sessionId") == session:
                return seen

    def drain(self):
        seen = []
        while not self._events.empty():
            seen.append(self._events.get())
        return seen

    def close(self):
        try:
            self.call("Browser.close")
        except RuntimeError:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


IMAGE_CHECK = """JSON.stringify(Array.from(document.images).map(i => ({
  alt: i.alt.slice(0, 60), complete: i.complete, width: i.naturalWidth, height: i.naturalHeight})))"""


def problems_in_events(events, session):
    problems = []
    for event in events:
        if event.get("sessionId") != session:
            continue
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            problems.append("uncaught exception: " + details.get("text", "") + " " +
                            json.dumps(details.get("exception", {}).get("description", "")))
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in params["args"])
            problems.append("console.%s: %s" % (params["type"], text))
        elif method == "Log.entryAdded" and params["entry"].get("level") == "error":
            problems.append("console error: " + params["entry"].get("text", ""))
        elif method == "Network.loadingFailed":
            problems.append("request failed: %s (%s)" % (params.get("errorText"),
                                                          params.get("type")))
        elif method == "Network.requestWillBeSent":
            url = params["request"]["url"]
            if not url.startswith(("file:", "data:")):
                problems.append("non-local request: " + url[:120])
    return problems


def check_report(browser, path, screenshot=None):
    target = browser.call("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = browser.call("Target.attachToTarget",
                           {"targetId": target, "flatten": True})["sessionId"]
    for domain in ("Runtime", "Log", "Page", "Network"):
        browser.call(domain + ".enable", session=session)
    browser.call("Emulation.setDeviceMetricsOverride",
                 {"width": 1280, "height": 900, "deviceScaleFactor": 1, "mobile": False},
                 session=session)
    browser.call("Page.navigate", {"url": path.resolve().as_uri()}, session=session)
    events = browser.events("Page.loadEventFired", session)
    images = json.loads(browser.call("Runtime.evaluate",
                                     {"expression": IMAGE_CHECK, "returnByValue": True},
                                     session=session)["result"]["value"])
    title = browser.call("Runtime.evaluate", {"expression": "document.title",
                                              "returnByValue": True},
                         session=session)["result"]["value"]
    time.sleep(0.2)  # late console messages
    events += browser.drain()
    problems = problems_in_events(events, session)
    if not images:
        problems.append("no images")
    for image in images:
        if not image["complete"] or image["width"] == 0 or image["height"] == 0:
            problems.append("image did not load: %r" % image["alt"])
    if screenshot:
        data = browser.call("Page.captureScreenshot", {"format": "png"}, session=session)["data"]
        screenshot.parent.mkdir(parents=True, exist_ok=True)
        screenshot.write_bytes(base64.b64decode(data))
    browser.call("Target.closeTarget", {"targetId": target})
    return title, len(images), problems


def find_chromium(given):
    for candidate in [given, "chromium", "chromium-browser", "google-chrome"]:
        if candidate and shutil.which(candidate):
            return shutil.which(candidate)
    return None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("folder", type=pathlib.Path)
    parser.add_argument("--screenshot", type=pathlib.Path)
    parser.add_argument("--chromium")
    args = parser.parse_args()
    executable = find_chromium(args.chromium)
    if not executable:
        print("SKIPPED: chromium is not installed (Debian package chromium; scripts/bootstrap "
              "installs it)")
        return SKIP
    reports = sorted(args.folder.rglob("report.html"), key=lambda p: (len(p.parts), p))
    if not reports:
        print("no report.html under %s" % args.folder)
        return 1
    browser = Browser(executable)
    failed = 0
    try:
        version = browser.call("Browser.getVersion")["product"]
        for index, report in enumerate(reports):
            shot = args.screenshot if index == 0 else None
            title, images, problems = check_report(browser, report, shot)
            status = "ok" if not problems else "FAILED"
            print("%s: %s (%r, %d images) in %s" % (status, report, title, images, version))
            for problem in problems:
                print("    " + problem)
            failed += bool(problems)
    finally:
        browser.close()
    if args.screenshot:
        print("screenshot: %s" % args.screenshot)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
