#!/usr/bin/python3
"""Renders a mesh that `cellproj export` wrote with one of VTK's volume
mappers for unstructured grids, with the camera and transfer function of
its sidecar (OUT.vtk.json), and prints the frame times as JSON: a peer for
`cellproj bench` on the same machine and in the same run.

    tools/vtk_peer.py MESH.vtk [--mapper raycast|zsweep|projected]
                      [--frames N] [-o FIRST_FRAME.png]

The frames orbit 2 degrees apart about the view's up axis, as bench's do.
The first frame (VTK builds its structures there) is reported apart.

Optics: cellproj's tau is extinction per world unit. VTK's unstructured
integrators take the scalar opacity o as attenuation per
ScalarOpacityUnitDistance; with that distance 0.1, o = tau / 10.

Needs python3-vtk9 (Debian 12): `./bootstrap.sh --peers` installs it.
Exit 2 with one line on stderr for bad input.
"""
import argparse
import json
import os
import shutil
import statistics
import sys
import time


def fail(message):
    print(message, file=sys.stderr)
    sys.exit(2)


def main():
    # Debian's VTK draws through X even off screen: without a display, run
    # again under a virtual one.
    if not os.environ.get("DISPLAY") and shutil.which("xvfb-run"):
        os.execvp("xvfb-run", ["xvfb-run", "-a", sys.executable] + sys.argv)
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mesh")
    parser.add_argument("--mapper", choices=["raycast", "zsweep", "projected"], default="raycast")
    parser.add_argument("--frames", type=int, default=8)
    parser.add_argument("-o", dest="image")
    args = parser.parse_args()
    if args.frames < 1:
        fail("vtk_peer.py: command line: --frames needs at least 1")
    try:
        import vtk  # noqa: F401  (python3-vtk9)
    except ImportError:
        fail("vtk_peer.py: python3-vtk9 is not installed (./bootstrap.sh --peers)")
    import vtk

    sidecar = args.mesh + ".json"
    try:
        with open(sidecar) as f:
            setup = json.load(f)
    except (OSError, ValueError) as error:
        fail(f"{sidecar}: whole file: {error}")
    # Every key this script reads, checked here: bad input is one line.
    try:
        camera, transfer = setup["camera"], setup["transfer"]
        for key in ("eye", "look_at", "up"):
            if len(camera[key]) != 3:
                raise ValueError(f"camera.{key} needs 3 numbers")
        int(camera["width"]), int(camera["height"]), float(camera["fov_y"]), float(camera["ortho_height"])
        if len(setup.get("background", [0, 0, 0])) != 3:
            raise ValueError("background needs 3 numbers")
        if not transfer or any(len(row) != 5 for row in transfer):
            raise ValueError("transfer needs rows of 5 numbers (s, r, g, b, tau)")
    except (KeyError, TypeError, ValueError) as error:
        fail(f"{sidecar}: key {error}" if isinstance(error, KeyError) else f"{sidecar}: {error}")

    reader = vtk.vtkUnstructuredGridReader()
    reader.SetFileName(args.mesh)
    reader.Update()
    grid = reader.GetOutput()
    if grid is None or grid.GetNumberOfCells() == 0:
        fail(f"{args.mesh}: whole file: no cells read")

    color = vtk.vtkColorTransferFunction()
    opacity = vtk.vtkPiecewiseFunction()
    for s, r, g, b, tau in transfer:
        color.AddRGBPoint(s, r, g, b)
        opacity.AddPoint(s, tau / 10.0)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(0.1)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    if args.mapper == "raycast":
        mapper = vtk.vtkUnstructuredGridVolumeRayCastMapper()
    elif args.mapper == "zsweep":
        mapper = vtk.vtkUnstructuredGridVolumeZSweepMapper()
    else:
        mapper = vtk.vtkProjectedTetrahedraMapper()
    mapper.SetInputData(grid)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    renderer.SetBackground(*setup.get("background", [0, 0, 0]))
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.AddRenderer(renderer)
    window.SetSize(camera["width"], camera["height"])
    view = renderer.GetActiveCamera()
    view.SetPosition(*camera["eye"])
    view.SetFocalPoint(*camera["look_at"])
    view.SetViewUp(*camera["up"])
    if camera.get("ortho"):
        view.ParallelProjectionOn()
        view.SetParallelScale(camera["ortho_height"] / 2.0)
    else:
        view.SetViewAngle(camera["fov_y"])
    renderer.ResetCameraClippingRange()

    times = []
    for frame in range(args.frames + 1):
        if frame > 0:
            view.Azimuth(2.0)
            renderer.ResetCameraClippingRange()
        start = time.perf_counter()
        window.Render()
        times.append(1000.0 * (time.perf_counter() - start))
        if frame == 0 and args.image:
            grab = vtk.vtkWindowToImageFilter()
            grab.SetInput(window)
            grab.Update()
            writer = vtk.vtkPNGWriter()
            writer.SetFileName(args.image)
            writer.SetInputConnection(grab.GetOutputPort())
            writer.Write()
    print(json.dumps({
        "mesh": args.mesh, "mapper": args.mapper, "cells": grid.GetNumberOfCells(),
        "width": camera["width"], "height": camera["height"], "frames": args.frames,
        "first_frame_ms": round(times[0], 1), "frame_ms": [round(t, 1) for t in times[1:]],
        "median_ms": round(statistics.median(times[1:]), 1),
    }))


if __name__ == "__main__":
    main()
