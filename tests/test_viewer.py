"""Tests of ompl_exact.viewer: tessellation of coal primitives, input validation, the
offline-ness and escaping of the generated HTML, and a headless-Chromium render.

The browser tests skip when Chromium is missing, unless OMPL_EXACT_REQUIRE_BROWSER=1
(set in CI), in which case they fail (tests/browser.py).
"""

from __future__ import annotations

import base64
import html as htmllib
import json
import math
import re
import tempfile

import coal
import numpy as np
import pytest

import browser
from ompl_exact import viewer
from ompl_exact.errors import InvalidArgumentError, InvalidTypeError
from ompl_exact.viewer import ViewerBody, tessellate, write_html

# ----------------------------------------------------------------------------- helpers


def _torus(R=0.6, r=0.15, n=48, m=16):
    u = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = np.linspace(0, 2 * np.pi, m, endpoint=False)
    U, V = np.meshgrid(u, v, indexing="ij")
    verts = np.stack(
        [(R + r * np.cos(V)) * np.cos(U), (R + r * np.cos(V)) * np.sin(U), r * np.sin(V)], -1
    ).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    a, b = i * m + j, ((i + 1) % n) * m + j
    c, d = ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return verts, tris


def _box_body(name="box", color=(0.9, 0.2, 0.1)):
    v, t = tessellate(coal.Box(0.3, 0.3, 0.3))
    return ViewerBody(name, v, t, color)


def _scene(T=40):
    """A box moving along x from -1 to 1 m at z = 0.5 m, plus a static torus."""
    tv, tt = _torus()
    bodies = [_box_body(), ViewerBody("torus", tv, tt, (0.1, 0.4, 0.95))]
    P = np.tile(np.eye(4), (T, 2, 1, 1))
    P[:, 0, 0, 3] = np.linspace(-1.0, 1.0, T)
    P[:, 0, 2, 3] = 0.5
    P[:, 1, 2, 3] = 0.2
    return bodies, P


def _signed_volume(v, t):
    # Divergence theorem: positive for a closed surface wound counter-clockwise from outside.
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _assert_closed_oriented(t):
    # Every directed edge exactly once and its reverse exactly once: closed, consistently wound.
    edges = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    directed = {tuple(e) for e in edges.tolist()}
    assert len(directed) == len(edges)
    assert all((b, a) in directed for a, b in directed)


def _read_data(html_text):
    m = re.search(r'<script type="application/json" id="ompl-data">(.*?)</script>', html_text, re.S)
    assert m
    return json.loads(m.group(1))


def _f32(b64):
    return np.frombuffer(base64.b64decode(b64), dtype="<f4")


# ----------------------------------------------------------------------------- tessellate


def test_tessellate_box():
    g = coal.Box(0.4, 0.6, 1.0)
    v, t = tessellate(g)
    h = np.asarray(g.halfSide)
    np.testing.assert_allclose(h, [0.2, 0.3, 0.5])
    assert v.shape == (8, 3) and t.shape == (12, 3)
    np.testing.assert_allclose(np.abs(v), np.broadcast_to(h, v.shape))
    _assert_closed_oriented(t)
    assert _signed_volume(v, t) == pytest.approx(0.4 * 0.6 * 1.0)


def test_tessellate_sphere():
    r = 0.7
    v, t = tessellate(coal.Sphere(r))
    norms = np.linalg.norm(v, axis=1)
    assert np.all(norms <= r + 1e-12) and norms.max() == pytest.approx(r)
    _assert_closed_oriented(t)
    assert _signed_volume(v, t) == pytest.approx(4 / 3 * math.pi * r**3, rel=0.03)


def test_tessellate_ellipsoid():
    radii = np.array([0.3, 0.5, 0.9])
    v, t = tessellate(coal.Ellipsoid(*radii))
    np.testing.assert_allclose(np.abs(v).max(axis=0), radii)
    assert np.all(np.sum((v / radii) ** 2, axis=1) <= 1 + 1e-12)
    _assert_closed_oriented(t)
    assert _signed_volume(v, t) == pytest.approx(4 / 3 * math.pi * radii.prod(), rel=0.03)


def test_tessellate_cylinder():
    g = coal.Cylinder(0.25, 1.2)  # radius, full length
    v, t = tessellate(g)
    r, h = g.radius, g.halfLength
    assert h == pytest.approx(0.6)
    radial = np.hypot(v[:, 0], v[:, 1])
    assert radial.max() == pytest.approx(r) and np.all(radial <= r + 1e-12)
    assert v[:, 2].min() == pytest.approx(-h) and v[:, 2].max() == pytest.approx(h)
    _assert_closed_oriented(t)
    assert _signed_volume(v, t) == pytest.approx(math.pi * r**2 * 2 * h, rel=0.03)


def test_tessellate_capsule():
    g = coal.Capsule(0.2, 1.0)
    v, t = tessellate(g)
    r, h = g.radius, g.halfLength
    assert v[:, 2].min() == pytest.approx(-h - r) and v[:, 2].max() == pytest.approx(h + r)
    # Distance to the axis segment never exceeds the radius.
    closest = np.clip(v[:, 2], -h, h)
    d = np.linalg.norm(v - np.stack([np.zeros_like(closest), np.zeros_like(closest), closest], 1), axis=1)
    assert np.all(d <= r + 1e-12) and d.max() == pytest.approx(r)
    _assert_closed_oriented(t)
    expected = math.pi * r**2 * 2 * h + 4 / 3 * math.pi * r**3
    assert _signed_volume(v, t) == pytest.approx(expected, rel=0.03)


def test_tessellate_cone():
    g = coal.Cone(0.3, 0.8)
    v, t = tessellate(g)
    r, h = g.radius, g.halfLength
    radial = np.hypot(v[:, 0], v[:, 1])
    assert np.all(radial <= r + 1e-12)
    # Base disc at -halfLength, apex at +halfLength (coal's convention).
    assert radial[np.isclose(v[:, 2], -h)].max() == pytest.approx(r)
    apex = v[np.isclose(v[:, 2], h)]
    np.testing.assert_allclose(apex, [[0.0, 0.0, h]], atol=1e-12)
    _assert_closed_oriented(t)
    assert _signed_volume(v, t) == pytest.approx(math.pi * r**2 * 2 * h / 3, rel=0.03)


def test_tessellate_bvh_roundtrip():
    tv, tt = _torus(n=12, m=6)
    g = coal.BVHModelOBBRSS()
    g.beginModel(len(tt), len(tv))
    g.addVertices(tv)
    g.addTriangles(tt)
    g.endModel()
    v, t = tessellate(g)
    np.testing.assert_array_equal(v, tv)
    np.testing.assert_array_equal(t, tt)
    assert t.dtype.kind == "i"


def test_tessellate_convex():
    bv, bt = tessellate(coal.Box(1.0, 2.0, 3.0))
    g = coal.BVHModelOBBRSS()
    g.beginModel(len(bt), len(bv))
    g.addVertices(bv)
    g.addTriangles(bt)
    g.endModel()
    g.buildConvexRepresentation(False)
    convex = g.convex
    assert isinstance(convex, coal.Convex)
    v, t = tessellate(convex)
    np.testing.assert_allclose(np.abs(v), np.broadcast_to([0.5, 1.0, 1.5], v.shape))
    assert len(t) == 12 and t.min() >= 0 and t.max() < len(v)
    assert abs(_signed_volume(v, t)) == pytest.approx(6.0)


def test_tessellate_triangle():
    a, b, c = np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 2.0, 0])
    v, t = tessellate(coal.TriangleP(a, b, c))
    np.testing.assert_allclose(v, [a, b, c])
    np.testing.assert_array_equal(t, [[0, 1, 2]])


@pytest.mark.parametrize("geometry", [lambda: coal.Halfspace(np.array([0, 0, 1.0]), 0.0), lambda: "box"])
def test_tessellate_unsupported(geometry):
    g = geometry()
    with pytest.raises(InvalidTypeError, match=rf"{type(g).__name__}.*supported.*Box.*Sphere"):
        tessellate(g)


def test_tessellate_segments():
    v8, _ = tessellate(coal.Cylinder(1.0, 1.0), segments=8)
    v64, _ = tessellate(coal.Cylinder(1.0, 1.0), segments=64)
    assert len(v8) < len(v64)
    with pytest.raises(InvalidArgumentError, match="segments"):
        tessellate(coal.Sphere(1.0), segments=2)


# ----------------------------------------------------------------------------- validation


def test_viewer_body_normalises_and_freezes():
    body = ViewerBody("tri", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], color=[1, 0.5, 0], opacity=0.5)
    assert body.vertices.dtype == np.float64 and body.triangles.dtype == np.int64
    assert body.color == (1.0, 0.5, 0.0)
    with pytest.raises(ValueError, match="read-only"):
        body.vertices[0, 0] = 3.0  # read-only
    empty = ViewerBody("empty", np.zeros((0, 3)), [])
    assert empty.triangles.shape == (0, 3)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(vertices=np.zeros((3, 2))), r"vertices must have shape \(n, 3\), got \(3, 2\)"),
        (dict(vertices=[[0, 0, 0], [1, 0, np.nan], [0, 1, 0]]),
         r"vertices has a non-finite value nan at index \(1, 2\)"),
        (dict(triangles=[[0, 1, 3]]), r"vertex index 3 outside \[0, 3\)"),
        (dict(triangles=[[0, 1, -1]]), r"vertex index -1"),
        (dict(triangles=[[0, 1]]), r"triangles must have shape \(m, 3\)"),
        (dict(triangles=[[0, 1, 1.5]]), r"integer vertex indices"),
        (dict(color=(1.2, 0, 0)), r"color must be 3 numbers in \[0, 1\], got \(1.2, 0, 0\)"),
        (dict(color=(1, 0)), r"color must be 3 numbers"),
        (dict(opacity=-0.1), r"opacity must be in \[0, 1\], got -0.1"),
        (dict(name=3), r"name must be a str"),
    ],
)
def test_viewer_body_validation(kwargs, match):
    args = dict(name="b", vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles=[[0, 1, 2]])
    args.update(kwargs)
    with pytest.raises(InvalidArgumentError, match=match):
        ViewerBody(**args)


def test_write_html_validation(tmp_path):
    bodies, P = _scene(T=5)
    out = tmp_path / "v.html"
    with pytest.raises(InvalidArgumentError, match=r"shape \(T, n_bodies=2, 4, 4\), got \(5, 1, 4, 4\)"):
        write_html(out, bodies, P[:, :1])
    with pytest.raises(InvalidArgumentError, match=r"shape \(T, n_bodies=2, 4, 4\), got \(2, 4, 4\)"):
        write_html(out, bodies, P[0])
    with pytest.raises(InvalidArgumentError, match=r"at least one frame \(T >= 1\), got T=0"):
        write_html(out, bodies, P[:0])
    bad = P.copy()
    bad[3, 1, 0, 3] = np.inf
    with pytest.raises(InvalidArgumentError, match=r"non-finite value inf at frame 3, body 1, entry \(0, 3\)"):
        write_html(out, bodies, bad)
    bad = P.copy()
    bad[2, 0, 3, 0] = 0.5
    with pytest.raises(InvalidArgumentError, match=r"placements\[2, 0\] is not homogeneous"):
        write_html(out, bodies, bad)
    with pytest.raises(InvalidArgumentError, match="bodies is empty"):
        write_html(out, [], np.zeros((1, 0, 4, 4)))
    with pytest.raises(InvalidArgumentError, match=r"bodies\[1\] must be a ViewerBody"):
        write_html(out, [bodies[0], "torus"], P)
    for fps in (0, -1, float("nan"), "x"):
        with pytest.raises(InvalidArgumentError, match="fps must be a positive"):
            write_html(out, bodies, P, fps=fps)
    with pytest.raises(InvalidArgumentError, match="info must be a str"):
        write_html(out, bodies, P, info=None)
    assert not out.exists()


def test_write_html_unwritable_path(tmp_path):
    bodies, P = _scene(T=2)
    target = tmp_path / "missing-dir" / "v.html"
    with pytest.raises(OSError, match=re.escape(str(target))):
        write_html(target, bodies, P)


# ----------------------------------------------------------------------------- HTML content

# The only absolute URLs allowed in the page are XML namespace names (never fetched).
_ALLOWED_URLS = {"http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg"}


def test_html_is_offline_and_embeds_data(tmp_path):
    bodies, P = _scene(T=7)
    out = write_html(tmp_path / "v.html", bodies, P, fps=12.5)
    assert isinstance(out, type(tmp_path)) and out == tmp_path / "v.html"
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    # No external loads: no src=/href= attributes at all, no <link>, no CSS url(), no
    # remote ES-module imports, and no absolute URL other than XML namespaces.
    assert not re.search(r"""\b(src|href)\s*=\s*["']?\s*[a-z]*:?//""", text, re.I)
    assert not re.search(r"<(link|iframe|img|object|embed)\b", text, re.I)
    assert not re.search(r"""(@import|url\(\s*["']?\s*(https?:)?//)""", text, re.I)
    assert not re.search(r"""\bimport\s*(\(\s*)?["'](https?:)?//""", text)
    assert set(re.findall(r"https?://[^\s\"'`)<>]+", text)) <= _ALLOWED_URLS
    assert re.findall(r"<script\b[^>]*>", text) == [
        '<script type="application/json" id="ompl-data">',
        "<script>",
        '<script type="module">',
    ]
    assert "Three.js Authors" in text and "SPDX-License-Identifier: MIT" in text  # licence kept

    data = _read_data(text)
    assert data["nFrames"] == 7 and data["fps"] == 12.5
    assert data["bodies"][0]["static"] is False and data["bodies"][1]["static"] is True
    # The moving box's placements round-trip through float32, the static torus is stored once.
    dyn = _f32(data["dynamicPlacements"]).reshape(7, 1, 12)
    np.testing.assert_allclose(dyn[:, 0], P[:, 0, :3, :].reshape(7, 12), atol=1e-7)
    np.testing.assert_allclose(_f32(data["staticPlacements"]), P[0, 1, :3, :].ravel(), atol=1e-7)
    mesh = data["meshes"][data["bodies"][1]["mesh"]]
    np.testing.assert_allclose(_f32(mesh["vertices"]).reshape(-1, 3), bodies[1].vertices, atol=1e-6)
    assert mesh["indexType"] == "u16"
    idx = np.frombuffer(base64.b64decode(mesh["index"]), "<u2").reshape(-1, 3)
    np.testing.assert_array_equal(idx, bodies[1].triangles)
    # Scene bounds over the whole path: box reaches x = +-(1 + 0.15), z up to 0.65.
    lo, hi = np.array(data["bounds"][:3]), np.array(data["bounds"][3:])
    np.testing.assert_allclose([lo[0], hi[0], hi[2]], [-1.15, 1.15, 0.65])


def test_html_escapes_text(tmp_path):
    evil = '</script><script>alert("x")</script><!-- & @@DATA@@'
    v, t = tessellate(coal.Box(1, 1, 1))
    out = write_html(tmp_path / "v.html", [ViewerBody(evil, v, t)], np.eye(4)[None, None], title=evil,
                     info=evil + "\nline 2")
    text = out.read_text(encoding="utf-8")
    assert "alert" in text and '<script>alert("x")' not in text and "<!-- &" not in text
    assert "<title>&lt;/script&gt;&lt;script&gt;alert(&quot;x&quot;)" in text
    assert "&lt;!-- &amp; @@DATA@@\nline 2</pre>" in text
    data = _read_data(text)
    assert data["title"] == evil and data["bodies"][0]["name"] == evil


def test_html_shares_meshes_and_uses_u32_indices(tmp_path):
    box = _box_body()
    n = 70_000  # more than 65536 vertices -> 32-bit indices
    big = ViewerBody("big", np.random.default_rng(0).random((n, 3)), [[0, 1, n - 1]])
    P = np.tile(np.eye(4), (3, 3, 1, 1))
    out = write_html(tmp_path / "v.html", [box, box, big], P)
    data = _read_data(out.read_text(encoding="utf-8"))
    assert len(data["meshes"]) == 2 and data["bodies"][0]["mesh"] == data["bodies"][1]["mesh"]
    m = data["meshes"][data["bodies"][2]["mesh"]]
    assert m["indexType"] == "u32"
    np.testing.assert_array_equal(np.frombuffer(base64.b64decode(m["index"]), "<u4"), [0, 1, n - 1])
    assert data["nDynamic"] == 0


def test_html_size_is_compact(tmp_path):
    # 500 frames x 50 moving bodies: 12 float32 per body and frame, base64 -> ~1.6 MB.
    rng = np.random.default_rng(1)
    T, n = 500, 50
    P = np.tile(np.eye(4), (T, n, 1, 1))
    P[:, :, :3, 3] = rng.random((T, n, 3))
    bodies = [_box_body(f"b{i}") for i in range(n)]
    out = write_html(tmp_path / "v.html", bodies, P)
    size = out.stat().st_size
    bundle = (viewer._VENDOR_DIR / viewer._THREE_BUNDLE).stat().st_size
    assert size < bundle + 1.4 * (T * n * 12 * 4) + 50_000


# ----------------------------------------------------------------------------- browser

# Runs after the viewer's module script: drives the controls like a user and records
# the play button label and the frame counter after each step.
_UI_SCRIPT = """<script type="module">
const out = [], btn = document.getElementById('play'), counter = document.getElementById('counter');
const slider = document.getElementById('slider');
const key = (init) => window.dispatchEvent(new KeyboardEvent('keydown', init));
out.push(btn.textContent, counter.textContent);
key({code: 'Space', key: ' '}); out.push(btn.textContent);
key({code: 'Space', key: ' '}); out.push(btn.textContent);
key({key: 'ArrowRight'}); out.push(counter.textContent);
slider.value = '20'; slider.dispatchEvent(new Event('input')); out.push(counter.textContent, slider.max);
key({key: 'End'}); out.push(counter.textContent);
document.body.setAttribute('data-ui-test', JSON.stringify(out));
</script>
"""


# Rows of the 800x600 screenshot between the text overlay and the control bar, so that
# red error text or the blue slider thumb cannot pass for rendered meshes.
_VIEW_ROWS = slice(170, 550)


def _channels(img):
    return (img[_VIEW_ROWS, :, k].astype(int) for k in range(3))


def _mask_red(img):
    r, g, b = _channels(img)
    return (r > 120) & (r > g + 60) & (r > b + 60)


def _mask_blue(img):
    r, g, b = _channels(img)
    return (b > 100) & (b > r + 50) & (b > g + 20)


def test_browser_renders_and_scrubs(tmp_path):
    chromium = browser.chromium()

    T = 40
    bodies, P = _scene(T)
    html = write_html(tmp_path / "scene.html", bodies, P, info="headless test")
    first = browser.screenshot(chromium, f"{html.as_uri()}#frame=1", tmp_path / "first.png",
                               tempfile.mkdtemp(dir=tmp_path))
    last = browser.screenshot(chromium, f"{html.as_uri()}#frame={T}", tmp_path / "last.png",
                              tempfile.mkdtemp(dir=tmp_path))

    for img in (first, last):
        assert img.shape == (600, 800, 3)
        # WebGL drew the meshes: plenty of distinct colours, and both the red box and
        # the blue torus are visible (the HTML overlay alone has neither).
        assert len(np.unique(img.reshape(-1, 3), axis=0)) > 200
        assert _mask_blue(img).sum() > 5000, "torus not rendered (is WebGL working?)"
        assert _mask_red(img).sum() > 500, "box not rendered"
        # The centre of the view is not background.
        background = img[5, 400].astype(int)
        centre = img[200:400, 250:550].astype(int)
        assert (np.abs(centre - background).sum(axis=2) > 30).mean() > 0.2

    # Scrubbing from the first to the last frame moves the box from x = -1 to x = +1 m,
    # i.e. towards the right of the view (camera looks along -x+y-z from +x-y+z).
    x_first = np.nonzero(_mask_red(first))[1].mean()
    x_last = np.nonzero(_mask_red(last))[1].mean()
    assert x_last - x_first > 100, (x_first, x_last)
    # The static torus stays put.
    blue_first, blue_last = _mask_blue(first), _mask_blue(last)
    assert (blue_first & blue_last).sum() > 0.7 * min(blue_first.sum(), blue_last.sum())

    # Keyboard and slider: play/pause toggling, stepping and scrubbing update the counter.
    head, sep, tail = html.read_text(encoding="utf-8").rpartition("</body>")
    ui_html = tmp_path / "ui.html"
    ui_html.write_text(head + _UI_SCRIPT + sep + tail, encoding="utf-8")
    dom = browser.run_chromium(chromium, tempfile.mkdtemp(dir=tmp_path), "--dump-dom", f"{ui_html.as_uri()}#frame=3")
    m = re.search(r'data-ui-test="([^"]*)"', dom)
    assert m, dom[-2000:]
    assert json.loads(htmllib.unescape(m.group(1))) == [
        "Play", "frame 3 / 40", "Pause", "Play", "frame 4 / 40", "frame 21 / 40", "39", "frame 40 / 40",
    ]
    assert re.search(r'<div id="error" hidden="">\s*</div>', dom), "viewer reported an error"


def test_read_png_matches_pillow(tmp_path):
    # Cross-check the small PNG decoder of tests/browser.py (all filter types occur in a smooth image).
    Image = pytest.importorskip("PIL.Image")
    y, x = np.mgrid[0:37, 0:53]
    rgb = np.stack([(x * 5) % 256, (y * 7) % 256, (x * y) % 256], -1).astype(np.uint8)
    for mode in ("RGB", "RGBA", "L"):
        path = tmp_path / f"{mode}.png"
        Image.fromarray(rgb).convert(mode).save(path, optimize=True)
        expected = np.asarray(Image.open(path).convert("RGB"))
        np.testing.assert_array_equal(browser.read_png(path), expected)


def test_write_html_witness_and_plot_options(tmp_path):
    bodies, P = _scene(10)
    html = write_html(tmp_path / "w.html", bodies, P, focus=[0], start_frame=4, highlight=[1],
                      plot=np.arange(10.0), plot_label="clearance [mm]")
    data = _read_data(html.read_text(encoding="utf-8"))
    assert data["startFrame"] == 4 and [b["highlight"] for b in data["bodies"]] == [False, True]
    assert data["plot"] == {"values": list(np.arange(10.0)), "label": "clearance [mm]"}
    # Framed on the moving box only: x from -1.15 to 1.15 m, the torus (|y| up to 0.75 m) left out.
    lo, hi = np.array(data["bounds"][:3]), np.array(data["bounds"][3:])
    assert np.allclose([lo[0], hi[0]], [-1.15, 1.15], atol=1e-6) and hi[1] < 0.2
    for kwargs, match in [({"focus": [2]}, "focus"), ({"highlight": [-1]}, "highlight"),
                          ({"start_frame": 10}, "start_frame"), ({"plot": [1.0] * 9}, "plot"),
                          ({"plot": [np.nan] * 10}, "plot")]:
        with pytest.raises(InvalidArgumentError, match=match):
            write_html(tmp_path / "bad.html", bodies, P, **kwargs)


def test_browser_witness_view_and_clearance_plot(tmp_path):
    """A colliding path's page opens paused at the witness frame with the pair in red; a
    certified path's page draws its clearance curve under the scrub bar, cursor at the frame."""
    chromium = browser.chromium()
    T = 40
    bodies, P = _scene(T)
    plain = write_html(tmp_path / "plain.html", bodies, P)
    witness = write_html(tmp_path / "witness.html", bodies, P, start_frame=25, highlight=[0, 1])
    img_plain = browser.screenshot(chromium, f"{plain.as_uri()}#frame=26", tmp_path / "p.png",
                                   tempfile.mkdtemp(dir=tmp_path))
    img = browser.screenshot(chromium, witness.as_uri(), tmp_path / "w.png", tempfile.mkdtemp(dir=tmp_path))
    assert _mask_blue(img_plain).sum() > 5000
    assert _mask_blue(img).sum() < 500, "the torus is highlighted: no longer blue (the z axis helper still is)"
    assert _mask_red(img).sum() > _mask_red(img_plain).sum() + 5000, "box and torus both red"
    # The same frame as the plain page at #frame=26: the box is where it is there.
    box = _mask_red(img_plain)
    assert (_mask_red(img) & box).sum() > 0.7 * box.sum()
    dom = browser.run_chromium(chromium, tempfile.mkdtemp(dir=tmp_path), "--dump-dom", witness.as_uri())
    assert "frame 26 / 40" in dom and ">Play<" in dom  # paused at the witness
    assert re.search(r'<div id="plot" hidden="">', dom)  # no plot asked for

    values = np.linspace(1.0, 3.0, T)
    plotted = write_html(tmp_path / "plot.html", bodies, P, plot=values, plot_label="clearance lower bound [mm]")
    dom = browser.run_chromium(chromium, tempfile.mkdtemp(dir=tmp_path), "--dump-dom", f"{plotted.as_uri()}#frame=11")
    assert re.search(r'<div id="plot">', dom), "the plot is shown"
    points = re.search(r'<polyline id="curve"[^>]*points="([^"]+)"', dom).group(1).split()
    assert len(points) == T
    xy = np.array([[float(c) for c in p.split(",")] for p in points])
    assert np.allclose(xy[:, 0], np.linspace(0, 1000, T), atol=0.1) and xy[0, 1] > xy[-1, 1]  # rising curve
    cursor = re.search(r'<line id="cursor"[^>]*x1="([^"]+)"', dom).group(1)
    assert abs(float(cursor) - 1000 * 10 / (T - 1)) < 0.1  # at frame 11
    assert "clearance lower bound [mm] (min 1.00, max 3.00)" in dom
