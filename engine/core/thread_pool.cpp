#include "engine/core/thread_pool.h"

#include <algorithm>

namespace cellproj {

ThreadPool::ThreadPool(int threads) : threads_(std::max(1, threads)) {
  workers_.reserve(size_t(threads_ - 1));
  for (int worker = 1; worker < threads_; ++worker) workers_.emplace_back([this, worker] { work(worker); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

int ThreadPool::hardwareThreads() { return std::max(1, int(std::thread::hardware_concurrency())); }

void ThreadPool::run(size_t count, Call call, void* context) {
  if (threads_ == 1 || count < 2) {
    call(context, 0, count, 0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    count_ = count;
    call_ = call;
    context_ = context;
    grain_ = std::max<size_t>(1, count / (16 * size_t(threads_)));
    next_.store(0, std::memory_order_relaxed);
    remaining_ = threads_ - 1;
    ++generation_;
  }
  start_.notify_all();
  drain(0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return remaining_ == 0; });
}

void ThreadPool::drain(int worker) {
  for (;;) {
    const size_t begin = next_.fetch_add(grain_, std::memory_order_relaxed);
    if (begin >= count_) return;
    call_(context_, begin, std::min(count_, begin + grain_), worker);
  }
}

void ThreadPool::work(int worker) {
  uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    drain(worker);
    bool last;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last = --remaining_ == 0;
    }
    if (last) done_.notify_one();
  }
}

}  // namespace cellproj
