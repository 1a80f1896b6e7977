"""The contact network of one sdem snapshot as the paper's Fig. 15 shows it: the sphere pairs in
the rough law's reach as tubes between the centres, coloured by the law's case (I blue, II green,
III red) and as wide as their normal force, inside the sample's box. Run with ParaView's Python
(Debian's python3-paraview; ParaView 5.11 renders through X, so without a display under xvfb-run):

  xvfb-run -a pvpython scripts/paraview/contact-cases.py vtk/case1_rep0_oedometer_0.0100 fig15.png

The first argument is a snapshot's stem (its _contacts.vtp and _cell.vtp are read); docs/DATABASE.md,
"VTK snapshots", lists the files and their arrays.
"""
import argparse
import os
import sys

from paraview.simple import (Calculator, CellDatatoPointData, ColorBy, GetColorTransferFunction, GetScalarBar,
                             Render, ResetCamera, SaveScreenshot, Show, Tube, XMLPolyDataReader,
                             CreateView, SetActiveView)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("stem", help="a snapshot's stem: STEM_contacts.vtp and STEM_cell.vtp are read")
    p.add_argument("png", help="the image to write")
    p.add_argument("--width", type=int, default=1200)
    p.add_argument("--height", type=int, default=900)
    a = p.parse_args()
    contacts_file, cell_file = a.stem + "_contacts.vtp", a.stem + "_cell.vtp"
    for f in (contacts_file, cell_file):
        if not os.path.isfile(f):
            sys.exit("contact-cases.py: no file %s (give a snapshot's stem, e.g. vtk/case1_rep0_oedometer_0.0100)" % f)

    view = CreateView("RenderView")
    SetActiveView(view)
    view.ViewSize = [a.width, a.height]
    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 1

    contacts = XMLPolyDataReader(FileName=[contacts_file])
    contacts.UpdatePipeline()
    force_range = contacts.CellData["normal_force"].GetRange()
    largest = max(force_range[1], 1e-300)
    # Each segment has its own two points, so the cell's values pass to them exactly.
    points = CellDatatoPointData(Input=contacts)
    bounds = contacts.GetDataInformation().GetBounds()
    size = max(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4])
    # Tube radius: a thin line for no force, up to 1 % of the box for the largest normal force.
    radius = Calculator(Input=points)
    radius.ResultArrayName = "tube_radius"
    radius.Function = "%.17g + %.17g * max(normal_force, 0)" % (0.0008 * size, 0.01 * size / largest)
    tubes = Tube(Input=radius)
    tubes.Scalars = ["POINTS", "tube_radius"]
    tubes.VaryRadius = "By Absolute Scalar"
    tubes.NumberofSides = 8
    shown = Show(tubes, view)
    ColorBy(shown, ("POINTS", "law_case"))
    lut = GetColorTransferFunction("law_case")
    lut.InterpretValuesAsCategories = 1
    lut.Annotations = ["1", "case I", "2", "case II", "3", "case III"]
    lut.IndexedColors = [0.12, 0.47, 0.71, 0.17, 0.63, 0.17, 0.84, 0.15, 0.16]
    shown.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title = "the law's case"
    bar.ComponentTitle = ""
    bar.TitleColor = [0.0, 0.0, 0.0]
    bar.LabelColor = [0.0, 0.0, 0.0]

    cell = XMLPolyDataReader(FileName=[cell_file])
    box = Show(cell, view)
    box.DiffuseColor = [0.2, 0.2, 0.2]
    box.AmbientColor = [0.2, 0.2, 0.2]
    box.LineWidth = 2.0
    box.ColorArrayName = [None, ""]

    view.CameraPosition = [bounds[1] + 1.6 * size, bounds[2] - 1.3 * size, bounds[5] + 1.0 * size]
    view.CameraFocalPoint = [(bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2, (bounds[4] + bounds[5]) / 2]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    ResetCamera(view)
    Render(view)
    SaveScreenshot(a.png, view, ImageResolution=[a.width, a.height])
    print("contact-cases.py: %s (%d contact segments, normal force up to %.4g N)" %
          (a.png, contacts.GetDataInformation().GetNumberOfCells(), largest))


if __name__ == "__main__":
    main()
