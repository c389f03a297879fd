// GLSL only: project_hex.comp (the write pass) and project_hex_count.comp
// (the count pass, CELLPROJ_HEX_COUNT) in one text. They are two shaders,
// not one with a pass constant, because lavapipe's compiler inlines every
// path before it drops the dead ones: the count pass then compiled all of
// the write pass's colour code too (the default shell's first `none` frame
// took 1.7-2.0 s instead of 2.1-2.3).
// Hexahedra by class (cell_overlay.h; the projection by class):
// the frame's list of whole-faced hexahedra whose front faces meet at one
// corner (hexTripodCorner), or with one face alone on its side
// (hexLoneFace). Pass 0 counts each one's triangles without clipping (the
// tripod from 24 orientations, the lone face: always 10); pass 1 writes
// its vertices once each (profile vertices on the outline, thick ones
// inside) and its pieces' fans at the scan's offset.
// The per-pixel methods draw front faces only, as project_cells.comp.
#ifndef CELLPROJ_PROJECT_HEX_H
#define CELLPROJ_PROJECT_HEX_H

#include "project_output.h"
#include "cell_overlay.h"

void main() {
  uint cell = listedCell();
  if (cell >= frame.cellCount) return;
  uint record = drawn[cell];
  uvec4 info = cells[record].info;
  uvec4 low = cells[record].pointsLow;
  uvec4 high = cells[record].pointsHigh;
  CellGeometry geometry = recordGeometry(low, high, 8);
  int corner = hexTripodCorner(info);
  ivec2 lone = hexLoneFace(info);
#ifdef CELLPROJ_HEX_COUNT
  beginCellOutput(cell, 0u, record, low, high);
  ivec2 counts = corner >= 0 ? overlayHexTripod(projection, geometry, decodeCellFaces(info), corner, false, kMaxCellTriangles)
                             : overlayHexLoneFace(projection, geometry, info, lone, false);
  if (counts.x > kMaxCellTriangles) atomicAdd(overflowCells, 1u);
  counts_[cell] = uint(min(counts.x, kMaxCellTriangles));
#else
  beginCellOutput(cell, offsets[cell], record, low, high);
  if (colorPerPixel(kMethod))
    emitFrontFaces(projection, geometry, decodeCellFaces(info));
  else if (corner >= 0)
    overlayHexTripod(projection, geometry, decodeCellFaces(info), corner, true, kMaxCellTriangles);
  else
    overlayHexLoneFace(projection, geometry, info, lone, true);
#endif
}

#endif  // CELLPROJ_PROJECT_HEX_H
