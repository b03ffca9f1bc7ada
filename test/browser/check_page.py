#!/usr/bin/env python3
"""Opens a gaitlab replay page in headless Chromium, as a person would, and checks it.

Drives Debian's chromium over the DevTools protocol on a pipe (--remote-debugging-pipe: no port,
no network, no extra packages) and fails on:
  - any console error, uncaught exception, browser log error, failed request, or any request
    other than the page itself and data: URLs (the page must work offline);
  - a scene whose link objects are not exactly the URDF's links (names read here from the URDF);
  - a play-through at 4x that does not reach the end;
  - screenshots at the first and last frame that are blank, or that do not differ where the
    robot was and went (its screen boxes, projected by the page's own camera).
Prints the page size, the time from navigation until the page had drawn its first frame (in a
browser already running: its GPU process is started first), and what it checked.
Exit 77 (ctest: skipped) when no Chromium is installed.
"""
import argparse
import base64
import fcntl
import json
import os
import select
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import zlib


class Browser:
    """Chromium with the DevTools protocol on fds 3 (commands in) and 4 (replies out)."""

    def __init__(self, exe):
        to_r, self.w = os.pipe()
        self.r, from_w = os.pipe()
        to_r = fcntl.fcntl(to_r, fcntl.F_DUPFD, 10)
        from_w = fcntl.fcntl(from_w, fcntl.F_DUPFD, 10)
        self.profile = tempfile.mkdtemp(prefix="gaitlab-chromium-")

        def child():
            os.dup2(to_r, 3)
            os.dup2(from_w, 4)

        args = [exe, "--headless=new", "--remote-debugging-pipe", "--no-first-run", "--no-default-browser-check",
                "--disable-extensions", "--disable-background-networking", "--disable-component-update",
                "--user-data-dir=" + self.profile, "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
                "--window-size=1280,800", "--hide-scrollbars", "--force-device-scale-factor=1"]
        if os.geteuid() == 0:
            args.append("--no-sandbox")
        self.log = open(os.path.join(self.profile, "stderr.log"), "w")
        self.proc = subprocess.Popen(args + ["about:blank"], pass_fds=(3, 4, to_r, from_w), preexec_fn=child,
                                     stdout=subprocess.DEVNULL, stderr=self.log)
        os.close(to_r)
        os.close(from_w)
        self.buf = b""
        self.next_id = 0
        self.events = []

    def send(self, method, params=None, session=None, timeout=60):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.w, json.dumps(msg).encode() + b"\0")
        end = time.time() + timeout
        while True:
            for m in self.receive(end - time.time()):
                if m.get("id") == self.next_id:
                    if "error" in m:
                        raise RuntimeError(f"{method}: {m['error']}")
                    return m.get("result", {})
                self.events.append(m)

    def receive(self, timeout):
        out = []
        while not out:
            if timeout <= 0:
                raise TimeoutError("no answer from Chromium")
            ready, _, _ = select.select([self.r], [], [], timeout)
            if not ready:
                raise TimeoutError("no answer from Chromium")
            chunk = os.read(self.r, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium exited (its log: %s)" % self.log.name)
            self.buf += chunk
            while b"\0" in self.buf:
                m, self.buf = self.buf.split(b"\0", 1)
                out.append(json.loads(m))
        return out

    def pump(self, seconds):
        try:
            self.events.extend(self.receive(seconds))
        except TimeoutError:
            pass

    def close(self):
        self.proc.kill()
        self.proc.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


def decode_png(data):
    """8-bit RGB/RGBA PNG -> (width, height, channels, bytes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and color in (2, 6) and interlace == 0, "unexpected PNG format"
            ch = 4 if color == 6 else 3
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * ch
    out = bytearray(h * stride)
    prev = bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(ch, stride):
                line[i] = (line[i] + line[i - ch]) & 255
        elif f == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif f == 3:
            for i in range(stride):
                left = line[i - ch] if i >= ch else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif f == 4:
            for i in range(stride):
                a = line[i - ch] if i >= ch else 0
                b = prev[i]
                c = prev[i - ch] if i >= ch else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out[y * stride:(y + 1) * stride] = line
        prev = line
    return w, h, ch, bytes(out)


def gray(img, x, y):
    w, _, ch, px = img
    o = (y * w + x) * ch
    return (px[o] * 299 + px[o + 1] * 587 + px[o + 2] * 114) // 1000


def region_stats(img, box, other=None, step=2):
    """Standard deviation of grey inside box, and the mean |difference| to `other` there."""
    w, h = img[0], img[1]
    x0, y0 = max(0, int(box[0])), max(0, int(box[1]))
    x1, y1 = min(w - 1, int(box[2])), min(h - 1, int(box[3]))
    vals, diff = [], []
    for y in range(y0, y1 + 1, step):
        for x in range(x0, x1 + 1, step):
            g = gray(img, x, y)
            vals.append(g)
            if other is not None:
                diff.append(abs(g - gray(other, x, y)))
    if not vals:
        return 0.0, 0.0
    mean = sum(vals) / len(vals)
    sd = (sum((v - mean) ** 2 for v in vals) / len(vals)) ** 0.5
    return sd, (sum(diff) / len(diff) if diff else 0.0)


def urdf_links(path):
    return sorted(l.get("name") for l in ET.parse(path).getroot().findall("link"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("page")
    ap.add_argument("--urdf", required=True, help="the robot's URDF: the scene must hold one object per link")
    ap.add_argument("--shots", help="folder for first.png and last.png")
    ap.add_argument("--meshes", type=int, help="mesh shapes the scene must draw, each with vertices")
    ap.add_argument("--max-mb", type=float, default=5.0, help="largest page size accepted")
    args = ap.parse_args()

    exe = os.environ.get("CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        print("SKIP: Chromium not installed (Debian package chromium; scripts/setup.sh installs it)")
        return 77
    size_mb = os.path.getsize(args.page) / 1e6
    failures = []
    if size_mb > args.max_mb:
        failures.append(f"page is {size_mb:.2f} MB > {args.max_mb} MB")

    url = "file://" + os.path.abspath(args.page)
    b = Browser(exe)
    try:
        target = b.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        s = b.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            b.send(domain + ".enable", session=s)

        def js(expr, timeout=60):
            r = b.send("Runtime.evaluate", {"expression": expr, "returnByValue": True, "awaitPromise": True},
                       session=s, timeout=timeout)
            if "exceptionDetails" in r:
                raise RuntimeError(f"{expr}: {r['exceptionDetails'].get('text')} "
                                   f"{r['exceptionDetails'].get('exception', {}).get('description', '')}")
            return r["result"].get("value")

        def shot(name):
            png = base64.b64decode(b.send("Page.captureScreenshot", {"format": "png"}, session=s)["data"])
            if args.shots:
                os.makedirs(args.shots, exist_ok=True)
                with open(os.path.join(args.shots, name), "wb") as f:
                    f.write(png)
            return decode_png(png)

        # As in a browser that is already open: its GPU process (here SwiftShader) is up before the
        # page loads, so that "ready" times the page, not Chromium's start.
        js("!!document.createElement('canvas').getContext('webgl')")
        b.send("Page.navigate", {"url": url}, session=s)
        end = time.time() + 60
        while not js("!!(window.gaitlab && window.gaitlab.ready)"):
            if time.time() > end:
                raise TimeoutError("the page never became ready")
            b.pump(0.2)
        load_ms = js("gaitlab.loadMs")
        names = js("gaitlab.linkNames()")
        expected = urdf_links(args.urdf)
        if sorted(names) != expected:
            failures.append(f"scene link objects {sorted(names)} != URDF links {expected}")
        meshes = js("gaitlab.meshShapes()")
        if args.meshes is not None and (len(meshes) != args.meshes or not all(n > 0 for n in meshes)):
            failures.append(f"mesh shapes drawn {meshes} (vertices each), expected {args.meshes} with vertices")
        t0, duration = js("gaitlab.t0"), js("gaitlab.duration")

        js("gaitlab.viewWhole(); gaitlab.seek(gaitlab.t0); true")
        b.pump(0.5)
        first = shot("first.png")
        box_first = js("gaitlab.screenBox()")
        js("gaitlab.setRate(4); gaitlab.play(); true")
        end = time.time() + duration / 4 + 60
        while not js("gaitlab.ended()"):
            if time.time() > end:
                raise TimeoutError(f"play did not reach the end (t = {js('gaitlab.time()')})")
            b.pump(0.25)
        t_end = js("gaitlab.time()")
        if abs(t_end - (t0 + duration)) > 1e-6:
            failures.append(f"play stopped at t = {t_end}, not at the end {t0 + duration}")
        b.pump(0.3)
        last = shot("last.png")
        box_last = js("gaitlab.screenBox()")
        frames = js("gaitlab.framesDrawn()")

        # The default view (the camera following the trunk) half-way, for people to look at.
        js("gaitlab.setFollow(true); gaitlab.seek(gaitlab.t0 + gaitlab.duration / 2); gaitlab.resetCamera(); true")
        b.pump(0.3)
        shot("follow.png")

        full = [0, 0, first[0] - 1, first[1] - 1]
        for name, img in (("first", first), ("last", last)):
            sd, _ = region_stats(img, full, step=4)
            if sd < 5:
                failures.append(f"{name} screenshot is blank (grey sd {sd:.1f})")
        _, d_first = region_stats(first, box_first, last)
        _, d_last = region_stats(last, box_last, first)
        moved = ((box_last[0] + box_last[2]) / 2 - (box_first[0] + box_first[2]) / 2,
                 (box_last[1] + box_last[3]) / 2 - (box_first[1] + box_first[3]) / 2)
        if d_first < 8 or d_last < 8:
            failures.append(f"first and last frames hardly differ where the robot was ({d_first:.1f}) "
                            f"and went ({d_last:.1f}) (mean |grey difference|, need >= 8)")
        errors = []
        for e in b.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                errors.append("console." + p["type"] + ": " + " ".join(str(a.get("value", a.get("description")))
                                                                   for a in p.get("args", [])))
            elif m == "Runtime.exceptionThrown":
                errors.append("exception: " + p["exceptionDetails"].get("exception", {}).get(
                    "description", p["exceptionDetails"].get("text", "")))
            elif m == "Log.entryAdded" and p["entry"].get("level") == "error":
                errors.append("log: " + p["entry"].get("text", ""))
            elif m == "Network.loadingFailed":
                errors.append("failed request: " + p.get("errorText", ""))
            elif m == "Network.requestWillBeSent":
                u = p["request"]["url"]
                if u != url and not u.startswith("data:"):
                    errors.append("request for " + u)
        failures += errors
        print(f"page {args.page}: {size_mb:.2f} MB, ready in {load_ms:.0f} ms, {len(names)} link objects "
              f"(URDF {len(expected)}), {len(meshes)} meshes, played {t0:.2f}..{t_end:.2f} s at 4x in {frames} frames, "
              f"robot moved ({moved[0]:.0f}, {moved[1]:.0f}) px on screen, difference {d_first:.1f} / {d_last:.1f}, "
              f"{len(errors)} console errors or requests")
    finally:
        b.close()
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
