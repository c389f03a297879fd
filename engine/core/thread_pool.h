// A fixed set of worker threads for the CPU half of a frame (issue 12: on a
// GPU the CPU half is the whole frame, so it must use every core).
// parallelFor(count, body) splits [0, count) into ranges of about
// count / (16 threads) and calls body(begin, end, worker) for each, the
// threads taking the next range as they finish one (the work per index
// varies: on the 932,000-cell shell, halves split once left one thread
// three times the other's records); the caller's thread is worker 0 and
// returns when every range is done. A body may be called several times per
// worker, so what it reduces per worker must accumulate, and in an order
// that does not matter (counts, minima). It allocates nothing, so a frame
// stays allocation-free (tests/render/allocation_test).
#ifndef CELLPROJ_ENGINE_CORE_THREAD_POOL_H
#define CELLPROJ_ENGINE_CORE_THREAD_POOL_H

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace cellproj {

class ThreadPool {
 public:
  // threads >= 1 (clamped); 1 runs every call on the caller's thread.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return threads_; }

  // The hardware's thread count (at least 1).
  static int hardwareThreads();

  template <class Body>
  void parallelFor(size_t count, Body&& body) {
    using Callable = std::remove_reference_t<Body>;
    auto call = [](void* context, size_t begin, size_t end, int worker) {
      (*static_cast<Callable*>(context))(begin, end, worker);
    };
    run(count, call, const_cast<void*>(static_cast<const void*>(&body)));
  }

 private:
  using Call = void (*)(void*, size_t, size_t, int);
  void run(size_t count, Call call, void* context);
  void work(int worker);
  // Takes ranges of the current call until none is left.
  void drain(int worker);

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  uint64_t generation_ = 0;
  int remaining_ = 0;
  bool stop_ = false;
  // The current call: its next unclaimed index and range length.
  std::atomic<size_t> next_{0};
  size_t grain_ = 1;
  size_t count_ = 0;
  Call call_ = nullptr;
  void* context_ = nullptr;
};

// An exclusive prefix sum on the pool, in fixed chunks: count(i) for i in
// [0, n), then write(i, offset) for each i with offset the sum of count(j)
// over j < i; returns the total. Each is called in index order within a
// chunk, the chunks in any order and on any thread, so both must touch
// only i's own data (count is called twice per i: keep it cheap). The
// result is the same on any number of threads. chunkSums: the caller's
// scratch, so that nothing is allocated once it has grown.
template <class Count, class Write>
uint64_t exclusiveScan(ThreadPool& pool, size_t n, std::vector<uint64_t>* chunkSums, Count&& count, Write&& write) {
  // Enough chunks to balance the threads, few enough that the serial sum
  // over them costs nothing.
  const size_t chunks = std::max<size_t>(1, std::min<size_t>(n / 4096, 16 * size_t(pool.threads())));
  chunkSums->assign(chunks + 1, 0);
  auto begin = [&](size_t c) { return n * c / chunks; };
  pool.parallelFor(chunks, [&](size_t first, size_t last, int) {
    for (size_t c = first; c < last; ++c) {
      uint64_t sum = 0;
      for (size_t i = begin(c); i < begin(c + 1); ++i) sum += count(i);
      (*chunkSums)[c + 1] = sum;
    }
  });
  for (size_t c = 0; c < chunks; ++c) (*chunkSums)[c + 1] += (*chunkSums)[c];
  pool.parallelFor(chunks, [&](size_t first, size_t last, int) {
    for (size_t c = first; c < last; ++c) {
      uint64_t offset = (*chunkSums)[c];
      for (size_t i = begin(c); i < begin(c + 1); ++i) {
        write(i, offset);
        offset += count(i);
      }
    }
  });
  return (*chunkSums)[chunks];
}

}  // namespace cellproj

#endif  // CELLPROJ_ENGINE_CORE_THREAD_POOL_H
