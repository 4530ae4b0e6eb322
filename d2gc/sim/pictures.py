"""Headless pictures of a drape: front and back, plain and strain-coloured, with a legend.

Rendered with moderngl on an EGL context (Mesa's llvmpipe where there is no GPU), an
orthographic camera looking along -Z (front) or +Z (back), two-sided Lambert shading.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

WIDTH, HEIGHT = 480, 720
BODY_RGB = (0.78, 0.76, 0.74)
GARMENT_RGB = (0.36, 0.52, 0.78)

_VERTEX = """
#version 330
uniform mat4 mvp;
in vec3 in_pos; in vec3 in_normal; in vec3 in_color;
out vec3 v_normal; out vec3 v_color;
void main() { gl_Position = mvp * vec4(in_pos, 1.0); v_normal = in_normal; v_color = in_color; }
"""
_FRAGMENT = """
#version 330
uniform vec3 light;
in vec3 v_normal; in vec3 v_color;
out vec4 f_color;
void main() {
    float lambert = abs(dot(normalize(v_normal), light));
    f_color = vec4(v_color * (0.35 + 0.65 * lambert), 1.0);
}
"""


class RenderError(Exception):
    """No OpenGL context could be made (no EGL / Mesa on this machine)."""


def strain_colors(values: np.ndarray, vmax: float) -> np.ndarray:
    """Blue (0 = rest) -> green -> yellow -> red (>= vmax) for a strain value per item."""
    t = np.clip(values / max(vmax, 1e-9), 0.0, 1.0)[:, None]
    stops = np.array([[0.2, 0.3, 0.85], [0.2, 0.75, 0.35], [0.95, 0.85, 0.2], [0.85, 0.15, 0.1]])
    x = t * (len(stops) - 1)
    i = np.minimum(x.astype(int)[:, 0], len(stops) - 2)
    f = x[:, 0] - i
    return stops[i] * (1 - f)[:, None] + stops[i + 1] * f[:, None]


def _flat(vertices: np.ndarray, triangles: np.ndarray, tri_rgb: np.ndarray) -> np.ndarray:
    """Interleaved (pos, normal, colour) per corner: flat shading, one colour per triangle."""
    p = vertices[triangles].astype(np.float32)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    n = np.repeat(n[:, None], 3, axis=1)
    c = np.repeat(np.asarray(tri_rgb, np.float32)[:, None], 3, axis=1)
    return np.concatenate([p, n, c], axis=2).reshape(-1, 9).astype(np.float32)


def _camera(lo: np.ndarray, hi: np.ndarray, back: bool) -> np.ndarray:
    centre = (lo + hi) / 2
    half_h = (hi[1] - lo[1]) / 2 * 1.06
    half_w = half_h * WIDTH / HEIGHT
    flip = -1.0 if back else 1.0  # looking from behind mirrors x and z
    m = np.zeros((4, 4), np.float32)
    m[0, 0], m[0, 3] = flip / half_w, -flip * centre[0] / half_w
    m[1, 1], m[1, 3] = 1 / half_h, -centre[1] / half_h
    m[2, 2], m[2, 3] = -flip * 0.5, 0.0  # depth: nearer to the camera is smaller
    m[3, 3] = 1.0
    return m


def render_views(body_v, body_t, cloth_v, cloth_t, cloth_rgb, out_png: dict[str, Path],
                 legend: tuple[str, float] | None = None, inputs=()) -> None:
    """Write the front and back views (keys 'front', 'back') to the given PNG paths (never over
    one of ``inputs``)."""
    try:
        import moderngl
        from PIL import Image
        ctx = moderngl.create_context(standalone=True, backend="egl")
    except Exception as exc:  # any failure to get a context: no picture, a clear reason
        raise RenderError(f"no headless OpenGL context ({exc})") from None
    try:
        prog = ctx.program(vertex_shader=_VERTEX, fragment_shader=_FRAGMENT)
        data = np.concatenate([
            _flat(body_v, body_t, np.tile(BODY_RGB, (len(body_t), 1))),
            _flat(cloth_v, cloth_t, cloth_rgb),
        ])
        vbo = ctx.buffer(data.tobytes())
        vao = ctx.vertex_array(prog, [(vbo, "3f 3f 3f", "in_pos", "in_normal", "in_color")])
        fbo = ctx.simple_framebuffer((WIDTH, HEIGHT), components=4)
        lo = np.minimum(body_v.min(0), cloth_v.min(0))
        hi = np.maximum(body_v.max(0), cloth_v.max(0))
        for view, path in out_png.items():
            back = view == "back"
            fbo.use()
            fbo.clear(1.0, 1.0, 1.0, 1.0, depth=1.0)
            ctx.enable(moderngl.DEPTH_TEST)
            prog["mvp"].write(_camera(lo, hi, back).T.copy().tobytes())
            light = np.array([0.3, 0.4, -1.0 if back else 1.0], np.float32)
            prog["light"].value = tuple(light / np.linalg.norm(light))
            vao.render(moderngl.TRIANGLES)
            img = Image.frombytes("RGBA", (WIDTH, HEIGHT), fbo.read(components=4)).transpose(Image.FLIP_TOP_BOTTOM)
            if legend is not None:
                _draw_legend(img, *legend)
            _save_png(img.convert("RGB"), Path(path), inputs)
    finally:
        ctx.release()


def _save_png(img, path: Path, inputs=()) -> None:
    """The picture through the safe-output layer: atomic, never through a link or onto a device."""
    import io

    from d2gc.files.writing import write_file

    data = io.BytesIO()
    img.save(data, format="PNG", optimize=False)
    write_file(path, data.getvalue(), folder=path.parent, inputs=inputs)


def _draw_legend(img, title: str, vmax: float) -> None:
    from PIL import ImageDraw

    draw = ImageDraw.Draw(img)
    x0, y0, w, h = 16, 40, 18, 200
    ramp = strain_colors(np.linspace(vmax, 0, h), vmax)
    for k, rgb in enumerate(ramp):
        draw.line([(x0, y0 + k), (x0 + w, y0 + k)], fill=tuple(int(255 * c) for c in rgb))
    draw.rectangle([x0, y0, x0 + w, y0 + h], outline=(40, 40, 40))
    draw.text((x0, 14), title, fill=(20, 20, 20))
    for frac in (0.0, 0.5, 1.0):
        label = f"{vmax * (1 - frac) * 100:.1f}%" + ("+" if frac == 0.0 else "")
        draw.text((x0 + w + 6, y0 + frac * h - 6), label, fill=(20, 20, 20))
