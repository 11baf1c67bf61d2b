#pragma once
// Two lanes of work for the solver's hot loops. Lane 0 runs on the calling thread; lane 1 on a
// worker thread the Lanes keep for their life, or on the caller after lane 0 when there is one
// thread. Every split of work between the lanes is fixed by the data (index ranges, parts of the
// mesh), never by timing, so what the lanes compute is the same with one thread or two.
//
// The hand-over is a counter the worker spins on for a short while (a sub-step's regions follow
// one another within microseconds) before it sleeps on a condition variable; the caller waits
// for lane 1 by spinning, as the lanes are balanced to finish together.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>

namespace drapery {

// A pause for a spinning wait (the processor's hint, or a yield).
void spinPause();

class Lanes {
public:
    // threads: 1 or 2; 0 (or more than 2) takes this machine's cores, at most 2.
    explicit Lanes(int threads = 0);
    ~Lanes();
    Lanes(const Lanes&) = delete;
    Lanes& operator=(const Lanes&) = delete;

    int threads() const { return m_worker.joinable() ? 2 : 1; }

    // Runs work(0) and work(1) and returns when both have; an exception from either is rethrown
    // here (lane 0's first).
    template <class F>
    void run(F&& work) {
        using W = std::remove_reference_t<F>;
        runErased([](void* w, int lane) { (*static_cast<W*>(w))(lane); },
                  const_cast<void*>(static_cast<const void*>(&work)));
    }

private:
    void runErased(void (*fn)(void*, int), void* context);
    void workerLoop();

    void (*m_fn)(void*, int) = nullptr;
    void* m_context = nullptr;
    std::atomic<uint64_t> m_go{0};    // incremented to start lane 1
    std::atomic<uint64_t> m_done{0};  // set to m_go's value when lane 1 has finished
    std::atomic<bool> m_sleeping{false};
    std::atomic<bool> m_stop{false};
    std::exception_ptr m_error;  // lane 1's, handed back by runErased
    std::mutex m_mutex;
    std::condition_variable m_wake;
    std::thread m_worker;
};

// lanes->run(work), or work(0) then work(1) without lanes.
template <class F>
void runLanes(Lanes* lanes, F&& work) {
    if (lanes) return lanes->run(work);
    work(0);
    work(1);
}

}  // namespace drapery
