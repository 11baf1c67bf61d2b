#include "simulation/lanes.h"

namespace drapery {

namespace {

// About 50-100 microseconds of spinning before the worker sleeps: longer than the gaps between a
// sub-step's parallel regions, shorter than anything a user would see as a busy core.
constexpr int kSpinsBeforeSleep = 20000;

}  // namespace

void spinPause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#else
    std::this_thread::yield();
#endif
}

Lanes::Lanes(int threads) {
    if (threads <= 0 || threads > 2) {
        const unsigned cores = std::thread::hardware_concurrency();
        threads = cores >= 2 ? 2 : 1;
    }
    if (threads == 2) m_worker = std::thread([this] { workerLoop(); });
}

Lanes::~Lanes() {
    if (!m_worker.joinable()) return;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_stop.store(true);
        m_go.fetch_add(1);
    }
    m_wake.notify_one();
    m_worker.join();
}

void Lanes::workerLoop() {
    uint64_t seen = 0;
    for (;;) {
        int spins = 0;
        while (m_go.load() == seen && spins < kSpinsBeforeSleep) {
            spinPause();
            ++spins;
        }
        if (m_go.load() == seen) {
            std::unique_lock<std::mutex> lock(m_mutex);
            m_sleeping.store(true);
            m_wake.wait(lock, [&] { return m_go.load() != seen; });
            m_sleeping.store(false);
        }
        seen = m_go.load();
        if (m_stop.load()) return;
        try {
            m_fn(m_context, 1);
        } catch (...) {
            m_error = std::current_exception();
        }
        m_done.store(seen);
    }
}

void Lanes::runErased(void (*fn)(void*, int), void* context) {
    if (!m_worker.joinable()) {
        fn(context, 0);
        fn(context, 1);
        return;
    }
    m_fn = fn;
    m_context = context;
    m_error = nullptr;
    // Sequentially consistent: either the worker sees the new counter before it sleeps, or the
    // caller sees it asleep and wakes it.
    const uint64_t generation = m_go.fetch_add(1) + 1;
    if (m_sleeping.load()) {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_wake.notify_one();
    }
    std::exception_ptr mine;
    try {
        fn(context, 0);
    } catch (...) {
        mine = std::current_exception();
    }
    for (int spins = 0; m_done.load() != generation; ++spins) {
        if (spins < kSpinsBeforeSleep)
            spinPause();
        else
            std::this_thread::yield();
    }
    if (mine) std::rethrow_exception(mine);
    if (m_error) std::rethrow_exception(m_error);
}

}  // namespace drapery
