// The CPU half of a frame allocates nothing once its buffers have grown
// (issue 6: "no allocation per frame"): operator new is counted while a
// second orbit repeats the first one's views.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "engine/io/generators.h"
#include "engine/render/cell_frame.h"
#include "support/meshes.h"
#include "support/reference_optics.h"

namespace {
std::atomic<uint64_t> allocations{0};
}  // namespace

// Counting replacements for the whole test binary; they allocate as the
// default ones do. Every non-aligned form is replaced, so that whatever
// one of them allocates (libraries such as LLVM under lavapipe included)
// the matching one frees with the same allocator (AddressSanitizer checks
// the pairs); the aligned forms keep the default pair.
namespace {
void* countedAllocation(size_t size) noexcept {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
}  // namespace

void* operator new(size_t size) {
  if (void* p = countedAllocation(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t size) {
  if (void* p = countedAllocation(size)) return p;
  throw std::bad_alloc();
}
void* operator new(size_t size, const std::nothrow_t&) noexcept { return countedAllocation(size); }
void* operator new[](size_t size, const std::nothrow_t&) noexcept { return countedAllocation(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace cellproj {
namespace {

TEST(FrameAllocations, ASecondOrbitAllocatesNothing) {
  const Mesh mesh = testing::smallTwistedShell();
  const Camera camera = testing::smallShellCamera();
  for (SubdivideMode mode : {SubdivideMode::None, SubdivideMode::Problem, SubdivideMode::Tets})
    for (SortMode sort : {SortMode::Centroid, SortMode::Mpvo, SortMode::Mpvonc, SortMode::Sxmpvo}) {
      CellFrameBuilder builder(mesh, std::vector<double>(mesh.pointCount(), 0.0), mode, sort);
      CellFrame frame;
      // The first orbit grows every buffer to what these views need (the
      // pool included); the second sees the same views again.
      const uint64_t start = allocations.load();
      for (int step = 0; step < 12; ++step) builder.build(orbitCamera(camera, 30.0 * step), ColorMethod::Average, &frame);
      const uint64_t before = allocations.load();
      EXPECT_GT(before - start, 0u) << "the counter sees the first frames grow their buffers";
      for (int step = 0; step < 12; ++step) builder.build(orbitCamera(camera, 30.0 * step), ColorMethod::Average, &frame);
      EXPECT_EQ(allocations.load() - before, 0u) << "mode " << int(mode) << " sort " << int(sort);
      EXPECT_GT(frame.drawn.size(), 0u);
    }
}

}  // namespace
}  // namespace cellproj
