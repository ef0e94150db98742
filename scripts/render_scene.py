#!/usr/bin/env pvbatch
"""Renders an `fsi run` output folder's scene.xdmf into PNG snapshots with ParaView, the way the
README's pictures look: the particles as spheres sized by their spacing and coloured by pressure,
the structure where it is (deformed), seen from the side (along +y). Run it under pvbatch:

    pvbatch scripts/render_scene.py OUT [--times 0.12 0.36 ...] [--slab W] [--pmax PA]
                                        [--size 1200 700] [--info]

OUT is a folder `fsi run` wrote (OUT/scene.xdmf; docs/output.md, docs/paraview.md). Writes
OUT/render/scene_t<time>.png, one per snapshot time: the scene's frame nearest to each --times
value (default: four frames evenly spread over the run). --slab W keeps the particles within
W/2 of the particles' mid-depth (default a quarter of their depth, as snapshots.png does; 0:
all). --pmax sets the top of the pressure scale (default the 99th percentile of the
particles' pressure over the snapshots). --info prints, for each block of scene.xdmf and each solver's own .xdmf opened
with ParaView's default reader, its points and cells at the last time, and renders nothing.
ParaView from Debian: `scripts/setup --with-paraview` (packages paraview, python3-paraview).
"""
import argparse
import os
import sys

from paraview import servermanager as sm
from paraview import simple as pv


def args():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", help="an fsi run output folder (with scene.xdmf)")
    ap.add_argument("--times", type=float, nargs="+", help="snapshot times, s")
    ap.add_argument("--slab", type=float, help="width of the particle slab about mid-depth, m")
    ap.add_argument("--pmax", type=float, help="top of the pressure colour scale, Pa")
    ap.add_argument("--size", type=int, nargs=2, default=[1200, 700], metavar=("W", "H"))
    ap.add_argument("--info", action="store_true", help="print points and cells, render nothing")
    return ap.parse_args()


def fail(msg):
    sys.stderr.write("render_scene: error: " + msg + "\n")
    sys.exit(2)


def blocks_of(data):
    """{name: dataset} of the scene reader's output (named blocks, docs/paraview.md)."""
    out = {}
    for i in range(data.GetNumberOfBlocks()):
        name = data.GetMetaData(i).Get(data.NAME()) if data.HasMetaData(i) else "block%d" % i
        out[name] = data.GetBlock(i)
    return out


def pressure_top(scene, snaps):
    """The 99th percentile of the particles' pressure over the snapshots: one scale for all, not
    set by the few particles whose pressure spikes at an impact."""
    import numpy as np
    from paraview.vtk.util.numpy_support import vtk_to_numpy
    top = 0.0
    for t in snaps:
        scene.UpdatePipeline(t)
        p = blocks_of(sm.Fetch(scene))["particles"].GetPointData().GetArray("pressure")
        if p is not None and p.GetNumberOfTuples() > 0:
            top = max(top, float(np.percentile(vtk_to_numpy(p), 99)))
    return top if top > 0 else 1.0


def info(out, scene):
    t = scene.TimestepValues[-1] if scene.TimestepValues else 0.0
    scene.UpdatePipeline(t)
    for name, b in sorted(blocks_of(sm.Fetch(scene)).items()):
        print("scene %s: %d points, %d cells" % (name, b.GetNumberOfPoints(), b.GetNumberOfCells()))
    # Each solver's own index with the reader ParaView picks by default for .xdmf.
    for rel in ("particles.xdmf", "walls.xdmf", "fluid/particles.xdmf", "fluid/walls.xdmf",
                "structure/structure.xdmf", "structure/nodes.xdmf"):
        path = os.path.join(out, rel)
        if not os.path.exists(path):
            continue
        r = pv.OpenDataFile(path)
        times = r.TimestepValues
        r.UpdatePipeline(times[-1] if times else 0.0)
        d = sm.Fetch(r)
        print("%s (%s): %d points, %d cells" % (rel, r.GetXMLName(), d.GetNumberOfPoints(),
                                               d.GetNumberOfCells()))
        pv.Delete(r)


def main():
    a = args()
    path = os.path.join(a.out, "scene.xdmf")
    if not os.path.exists(path):
        fail(path + ": no such file (written by `fsi run`)")
    # The legacy "XDMF Reader": it names the blocks particles / walls / structure in every time
    # step (the Xdmf3 readers leave them unnamed in this layout; docs/paraview.md).
    scene = pv.XDMFReader(FileNames=[path])
    if a.info:
        info(a.out, scene)
        return
    times = list(scene.TimestepValues or [])
    if not times:
        fail(path + ": no frames")
    if a.times:
        snaps = sorted({min(times, key=lambda t: abs(t - w)) for w in a.times})
    else:
        snaps = sorted({times[round(k * (len(times) - 1) / 3)] for k in range(4)})

    scene.UpdatePipeline(times[0])
    first = blocks_of(sm.Fetch(scene))
    if "particles" not in first:
        fail(path + ": no particles block")
    b = first["particles"].GetBounds()
    pmax = a.pmax or pressure_top(scene, snaps)
    slab = a.slab if a.slab is not None else 0.25 * (b[3] - b[2])
    ymid = 0.5 * (b[2] + b[3])

    view = pv.CreateRenderView()
    view.ViewSize = a.size
    view.UseColorPaletteForBackground = 0
    view.Background = [1, 1, 1]
    view.OrientationAxesVisibility = 0
    view.CameraParallelProjection = 1

    particles = pv.ExtractBlock(Input=scene, Selectors=["/Root/particles"])
    # Sphere radius = half the spacing (the particle's own volume, l^3, as a cube of side l).
    radius = pv.Calculator(Input=particles, ResultArrayName="radius",
                           Function="spacing/2")
    if slab > 0:
        radius = pv.Calculator(Input=radius, ResultArrayName="y", Function="coordsY")
        radius = pv.Threshold(Input=radius, Scalars=["POINTS", "y"],
                              LowerThreshold=ymid - slab / 2, UpperThreshold=ymid + slab / 2)
    pd = pv.Show(radius, view)
    pd.SetRepresentationType("Point Gaussian")
    pd.ShaderPreset = "Sphere"
    pd.ScaleByArray = 1
    pd.SetScaleArray = ["POINTS", "radius"]
    pd.UseScaleFunction = 0
    pd.GaussianRadius = 1.0
    pv.ColorBy(pd, ("POINTS", "pressure"))
    lut = pv.GetColorTransferFunction("pressure")
    lut.ApplyPreset("Jet", True)
    lut.RescaleTransferFunction(0.0, pmax)
    lut.AutomaticRescaleRangeMode = "Never"
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "pressure [Pa]"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    pd.SetScalarBarVisibility(view, True)

    if "structure" in first:
        body = pv.ExtractBlock(Input=scene, Selectors=["/Root/structure"])
        sd = pv.Show(body, view)
        sd.SetRepresentationType("Surface With Edges")
        sd.ColorArrayName = [None, ""]
        sd.AmbientColor = sd.DiffuseColor = [0.35, 0.35, 0.35]
        sd.EdgeColor = [0, 0, 0]

    text = pv.Text(Text="")
    td = pv.Show(text, view)
    td.Color = [0, 0, 0]
    td.WindowLocation = "Upper Left Corner"

    # Side camera: looking along +y at the whole scene of the first frame, z up.
    view.ViewTime = times[0]
    view.CameraPosition = [0, -1, 0]
    view.CameraFocalPoint = [0, 0, 0]
    view.CameraViewUp = [0, 0, 1]
    view.ResetCamera(False)

    os.makedirs(os.path.join(a.out, "render"), exist_ok=True)
    for t in snaps:
        view.ViewTime = t
        text.Text = "t = %.3f s" % t
        png = os.path.join(a.out, "render", "scene_t%.3f.png" % t)
        pv.Render(view)
        pv.SaveScreenshot(png, view, ImageResolution=a.size)
        print("render_scene: wrote " + png)


if __name__ == "__main__":
    main()
