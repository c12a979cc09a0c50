"""Headless Chromium for Meshcat pages: screenshots and a loaded-scene report.

Plain subprocess calls to the ``chromium`` command line, no browser-driver
package. Chromium draws WebGL in software (SwiftShader) here, so a GPU is not
needed; a Meshcat ``StaticHtml`` page (2.2 MB) takes 1–2 s.

``meshcat_scene_report`` is the check that a page's scene loaded: it runs the
page with a small script appended that walks Meshcat's own scene tree once the
page has run, and returns what the browser holds (paths, object types,
positions, animation tracks), not just the pixels.
"""

import json
import os
import pathlib
import re
import shutil
import subprocess
import tempfile
from html import unescape

_CANDIDATES = ("/usr/lib/chromium/chromium", "chromium", "chromium-browser")

_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
    "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync",
)

# Appended to a copy of the page. Every 100 ms (of virtual time) it writes, into
# <pre id="drake-vs-scene">, the WebGL version, Meshcat's scene tree and its
# animation clips, and it appends the positions of the watched paths to a
# time series. --dump-dom prints the last version.
_PROBE = r"""
<script>
(function() {
  const watch = %(watch)s;
  const samples = [];
  function walk(node, path, out) {
    for (const [name, child] of Object.entries(node.children || {})) {
      const p = path + "/" + name, o = child.object;
      if (name !== "<object>") out[p] = {visible: o.visible,
          objects: o.children.map(c => c.type), position: o.position.toArray()};
      walk(child, p, out);
    }
    return out;
  }
  function report() {
    const canvas = document.querySelector("#meshcat-pane canvas");
    const gl = canvas ? viewer.renderer.getContext() : null;
    const nodes = walk(viewer.scene_tree, "", {});
    const t = performance.now() / 1000;
    samples.push([t].concat(watch.map(p => nodes[p] ? nodes[p].position : null)));
    const animation = viewer.animator.actions.map(a => ({
      root: a.getRoot().name, duration: a.getClip().duration,
      tracks: a.getClip().tracks.map(k => ({
          name: k.name, times: Array.from(k.times), values: Array.from(k.values)}))}));
    let el = document.getElementById("drake-vs-scene");
    if (!el) {
      el = document.createElement("pre");
      el.id = "drake-vs-scene";
      el.style.display = "none";
      document.body.appendChild(el);
    }
    el.textContent = JSON.stringify({
      webgl: gl ? gl.getParameter(gl.VERSION) : null, nodes: nodes,
      animation: animation, watch: watch, samples: samples});
  }
  setInterval(report, 100);
})();
</script>
"""


def find_chromium():
    """The Chromium executable's path, or None (install: apt-get install chromium)."""
    for candidate in _CANDIDATES:
        path = candidate if os.path.isabs(candidate) else shutil.which(candidate)
        if path and os.access(path, os.X_OK):
            return path
    return None


def _run_chromium(url, args, *, size, virtual_time_ms, timeout_s):
    chromium = find_chromium()
    if chromium is None:
        raise RuntimeError("headless Chromium not found: apt-get install -y chromium")
    with tempfile.TemporaryDirectory(prefix="drake_vs_chromium_") as profile:
        command = [chromium, *_FLAGS, f"--user-data-dir={profile}",
                   f"--window-size={size[0]},{size[1]}",
                   f"--virtual-time-budget={int(virtual_time_ms)}", *args, url]
        try:
            result = subprocess.run(command, capture_output=True, text=True,
                                    timeout=timeout_s, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired as e:
            tail = (e.stderr or b"")[-2000:]
            tail = tail.decode(errors="replace") if isinstance(tail, bytes) else tail
            raise RuntimeError(f"chromium timed out after {timeout_s} s on {url}:\n{tail}")
    if result.returncode != 0:
        raise RuntimeError(f"chromium exited with {result.returncode} on {url}:\n"
                           f"{result.stderr[-2000:]}")
    return result


def _file_url(html_path):
    path = pathlib.Path(html_path).resolve()
    if not path.is_file():
        raise FileNotFoundError(path)
    return path.as_uri()


def screenshot_html(html_path, png_path, *, size=(640, 480), virtual_time_ms=2500,
                    timeout_s=60):
    """Renders ``html_path`` in headless Chromium and saves a PNG of ``size``.

    ``virtual_time_ms`` is how long the page runs (in virtual time, so a recorded
    animation has played for about that long) before the screenshot. Chromium
    draws every frame of that time in software, so the cost grows with both the
    window's pixels and the budget: here 1024×768 for 8 s took 8–53 s, 640×480
    for 2.5 s about 3 s; a slower machine takes many times that.

    Returns:
        ``png_path`` as a pathlib.Path.

    Raises:
        RuntimeError: with the tail of chromium's stderr, if it is missing, fails,
            times out or writes no image.
    """
    png_path = pathlib.Path(png_path).resolve()
    png_path.unlink(missing_ok=True)
    result = _run_chromium(_file_url(html_path), [f"--screenshot={png_path}"],
                           size=size, virtual_time_ms=virtual_time_ms,
                           timeout_s=timeout_s)
    if not png_path.is_file() or png_path.stat().st_size == 0:
        raise RuntimeError(f"chromium wrote no screenshot {png_path}:\n"
                           f"{result.stderr[-2000:]}")
    return png_path


def dump_dom(html_path, *, size=(640, 480), virtual_time_ms=3000, timeout_s=60):
    """The page's DOM (``--dump-dom``) after ``virtual_time_ms`` of virtual time.

    For a Meshcat page it holds ``<canvas data-engine="three.js ...">`` once the
    viewer started; the scene itself lives in JavaScript, see meshcat_scene_report.
    """
    return _run_chromium(_file_url(html_path), ["--dump-dom"], size=size,
                         virtual_time_ms=virtual_time_ms, timeout_s=timeout_s).stdout


def meshcat_scene_report(html_path, *, watch=(), size=(400, 300), virtual_time_ms=3000,
                         timeout_s=60):
    """What a Meshcat page (e.g. ``meshcat.StaticHtml()``) loaded in the browser.

    Args:
        html_path: the page; it is not changed (the probe goes into a copy).
        watch: Meshcat paths (e.g. "/camera/frustum") whose positions are sampled
            every 100 ms of virtual time, to see a recording play.
        size: the window. Small by default: Chromium draws every frame in
            software, and a recording plays while virtual time runs (a 1024×768
            arm recording took 8–53 s here, 400×300 2.4 s). But in a smaller
            window the animation may not advance within the budget (seen at
            640×480: Chromium stopped issuing animation frames after the first):
            to sample ``watch`` positions while it plays, pass 1024×768 (a test
            does).

    Returns:
        A dict with ``webgl`` (the WebGL version string, None without a canvas),
        ``nodes`` ({path: {"visible", "objects" (three.js types, e.g. "Line"),
        "position" (relative to the parent)}}), ``animation`` (one entry per
        animated path: {"root", "duration", "tracks": [{"name" (".position",
        ".quaternion"), "times", "values" (flattened)}]}), and ``samples`` (rows
        [t, position of each watched path], t in seconds of virtual time).

    The samples show that an animation plays, but not on a fixed schedule: the
    page starts it after loading (about 1.2 s of virtual time here) and, on a
    busy machine, frames come seconds apart. Check the clip's keys, not the
    frustum's position at a given time.

    Raises:
        RuntimeError: if Chromium fails or the page never ran the probe (e.g. it
            is not a Meshcat page).
    """
    page = pathlib.Path(html_path).read_text()
    end = page.rfind("</body>")
    if end < 0:
        raise RuntimeError(f"{html_path} has no </body>")
    probe = _PROBE % {"watch": json.dumps(list(watch))}
    with tempfile.TemporaryDirectory(prefix="drake_vs_probe_") as folder:
        probe_page = pathlib.Path(folder) / "page.html"
        probe_page.write_text(page[:end] + probe + page[end:])
        dom = dump_dom(probe_page, size=size, virtual_time_ms=virtual_time_ms,
                       timeout_s=timeout_s)
    found = re.search(r'<pre id="drake-vs-scene"[^>]*>(.*?)</pre>', dom, re.S)
    if found is None:
        raise RuntimeError(f"the Meshcat probe did not run in {html_path}")
    return json.loads(unescape(found.group(1)))
