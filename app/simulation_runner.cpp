#include "simulation_runner.h"

#include <QMetaObject>
#include <chrono>

#include "errors.h"

namespace drapery {

SimulationRunner::SimulationRunner(QObject* parent) : QObject(parent) {
    qRegisterMetaType<std::vector<drapery::Vec3>>("std::vector<drapery::Vec3>");
}

SimulationRunner::~SimulationRunner() {
    m_stop = true;
    if (m_thread.joinable()) m_thread.join();
}

void SimulationRunner::start(const ClothMesh& mesh, const ClothParams& params,
                             const std::vector<Collider>& colliders, int frames, bool realTime) {
    if (m_running) throw InvalidInputError("a simulation is already running");
    if (m_thread.joinable()) m_thread.join();
    m_solver = std::make_unique<ClothSolver>(mesh, params, colliders);  // throws on bad input
    m_start = positions(mesh);
    m_stop = false;
    m_running = true;
    m_fresh = false;
    m_thread = std::thread([this, frames, realTime] { run(frames, realTime); });
}

void SimulationRunner::run(int frames, bool realTime) {
    using Clock = std::chrono::steady_clock;
    const auto frameTime = std::chrono::microseconds(16667);
    auto next = Clock::now();
    bool diverged = false;
    QString message;
    std::vector<Vec3> out;
    try {
        for (int i = 0; (frames == 0 || i < frames) && !m_stop; ++i) {
            {
                std::lock_guard lock(m_mutex);
                if (m_pending) {
                    m_solver->setParams(*m_pending);
                    m_pending.reset();
                }
            }
            m_solver->frame();
            m_solver->positions(out);
            {
                std::lock_guard lock(m_mutex);
                m_latest.swap(out);
                m_stats = m_solver->stats();
                m_fresh = true;
            }
            if (realTime) {
                next += frameTime;
                const auto now = Clock::now();
                if (next > now)
                    std::this_thread::sleep_until(next);
                else
                    next = now;
            }
        }
    } catch (const std::exception& e) {
        diverged = true;
        message = QString::fromStdString(e.what());
    }
    std::vector<Vec3> result;
    {
        std::lock_guard lock(m_mutex);
        result =
            diverged ? m_start : (m_solver->stats().frames > 0 ? m_solver->positions() : m_start);
    }
    m_running = false;
    QMetaObject::invokeMethod(
        this,
        [this, result = std::move(result), diverged, message] {
            emit finished(result, diverged, message);
        },
        Qt::QueuedConnection);
}

void SimulationRunner::stop() {
    m_stop = true;
}

void SimulationRunner::wait() {
    if (m_thread.joinable()) m_thread.join();
}

void SimulationRunner::setParams(const ClothParams& params) {
    validateClothParams(params);
    std::lock_guard lock(m_mutex);
    m_pending = params;
}

bool SimulationRunner::latest(std::vector<Vec3>& positions, SimulationStats& stats) {
    std::lock_guard lock(m_mutex);
    if (!m_fresh) return false;
    positions = m_latest;
    stats = m_stats;
    m_fresh = false;
    return true;
}

}  // namespace drapery
