"""The documentation site needs no network: its formulas render from the site's own files.

The site that tests/test_docs.py builds (once per session) is opened in headless Chromium
(selenium and Debian's chromedriver, as in tests/test_viewer_browser.py) in two ways: served by
a static HTTP server on 127.0.0.1, and as a file:// copy in another directory. The network is
off for the browser: its host resolver resolves no name, and its proxy, which receives every
request that is not for 127.0.0.1 or a file, is a loopback server of this test that answers 403
to all of them (and records them; Chromium's own services knock there too, so the record is
only read by the test that sends a page's request out on purpose). On every page that has a
formula (the conventions page, the notebooks, the API pages that state one):

* the page requests nothing outside the site: Chromium's performance log (DevTools Network
  events) lists every request the page made, and each one is for the site (the served root or
  the copy's directory) and succeeds (a missing MathJax component or font fails it);
* MathJax has typeset every formula: each ``.math`` element Sphinx wrote (inline ``\\(...\\)``
  and display ``\\[...\\]`` from the pages and docstrings, the notebooks' Markdown math and
  their text/latex outputs) holds an ``mjx-container`` and no ``mjx-merror`` (TeX that MathJax
  could not read), no web font failed to load, and the visible text has no ``\\(``, ``\\[`` or
  ``$$`` left;
* every image has loaded (the notebooks' figures are files of the site).

A page made to load a script and an image from other hosts shows that the log and the proxy
both see such requests, and that the checks fail on it. Beside the browser, every built HTML
and CSS file is read for assets (scripts, stylesheets, icons, images, frames, media, ``url()``
and ``@import``) with an absolute address: there must be none.

Skipped only when the ``chromium`` / ``chromedriver`` binaries are absent (CI installs them).
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import json
import re
import shutil
import socketserver
import threading
from collections.abc import Iterator
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest

from test_docs import build_site

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")
needs_browser = pytest.mark.skipif(
    CHROMIUM is None or CHROMEDRIVER is None,
    reason="needs the chromium and chromedriver binaries "
    "(apt-get install chromium chromium-driver)",
)

REQUIRED = ("conventions.html", "notebooks/delta.html", "api/robot.html")
"""Pages that must hold formulas, and so be checked: a page, a notebook, an API page."""
_RAW = ("\\(", "\\[", "$$")
_ABSOLUTE = re.compile(r"^\s*([a-zA-Z][a-zA-Z0-9+.-]*:|//)")
_MATH_CLASS = re.compile(r'class="(?:[^"]* )?math[ "]')
_LOCAL_SCHEMES = ("data:", "blob:", "about:", "javascript:", "#")
_BROWSER_SCHEMES = ("chrome:", "chrome-untrusted:", "chrome-extension:", "devtools:")
"""The browser's own pages (its new-tab page loads before the first navigation)."""


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_site(tmp_path_factory)


def _math_pages(site: Path) -> list[str]:
    """The site's pages (paths relative to its root) that hold a formula."""
    pages = sorted(
        path.relative_to(site).as_posix()
        for path in site.rglob("*.html")
        if _MATH_CLASS.search(path.read_text(encoding="utf-8"))
    )
    missing = [page for page in REQUIRED if page not in pages]
    assert not missing, f"no formula on {missing}: the test would check nothing there"
    return pages


# -- the browser and its refusing proxy ----------------------------------------------------


class _Refuse(socketserver.StreamRequestHandler):
    def handle(self) -> None:
        line = self.rfile.readline(8192).decode("latin-1").strip()
        if line:
            self.server.requests.append(line)  # type: ignore[attr-defined]
        self.wfile.write(
            b"HTTP/1.1 403 Forbidden\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"
        )


class _RefusingProxy(socketserver.ThreadingTCPServer):
    """A proxy on 127.0.0.1 that forwards nothing: it records the first line of each request
    (``CONNECT host:443 HTTP/1.1``, ``GET http://host/path HTTP/1.1``) and answers 403."""

    daemon_threads = True

    def __init__(self) -> None:
        self.requests: list[str] = []
        super().__init__(("127.0.0.1", 0), _Refuse)


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: Any) -> None:
        pass


@contextlib.contextmanager
def _serve(server: socketserver.BaseServer) -> Iterator[None]:
    """``server`` answering in a thread while the block runs; closed after it."""
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)


@pytest.fixture(scope="module")
def proxy() -> Iterator[_RefusingProxy]:
    server = _RefusingProxy()
    with _serve(server):
        yield server


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory, proxy: _RefusingProxy) -> Iterator[Any]:
    """Headless Chromium whose only way out is the refusing proxy, with its performance log."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in (
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-default-apps",
        "--disable-extensions",
        "--no-first-run",
        "--disable-dev-shm-usage",
        "--window-size=1200,900",
        # the network off: every request but those for loopback goes to the refusing proxy
        # (Chromium never sends 127.0.0.1 through a proxy), and no host name resolves
        f"--proxy-server=http://127.0.0.1:{proxy.server_address[1]}",
        "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
        f"--user-data-dir={tmp_path_factory.mktemp('chromium-docs-profile')}",
    ):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"performance": "ALL"})
    driver = webdriver.Chrome(options=options, service=Service(executable_path=str(CHROMEDRIVER)))
    driver.set_page_load_timeout(60)
    driver.set_script_timeout(60)
    try:
        yield driver
    finally:
        driver.quit()


def _requests(driver: Any) -> list[tuple[str, str | None]]:
    """(URL, failure) of every request since the last call, from the performance log; the
    failure is None, ``HTTP <status>`` for a status >= 400, or Chromium's error text."""
    urls: dict[str, list[str]] = {}
    failed: dict[str, str] = {}
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        method, params = message.get("method"), message.get("params", {})
        if method == "Network.requestWillBeSent":  # a redirect is one more URL of the same id
            urls.setdefault(params["requestId"], []).append(params["request"]["url"])
        elif method == "Network.responseReceived":
            status = params["response"].get("status", 0)
            if status >= 400:
                failed[params["requestId"]] = f"HTTP {status}"
        elif method == "Network.loadingFailed":
            failed[params["requestId"]] = params.get("blockedReason") or params["errorText"]
    return [(url, failed.get(rid)) for rid, chain in urls.items() for url in chain]


_STATE = """
const done = arguments[arguments.length - 1];
const report = () => {
  const maths = [...document.querySelectorAll('.math')];
  done({
    formulas: maths.length,
    typeset: maths.filter((m) => m.querySelector('mjx-container')).length,
    errors: [...document.querySelectorAll('mjx-merror')].map(
      (e) => e.getAttribute('data-mjx-error') || e.textContent),
    text: document.body.innerText,
    images: [...document.images].filter((i) => !(i.complete && i.naturalWidth > 0))
      .map((i) => i.getAttribute('src')),
    fonts: [...document.fonts].filter((f) => f.status === 'error').map((f) => f.family),
    mathjax: Boolean(window.MathJax && window.MathJax.startup),
  });
};
const mj = window.MathJax;
if (mj && mj.startup && mj.startup.promise) {
  mj.startup.promise.then(() => document.fonts.ready)
    .then(report, (e) => done({failed: String(e)}));
} else {
  report();
}
"""


def _problems(driver: Any, url: str, inside: str) -> list[str]:
    """What is wrong with the page at ``url`` (empty: nothing): requests outside ``inside``
    (the site's root URL), failed requests, formulas not typeset, images not loaded."""
    _requests(driver)  # drop what an earlier page left in the log
    driver.get(url)
    state = driver.execute_async_script(_STATE)
    out: list[str] = []
    if "failed" in state:
        return [f"MathJax failed: {state['failed']}"]
    for request, failure in _requests(driver):
        if request.startswith(_LOCAL_SCHEMES + _BROWSER_SCHEMES):
            continue
        if not request.startswith(inside):
            out.append(f"requested outside the site: {request} ({failure or 'answered'})")
        elif failure and not request.endswith("/favicon.ico"):  # the browser's own request
            out.append(f"request failed: {request}: {failure}")
    if not state["mathjax"]:
        out.append("MathJax did not start")
    if state["typeset"] < state["formulas"]:
        out.append(f"{state['formulas'] - state['typeset']} of {state['formulas']} formulas "
                   "not typeset")  # fmt: skip
    out += [f"TeX error: {error}" for error in state["errors"]]
    out += [f"raw {raw!r} in the visible text" for raw in _RAW if raw in state["text"]]
    out += [f"image not loaded: {src}" for src in state["images"]]
    out += [f"font not loaded: {family}" for family in state["fonts"]]
    return out


def _check(driver: Any, root: str, pages: list[str]) -> None:
    report = {page: _problems(driver, root + page, root) for page in pages}
    report = {page: problems for page, problems in report.items() if problems}
    assert not report, "\n".join(
        f"{page}:\n  " + "\n  ".join(problems) for page, problems in report.items()
    )


# -- the tests --------------------------------------------------------------------------------


@needs_browser
def test_formulas_render_from_a_static_server_without_network(site: Path, browser: Any) -> None:
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(_Quiet, directory=str(site))
    )
    with _serve(server):
        root = f"http://127.0.0.1:{server.server_address[1]}/"
        _check(browser, root, _math_pages(site))


@needs_browser
def test_formulas_render_from_a_file_copy_without_network(
    site: Path, browser: Any, tmp_path: Path
) -> None:
    copy = shutil.copytree(site, tmp_path / "copy of the site")  # nothing points at the build
    _check(browser, copy.as_uri() + "/", _math_pages(copy))


@needs_browser
def test_the_browser_records_and_refuses_a_request_out(
    browser: Any, proxy: _RefusingProxy, tmp_path: Path
) -> None:
    page = tmp_path / "out.html"
    page.write_text(
        '<!DOCTYPE html><html><head><script src="https://cdn.example.org/x.js"></script>'
        '</head><body><img src="http://192.0.2.1/y.png"><p>\\(z\\)</p></body></html>',
        encoding="utf-8",
    )
    del proxy.requests[:]
    problems = _problems(browser, page.as_uri(), tmp_path.as_uri() + "/")
    outside = [p for p in problems if p.startswith("requested outside the site")]
    assert any("https://cdn.example.org/x.js" in p for p in outside), problems
    assert any("http://192.0.2.1/y.png" in p for p in outside), problems
    assert "raw '\\\\(' in the visible text" in problems, problems
    assert "MathJax did not start" in problems, problems
    assert any(line.startswith("CONNECT cdn.example.org:443") for line in proxy.requests), (
        proxy.requests
    )
    assert any("192.0.2.1" in line for line in proxy.requests), proxy.requests


# -- the built files --------------------------------------------------------------------------

_ASSET_ATTRIBUTES = {
    "script": ("src",),
    "img": ("src", "srcset"),
    "iframe": ("src",),
    "frame": ("src",),
    "embed": ("src",),
    "object": ("data",),
    "source": ("src", "srcset"),
    "video": ("src", "poster"),
    "audio": ("src",),
    "track": ("src",),
    "input": ("src",),
}
_LINKED_ASSETS = {"stylesheet", "icon", "preload", "prefetch", "modulepreload", "manifest",
                  "apple-touch-icon", "mask-icon", "dns-prefetch", "preconnect"}  # fmt: skip
_CSS_URL = re.compile(r"""url\(\s*['"]?([^'")]+)|@import\s+['"]([^'"]+)""")


class _Assets(HTMLParser):
    """The addresses of a page's assets: what a browser loads while showing it."""

    def __init__(self) -> None:
        super().__init__()
        self.addresses: list[str] = []
        self._style = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = {name: value or "" for name, value in attrs}
        names = list(_ASSET_ATTRIBUTES.get(tag, ()))
        if tag == "link" and _LINKED_ASSETS & set(values.get("rel", "").lower().split()):
            names.append("href")
        for name in names:
            if name in values:
                value = values[name]
                self.addresses += [part.split()[0] for part in value.split(",") if part.split()] \
                    if name == "srcset" else [value]  # fmt: skip
        if "style" in values:
            self.addresses += _css_addresses(values["style"])
        self._style = tag == "style"

    def handle_endtag(self, tag: str) -> None:
        self._style = False

    def handle_data(self, data: str) -> None:
        if self._style:
            self.addresses += _css_addresses(data)


def _css_addresses(css: str) -> list[str]:
    return [a or b for a, b in _CSS_URL.findall(css)]


def _outside(address: str) -> bool:
    return bool(_ABSOLUTE.match(address)) and not address.strip().startswith(_LOCAL_SCHEMES)


def test_built_pages_and_styles_reference_no_outside_asset(site: Path) -> None:
    found: dict[str, list[str]] = {}
    for path in sorted(site.rglob("*")):
        if path.suffix == ".html":
            parser = _Assets()
            parser.feed(path.read_text(encoding="utf-8"))
            addresses = parser.addresses
        elif path.suffix == ".css":
            addresses = _css_addresses(path.read_text(encoding="utf-8"))
        else:
            continue
        if outside := [a for a in addresses if _outside(a)]:
            found[path.relative_to(site).as_posix()] = outside
    assert not found, f"assets from outside the site: {found}"


def test_the_asset_reader_finds_outside_addresses() -> None:
    parser = _Assets()
    parser.feed(
        '<script src="https://cdn.example.org/m.js"></script><script src="_static/a.js"></script>'
        '<link rel="stylesheet" href="//fonts.example.org/css"><link rel="next" href="https://x">'
        '<a href="https://example.org">a link, not an asset</a><img srcset="a.png 1x, '
        'http://example.org/b.png 2x"><style>@font-face{src:url("https://f.example/x.woff2")}'
        "</style><div style=\"background: url('data:image/png;base64,AA')\"></div>"
    )
    assert [a for a in parser.addresses if _outside(a)] == [
        "https://cdn.example.org/m.js",
        "//fonts.example.org/css",
        "http://example.org/b.png",
        "https://f.example/x.woff2",
    ]
    assert _css_addresses("@import 'https://x.example/y.css'; a{b:url(fonts/z.woff)}") == [
        "https://x.example/y.css",
        "fonts/z.woff",
    ]
