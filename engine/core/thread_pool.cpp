// The CPU backend's thread pool. Workers are started once and reused; the
// calling thread works too. Chunks are claimed from an atomic counter, which
// only decides *who* computes a chunk, never *what* it computes, so results
// do not depend on the number of threads or on scheduling.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "parallel.h"

namespace rime::core {
namespace {

thread_local bool tInsideWorker = false;

class ThreadPool {
public:
    explicit ThreadPool(int threads) {
        for (int t = 1; t < threads; ++t) mWorkers.emplace_back([this] { workerLoop(); });
    }

    ~ThreadPool() {
        {
            std::lock_guard<std::mutex> lock(mMutex);
            mStop = true;
        }
        mWake.notify_all();
        for (auto& w : mWorkers) w.join();
    }

    int size() const { return static_cast<int>(mWorkers.size()) + 1; }

    void run(int64_t chunks, FunctionRef<void(int64_t)> chunkBody) {
        std::unique_lock<std::mutex> runLock(mRunMutex);  // one job at a time
        {
            std::lock_guard<std::mutex> lock(mMutex);
            mJob = &chunkBody;
            mChunks = chunks;
            mNext.store(0);
            mActive = static_cast<int>(mWorkers.size());
            mError = nullptr;
            ++mGeneration;
        }
        mWake.notify_all();
        work();
        std::unique_lock<std::mutex> lock(mMutex);
        mDone.wait(lock, [this] { return mActive == 0; });
        mJob = nullptr;
        if (mError) std::rethrow_exception(mError);
    }

private:
    void work() {
        const bool wasInside = tInsideWorker;
        tInsideWorker = true;
        for (;;) {
            const int64_t c = mNext.fetch_add(1);
            if (c >= mChunks) break;
            try {
                (*mJob)(c);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mMutex);
                if (!mError) mError = std::current_exception();
                mNext.store(mChunks);  // stop handing out chunks
            }
        }
        tInsideWorker = wasInside;
    }

    void workerLoop() {
        uint64_t seen = 0;
        for (;;) {
            {
                std::unique_lock<std::mutex> lock(mMutex);
                mWake.wait(lock, [&] { return mStop || mGeneration != seen; });
                if (mStop) return;
                seen = mGeneration;
            }
            work();
            std::lock_guard<std::mutex> lock(mMutex);
            if (--mActive == 0) mDone.notify_all();
        }
    }

    std::vector<std::thread> mWorkers;
    std::mutex mRunMutex;
    std::mutex mMutex;
    std::condition_variable mWake, mDone;
    FunctionRef<void(int64_t)>* mJob = nullptr;
    int64_t mChunks = 0;
    std::atomic<int64_t> mNext{0};
    int mActive = 0;
    uint64_t mGeneration = 0;
    bool mStop = false;
    std::exception_ptr mError;
};

std::mutex gPoolMutex;
std::unique_ptr<ThreadPool> gPool;
int gRequestedThreads = 0;

int resolvedThreads() {
    if (gRequestedThreads > 0) return gRequestedThreads;
    return std::max(1u, std::thread::hardware_concurrency());
}

ThreadPool& pool() {
    std::lock_guard<std::mutex> lock(gPoolMutex);
    if (!gPool || gPool->size() != resolvedThreads())
        gPool = std::make_unique<ThreadPool>(resolvedThreads());
    return *gPool;
}

}  // namespace

void setThreadCount(int threads) {
    std::lock_guard<std::mutex> lock(gPoolMutex);
    gRequestedThreads = std::max(0, threads);
    gPool.reset();  // recreated lazily with the new size
}

int threadCount() {
    std::lock_guard<std::mutex> lock(gPoolMutex);
    return resolvedThreads();
}

namespace detail {

void cpuParallelFor(int64_t n, int64_t grain, FunctionRef<void(int64_t, int64_t)> body) {
    if (n <= 0) return;
    grain = std::max<int64_t>(1, grain);
    if (tInsideWorker || n <= grain) {
        body(0, n);
        return;
    }
    ThreadPool& p = pool();
    if (p.size() == 1) {
        body(0, n);
        return;
    }
    // About 8 chunks per thread balances load without much claiming overhead.
    const int64_t target = static_cast<int64_t>(p.size()) * 8;
    const int64_t chunk = std::max(grain, (n + target - 1) / target);
    const int64_t chunks = (n + chunk - 1) / chunk;
    p.run(chunks, [&](int64_t c) {
        const int64_t begin = c * chunk;
        body(begin, std::min(n, begin + chunk));
    });
}

}  // namespace detail
}  // namespace rime::core
