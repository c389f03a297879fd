// engine/view: the filtered arrows against the exact predicate, the eye on
// a face plane, and the problem-cell rule against the reference's rays.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "engine/io/generators.h"
#include "engine/reference/reference.h"
#include "engine/view/view_state.h"
#include "support/meshes.h"

namespace cellproj {
namespace {

TEST(FilteredPlane, AgreesWithTheExactPredicateNearThePlane) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int decidedExactly = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec3 a(unit(random), unit(random), unit(random)), b(unit(random), unit(random), unit(random)),
        c(unit(random), unit(random), unit(random));
    // An eye on the plane up to rounding, then nudged by a few ulps or not at all.
    const double s = unit(random), t = unit(random);
    Vec3 eye = a + s * (b - a) + t * (c - a);
    const int nudge = trial % 5 - 2;
    for (int k = 0; k < std::abs(nudge); ++k) eye.z = std::nextafter(eye.z, nudge > 0 ? 2.0 : -2.0);
    const FilteredPlane plane(a, b, c);
    bool exact = false;
    EXPECT_EQ(plane.sideOfEye(eye, b, c, &exact), sideOfPlane(a, b, c, eye)) << trial;
    decidedExactly += exact;
    // Orthographic: the direction in the plane, exactly or nearly.
    exact = false;
    const Vec3 direction = (trial % 2) ? Vec3(b - a) : Vec3(unit(random), unit(random), unit(random));
    EXPECT_EQ(plane.sideOfViewDirection(direction, b, c, &exact), sideOfDirection(a, b, c, -direction)) << trial;
  }
  // The filter leaves the near-plane cases to exact arithmetic, not all of them.
  EXPECT_GT(decidedExactly, 100);
  EXPECT_LT(decidedExactly, 20000);
}

TEST(FilteredPlane, EyeExactlyOnThePlane) {
  const FilteredPlane plane(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0));
  bool exact = false;
  EXPECT_EQ(plane.sideOfEye(Vec3(0.25, 0.75, 0.0), Vec3(1, 0, 0), Vec3(0, 1, 0), &exact), Side::OnPlane);
  EXPECT_TRUE(exact);
  EXPECT_EQ(plane.sideOfEye(Vec3(0.25, 0.75, 1e-300), Vec3(1, 0, 0), Vec3(0, 1, 0), &exact), Side::Positive);
  EXPECT_EQ(plane.sideOfEye(Vec3(0.25, 0.75, -1e-300), Vec3(1, 0, 0), Vec3(0, 1, 0), &exact), Side::Negative);
}

TEST(ViewState, EyeOnInteriorFacePlanesOfABox) {
  // A 2x2x2 box of unit cells: the eye at x = 1 lies in the plane of the
  // four interior quads at x = 1 (8 halves); on the plane is an answer,
  // never a crash.
  BoxParams params;
  params.cells = {2, 2, 2};
  params.size = {2.0, 2.0, 2.0};
  const LoadedMesh box = makeBox(params);
  const FaceTopology topology = buildFaceTopology(box.mesh);
  ViewState view(box.mesh, topology);
  Camera camera;
  camera.eye = {1.0, -3.0, 0.7};
  camera.lookAt = {1.0, 1.0, 1.0};
  view.update(camera);
  EXPECT_EQ(view.stats().onPlane, 8u);
  EXPECT_EQ(view.stats().problemCells, 0u);  // planar faces: halves always agree
  EXPECT_EQ(view.stats().problemFaces, 0u);
  // Each cell's arrow across a shared face is the negation of its neighbour's.
  for (uint32_t cell = 0; cell < box.mesh.cellCount(); ++cell)
    for (int f = 0; f < 6; ++f) {
      const uint32_t other = topology.neighbour(cell, f);
      if (other == kNoCell) continue;
      int otherFace = 0;
      while (topology.faceOf(other, otherFace) != topology.faceOf(cell, f)) ++otherFace;
      for (int half = 0; half < 2; ++half) {
        // The same geometric half: match by the plane's vertex set through
        // the arrows' product (opposite or both on the plane).
        const int mine = int(view.arrow(cell, f, half));
        const int a = int(view.arrow(other, otherFace, 0)), b = int(view.arrow(other, otherFace, 1));
        EXPECT_TRUE(mine == -a || mine == -b) << cell << " " << f;
      }
    }
}

TEST(ViewState, ExteriorConvexity) {
  // MPVO is exact only on a convex exterior: a box is, two disjoint boxes
  // and the paper's shell are not.
  BoxParams params;
  params.cells = {2, 2, 2};
  const LoadedMesh box = makeBox(params);
  {
    const FaceTopology topology = buildFaceTopology(box.mesh);
    EXPECT_TRUE(ViewState(box.mesh, topology).exteriorConvex());
  }
  const Mesh two = testing::twoDisjointBoxes(params, Vec3(3.0, 0.0, 0.0));
  {
    const FaceTopology topology = buildFaceTopology(two);
    EXPECT_FALSE(ViewState(two, topology).exteriorConvex());
  }
  const LoadedMesh shell = makeTwistedShell(TwistedShellParams{});
  const FaceTopology topology = buildFaceTopology(shell.mesh);
  EXPECT_FALSE(ViewState(shell.mesh, topology).exteriorConvex());
}

// The rule against the truth: cells whose tetrahedra a reference ray meets
// in two separate runs are cells a ray crosses in two pieces; all of them
// must be marked, and the marks must not be many more.
void checkProblemRule(const Camera& camera, const LoadedMesh& shell, int* missed, size_t* metTwice, size_t* marked) {
  const FaceTopology topology = buildFaceTopology(shell.mesh);
  ViewState view(shell.mesh, topology);
  view.update(camera);
  const LinearReference reference(shell.mesh, std::vector<double>(shell.mesh.pointCount(), 0.0));
  const CameraFrame frame = cameraFrame(camera);
  std::set<uint32_t> twice;
  std::vector<uint32_t> runs;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const std::vector<RaySegment> segments = reference.traceRay(cameraRay(camera, frame, x + 0.5, y + 0.5));
      runs.clear();
      double lastOut = -1.0;
      for (const RaySegment& s : segments) {
        const uint32_t cell = reference.parentCell(s.tet);
        // A gap (the ray left the mesh) also separates runs.
        if (runs.empty() || runs.back() != cell || s.tIn > lastOut + 1e-12) runs.push_back(cell);
        lastOut = s.tOut;
      }
      std::set<uint32_t> seen;
      for (uint32_t cell : runs)
        if (!seen.insert(cell).second) twice.insert(cell);
    }
  *missed = 0;
  for (uint32_t cell : twice) *missed += !view.problemCells()[cell] && !view.alwaysSubdivide()[cell];
  *metTwice = twice.size();
  *marked = view.stats().problemCells + view.stats().alwaysSubdivided;
}

TEST(ViewState, ProblemCellsCoverEveryCellARayCrossesTwice) {
  // The paper's shell, fewer cells so the rays are many per cell.
  TwistedShellParams params;
  params.cells = {38, 25, 20};
  const LoadedMesh shell = makeTwistedShell(params);
  Camera perspective;
  perspective.eye = {8.5217, 3.1342, 3.9404};
  perspective.lookAt = {-0.0368, 0.0191, 1.5};
  perspective.fovYDeg = 30;
  perspective.width = 641;
  perspective.height = 465;
  Camera ortho = perspective;
  ortho.ortho = true;
  ortho.orthoHeight = 4.0;
  int views = 0;
  for (const Camera& base : {perspective, ortho})
    for (double azimuth : {0.0, 70.0}) {
      const Camera camera = orbitCamera(base, azimuth, azimuth > 0 ? -20.0 : 0.0);
      int missed = 0;
      size_t metTwice = 0, marked = 0;
      checkProblemRule(camera, shell, &missed, &metTwice, &marked);
      std::printf("view %d: %zu cells met twice, %zu marked, %d missed\n", views++, metTwice, marked, missed);
      EXPECT_EQ(missed, 0);
      EXPECT_GT(metTwice, 0u);
      // The bound; the rule samples the fold's sliver at the same
      // pixel centres, so it marks exactly these cells here.
      EXPECT_LE(double(marked), 1.5 * double(metTwice));
      RecordProperty("marked_over_met_twice_" + std::to_string(views), std::to_string(double(marked) / double(metTwice)));
    }
}

// ViewState::update keeps a plane's arrow while the eye has moved less than
// its distance from the plane: every arrow must be what a state with no
// history decides, on small steps (most planes kept), jumps, a walk through
// the mesh that crosses its planes, orthographic frames in between, an eye
// exactly on a face plane, and more than 256 frames (the odometer's reset).
TEST(ViewState, KeptArrowsAreTheArrowsOfAFreshState) {
  TwistedShellParams params;
  params.cells = {10, 6, 4};
  const LoadedMesh shell = makeTwistedShell(params);
  BoxParams boxParams;
  boxParams.cells = {2, 2, 2};
  boxParams.size = {2.0, 2.0, 2.0};
  const LoadedMesh box = makeBox(boxParams);
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const LoadedMesh* mesh : {&shell, &box}) {
    const FaceTopology topology = buildFaceTopology(mesh->mesh);
    ViewState kept(mesh->mesh, topology);
    Camera camera;
    camera.eye = {6.0, 2.0, 2.5};
    camera.lookAt = {0.0, 0.0, 1.0};
    uint64_t planes = 0, planesKept = 0;
    for (int frame = 0; frame < 300; ++frame) {
      const int phase = frame / 50;
      if (phase == 0 || phase == 4) {
        camera = orbitCamera(camera, 0.5);  // small steps
      } else if (phase == 1) {
        // Jumps, from a few ulps of the mesh's scale to its whole size.
        const double scale = std::pow(10.0, -12.0 + 12.0 * (unit(random) + 1.0) / 2.0);
        camera.eye += scale * Vec3(unit(random), unit(random), unit(random));
      } else if (phase == 2) {
        // A walk through the mesh along a line (planes crossed).
        camera.eye = Vec3(-4.0 + 0.16 * (frame - 100), 0.3, 1.2);
        camera.lookAt = camera.eye + Vec3(1.0, 0.1, 0.05);
      } else {
        camera.ortho = frame % 7 == 0;
        camera.orthoHeight = 4.0;
        // The eye exactly on the box's interior planes x = 1 and y = 1.
        camera.eye = frame % 3 == 0 ? Vec3(1.0, -3.0, 0.7) : frame % 3 == 1 ? Vec3(1.0, 1.0, 5.0) : Vec3(7.0, 2.0, 3.0);
        camera.lookAt = {1.0, 1.0, 1.0};
      }
      kept.update(camera);
      ViewState fresh(mesh->mesh, topology);
      fresh.update(camera);
      planes += kept.stats().planes;
      planesKept += kept.stats().planesKept;
      EXPECT_EQ(kept.stats().onPlane, fresh.stats().onPlane) << frame;
      EXPECT_EQ(kept.stats().problemFaces, fresh.stats().problemFaces) << frame;
      for (uint32_t cell = 0; cell < mesh->mesh.cellCount(); ++cell)
        for (int f = 0; f < zoo(mesh->mesh.cellTypes[cell]).faceCount; ++f)
          for (int half = 0; half < 2; ++half)
            ASSERT_EQ(kept.arrow(cell, f, half), fresh.arrow(cell, f, half)) << "frame " << frame << " cell " << cell;
      EXPECT_EQ(kept.problemCells(), fresh.problemCells()) << frame;
    }
    // On small steps and jumps most planes are kept.
    EXPECT_GT(planesKept, planes / 3);
  }
}

}  // namespace
}  // namespace cellproj
