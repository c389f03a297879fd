#!/usr/bin/env bash
# Renders the gallery (docs/gallery/README.md): every mesh file of
# ../shared/data opened without a scene, at 320x240 on the GPU path.
# Usage: docs/gallery/make.sh [build/cellproj]; run from the repository root.
set -euo pipefail
cellproj=${1:-build/cellproj}
data=../shared/data
out=docs/gallery
size="--set camera.width=320 --set camera.height=240"
render() {  # name, file, extra arguments
  local name=$1 file=$2; shift 2
  "$cellproj" render "$data/$file" -o "$out/$name.png" $size "$@" | tail -1
}
render spx spx_tet/spx.vtk
render uGridEx ugridex_mixed/uGridEx.vtk
render hexa hexa_amr/hexa.vtk
render fire_ug fire_ug/fire_ug.vtu
render UNISIM-II-D unisim_ii_d/UNISIM-II-D.vtu
render office office_sgrid/office.binary.vtk
render bluntfin bluntfin_plot3d/bluntfinxyz.bin
render combustor combustor_plot3d/combxyz.bin
render multi-bin bluntfin_multiblock_plot3d/multi-bin.xyz
render disk_out_ref disk_out_ref_exodus/disk_out_ref.ex2
render edgeFaceElem edgefaceelem_exodus/edgeFaceElem.exii
render mesh_fs8 mesh_fs8_exodus/mesh_fs8.exo
render globe globe_silo/globe.silo
render z1plt_state00 z1plt_silo/z1plt.silo --field vel_mag --time-step 0
render z1plt_state11 z1plt_silo/z1plt.silo --field vel_mag
render curv3d curv3d_silo/curv3d.silo
