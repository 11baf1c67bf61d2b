#pragma once
// SimulationRunner: runs a ClothSolver on a worker thread (STYLE.md rule 6) at up to 60 frames a
// second of wall time, so the cloth moves at its natural speed; the GUI polls latest() at display
// rate. Parameter changes reach the running solver between frames. When the run ends (its frame
// count reached, stopped, or diverged) finished() is emitted on the GUI thread with the final
// positions; nothing touches the Document here — the caller turns the result into a command.

#include <QObject>
#include <QString>
#include <atomic>
#include <mutex>
#include <optional>
#include <thread>

#include "simulation/cloth_solver.h"

namespace drapery {

class SimulationRunner : public QObject {
    Q_OBJECT
public:
    explicit SimulationRunner(QObject* parent = nullptr);
    ~SimulationRunner() override;

    // frames == 0 runs until stop(). Throws InvalidInputError (bad parameters or bodies) before
    // anything starts. realTime == false runs as fast as it can (tests, "Step").
    void start(const ClothMesh& mesh, const ClothParams& params,
               const std::vector<Collider>& colliders, int frames, bool realTime = true);
    void stop();
    bool running() const { return m_running.load(); }
    void setParams(const ClothParams& params);
    // The newest frame since the last call, if any.
    bool latest(std::vector<Vec3>& positions, SimulationStats& stats);
    // Blocks until the worker has ended (for tests and shutdown); finished() is still queued.
    void wait();

signals:
    // diverged: the run failed and message says why; positions are then the pre-run ones.
    void finished(const std::vector<drapery::Vec3>& positions, bool diverged,
                  const QString& message);

private:
    void run(int frames, bool realTime);

    std::unique_ptr<ClothSolver> m_solver;
    std::thread m_thread;
    std::atomic<bool> m_running{false}, m_stop{false};
    std::mutex m_mutex;  // guards the fields below
    std::optional<ClothParams> m_pending;
    std::vector<Vec3> m_latest, m_start;
    SimulationStats m_stats;
    bool m_fresh = false;
};

}  // namespace drapery
