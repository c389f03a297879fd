// DESIGN.md §2 step 4: one invocation per sorted cell. Output counts vary
// per cell, so the frame runs this twice around a scan (Vulkan promises no
// forward progress between workgroups, so no single-pass look-back):
// pass 0 counts each cell's triangles (the CPU has written the
// tetrahedra's), scan.comp turns the counts into offsets, pass 1 projects
// again and writes the vertices and triangles at the cell's offset, in
// sorted order, coloured per vertex (transfer_table.h). The per-pixel
// colour methods draw front faces only, whose counts the CPU knows: their
// frames run pass 1 alone, at the CPU's offsets.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "project_output.h"
#include "cell_overlay.h"

void main() {
  // The frame's list of cells for the general overlay (tetrahedra are
  // project_tetra.comp's, hexahedra by class project_hex.comp's).
  uint cell = listedCell();
  if (cell >= frame.cellCount) return;
  CellRecord record = cells[drawn[cell]];
  CellGeometry geometry;
  uint ids[8] = uint[8](record.pointsLow.x, record.pointsLow.y, record.pointsLow.z, record.pointsLow.w,
                        record.pointsHigh.x, record.pointsHigh.y, record.pointsHigh.z, record.pointsHigh.w);
  for (int k = 0; k < 8; ++k) {
    vec4 p = k < int(record.info.x) ? points[ids[k]] : vec4(0.0);
    geometry.points[k] = p.xyz;
    geometry.scalars[k] = p.w;
  }
  if (kPass == 0) {
    beginCellOutput(cell, 0u, drawn[cell], record.pointsLow, record.pointsHigh);
    ivec2 counts = overlayCell(projection, geometry, decodeCellFaces(record.info), false, kMaxCellTriangles);
    if (counts.x > kMaxCellTriangles) atomicAdd(overflowCells, 1u);
    counts_[cell] = uint(min(counts.x, kMaxCellTriangles));
    return;
  }
  beginCellOutput(cell, offsets[cell], drawn[cell], record.pointsLow, record.pointsHigh);
  // The per-pixel methods need only the cell's front faces (their counts
  // come from the CPU: no count pass).
  if (colorPerPixel(kMethod))
    emitFrontFaces(projection, geometry, decodeCellFaces(record.info));
  else
    overlayCell(projection, geometry, decodeCellFaces(record.info), true, kMaxCellTriangles);
}
