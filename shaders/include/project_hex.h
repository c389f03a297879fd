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

#include "cell_projection.h"
#include "frame_constants.h"
#include "transfer_table.h"
#include "zoo_faces.h"

layout(local_size_x = 64) in;

#include "project_output.h"
#include "cell_overlay.h"

void main() {
  uint cell = listedCell();
  if (cell >= frame.cellCount) return;
  uint record = drawn[cell];
  uvec4 info = cells[record].info;
  uvec4 low = cells[record].pointsLow;
  uvec4 high = cells[record].pointsHigh;
  CellGeometry geometry;
  vec4 p0 = points[low.x], p1 = points[low.y], p2 = points[low.z], p3 = points[low.w];
  vec4 p4 = points[high.x], p5 = points[high.y], p6 = points[high.z], p7 = points[high.w];
  geometry.points[0] = p0.xyz;
  geometry.points[1] = p1.xyz;
  geometry.points[2] = p2.xyz;
  geometry.points[3] = p3.xyz;
  geometry.points[4] = p4.xyz;
  geometry.points[5] = p5.xyz;
  geometry.points[6] = p6.xyz;
  geometry.points[7] = p7.xyz;
  geometry.scalars[0] = p0.w;
  geometry.scalars[1] = p1.w;
  geometry.scalars[2] = p2.w;
  geometry.scalars[3] = p3.w;
  geometry.scalars[4] = p4.w;
  geometry.scalars[5] = p5.w;
  geometry.scalars[6] = p6.w;
  geometry.scalars[7] = p7.w;
  int corner = hexTripodCorner(info);
  ivec2 lone = hexLoneFace(info);
#ifdef CELLPROJ_HEX_COUNT
  beginCellOutput(0u, record, low, high);
  ivec2 counts = corner >= 0 ? overlayHexTripod(projection, geometry, decodeCellFaces(info), corner, false, kMaxCellTriangles)
                             : overlayHexLoneFace(projection, geometry, info, lone, false);
  if (counts.x > kMaxCellTriangles) atomicAdd(overflowCells, 1u);
  counts_[cell] = uint(min(counts.x, kMaxCellTriangles));
#else
  beginCellOutput(offsets[cell], record, low, high);
  if (colorPerPixel(kMethod))
    emitFrontFaces(projection, geometry, decodeCellFaces(info));
  else if (corner >= 0)
    overlayHexTripod(projection, geometry, decodeCellFaces(info), corner, true, kMaxCellTriangles);
  else
    overlayHexLoneFace(projection, geometry, info, lone, true);
#endif
}

#endif  // CELLPROJ_PROJECT_HEX_H
