#!/usr/bin/python3
"""ctest test_render_scene (labels paraview, optional): scripts/render_scene.py under pvbatch on a
short real coupled run (the floating block, coarsen 2, 0.05 s) writes a PNG that is an image of
something, and ParaView's default reader (Xdmf3ReaderS) gets one cell per particle from the
fluid's particles.xdmf (issue 19: it once got 0 and showed an empty view).

    test_render_scene.py BUILD_DIR SOURCE_DIR

Exit 77 (ctest: skipped) where pvbatch is missing, or where there is no X display and no
xvfb-run (Debian's ParaView renders through X: `scripts/setup --with-paraview` installs both).
"""
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

SKIP = 77


def png_pixels(path):
    """(width, height, rows of (r, g, b) tuples) of an 8-bit RGB or RGBA, non-interlaced PNG."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path + ": not a PNG file"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, "unexpected PNG format"
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(width)])
        prev = line
    return width, height, rows


def run_pvbatch(wrap, args):
    """pvbatch under xvfb-run, tried up to three times when the X window cannot be made: xvfb-run
    -a can hand out a display whose server is not up yet (seen once in a CI run: the abort in
    vtkXOpenGLRenderWindow::CreateAWindow), which says nothing about the script."""
    for attempt in range(3):
        r = subprocess.run(wrap + args, capture_output=True, text=True)
        x_failure = "CreateAWindow" in r.stderr or "bad X server connection" in r.stderr
        if r.returncode == 0 or not x_failure:
            return r
        print("test_render_scene: no X window (attempt %d), trying again" % (attempt + 1))
    return r


def main():
    build, source = sys.argv[1], sys.argv[2]
    pvbatch = shutil.which("pvbatch")
    if not pvbatch:
        print("test_render_scene: pvbatch not found: skipped (scripts/setup --with-paraview)")
        return SKIP
    wrap = []
    if not os.environ.get("DISPLAY"):
        if not shutil.which("xvfb-run"):
            print("test_render_scene: no DISPLAY and no xvfb-run: skipped")
            return SKIP
        wrap = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24"]

    out = os.path.join(build, "test_out", "coupled_scenes", "render_scene")
    shutil.rmtree(out, ignore_errors=True)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    run = subprocess.run(
        [os.path.join(build, "bin", "fsi"), "run",
         os.path.join(source, "cases", "floating_block", "floating_block.toml"), "--out", out,
         "--set", "coarsen=2", "--set", "end_time=0.05", "--set", "output.frame_interval=0.01"],
        env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr

    script = os.path.join(source, "scripts", "render_scene.py")
    # The default reader's cells (and the scene's blocks) at the last time.
    info = run_pvbatch(wrap, [pvbatch, script, out, "--info"])
    print(info.stdout)
    assert info.returncode == 0, info.stderr[-3000:]
    m = re.search(r"^fluid/particles.xdmf \((\w+)\): (\d+) points, (\d+) cells$", info.stdout, re.M)
    assert m, info.stdout
    assert m.group(1) == "Xdmf3ReaderS", m.group(0)
    assert int(m.group(2)) == 2800 and int(m.group(3)) == 2800, m.group(0)
    for block, points, cells in (("particles", 2800, 2800), ("structure", 594, 400)):
        assert re.search(r"^scene %s: %d points, %d cells$" % (block, points, cells), info.stdout,
                         re.M), (block, info.stdout)
    assert re.search(r"^scene walls: (\d+) points, \1 cells$", info.stdout, re.M), info.stdout

    render = run_pvbatch(wrap, [pvbatch, script, out, "--times", "0.05", "--size", "480", "300"])
    assert render.returncode == 0, render.stderr[-3000:]
    png = os.path.join(out, "render", "scene_t0.050.png")
    assert os.path.getsize(png) > 1000, png
    width, height, rows = png_pixels(png)
    assert (width, height) == (480, 300), (width, height)
    colours, background = {}, rows[0][0]
    for r in rows:
        for p in r:
            colours[p] = colours.get(p, 0) + 1
    drawn = width * height - colours.get(background, 0)
    # Not blank: particles in many colours of the pressure scale and the grey block cover a good
    # part of the picture (measured: 16.6 % of the 480 x 300 pixels are not background).
    print("test_render_scene: %d colours, %.1f %% not background %s" %
          (len(colours), 100.0 * drawn / (width * height), background))
    assert len(colours) > 50, len(colours)
    assert drawn > 0.05 * width * height, drawn
    # Some pixels are red-ish and some blue-ish: coloured by pressure, not one flat colour.
    assert any(p[0] > 150 and p[2] < 100 for p in colours), "no high-pressure colour"
    assert any(p[2] > 150 and p[0] < 100 for p in colours), "no low-pressure colour"
    print("test_render_scene: ok " + png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
