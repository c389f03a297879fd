// GLSL only: project_tetra.comp (the thick-vertex colour methods'
// overlay, with the transfer function as specialization constants:
// project_output.h) and project_tetra_faces.comp (the per-pixel methods'
// front faces, CELLPROJ_FRONT_FACES) in one text. They are two shaders
// because lavapipe's compiler inlines every path before it drops the dead
// ones: made from one text, the per-pixel methods' pipeline took 0.86-1.16
// s to make, for the overlay's colour code it never runs.
// The tetrahedra of the frame (DESIGN.md §2 step 4), in a shader of their
// own: Shirley–Tuchman's classes need no clipping (cell_overlay.h
// overlayTetra), and a small shader keeps lavapipe's per-invocation cost
// low (the general project_cells.comp pays for its local arrays in every
// invocation). A tetrahedron's triangle count follows from its arrows, so
// the CPU counts them and there is no count pass for tetrahedra. It works
// through the frame's list of tetrahedra (FrameConstants.listFirst);
// project_hex.comp and project_cells.comp take the other classes, and all
// write at the offsets of one scan, so the sorted order holds across them.
#ifndef CELLPROJ_PROJECT_TETRA_H
#define CELLPROJ_PROJECT_TETRA_H

#include "project_output.h"
#include "cell_overlay.h"

void main() {
  uint cell = listedCell();
  if (cell >= frame.cellCount) return;
  uint record = drawn[cell];
  uvec4 info = cells[record].info;
  uvec4 ids = cells[record].pointsLow;
  CellGeometry geometry = recordGeometry(ids, uvec4(0u), 4);
  beginCellOutput(cell, offsets[cell], record, ids, uvec4(0u));
#ifdef CELLPROJ_FRONT_FACES
  emitFrontFaces(projection, geometry, decodeCellFaces(info));
#else
  overlayTetra(projection, geometry, info.w);
#endif
}

#endif  // CELLPROJ_PROJECT_TETRA_H
