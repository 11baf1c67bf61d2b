#include "simulation_controller.h"

#include <QTimer>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

#include "background_jobs.h"
#include "cloth_view.h"
#include "document.h"
#include "errors.h"
#include "simulation/cloth_solver.h"
#include "simulation_commands.h"
#include "simulation_panel.h"

namespace drapery {

namespace {
// The solver's cost on this kind of machine (drapery-bench: the default skirt's sub-step, 6600
// vertices, about 145 µs), for the estimate a stiff run shows before it starts.
constexpr double kSecondsPerVertexStep = 22e-9;
constexpr int kManySubsteps = 100;

QString duration(double seconds) {
    if (seconds < 90) return QObject::tr("%1 s").arg(std::max(1, int(std::lround(seconds))));
    if (seconds < 5400) return QObject::tr("%1 minutes").arg(int(std::lround(seconds / 60)));
    return QObject::tr("%1 hours").arg(seconds / 3600, 0, 'f', 1);
}
}  // namespace

// What the worker and the GUI thread share during a run.
struct SimulationController::Run {
    std::unique_ptr<ClothSolver> solver;
    std::vector<Vec3> start;
    std::mutex mutex;  // guards the fields below
    std::optional<ClothParams> pending;
    std::vector<Vec3> latest;
    SimulationStats stats;
    bool fresh = false;
    bool discarded = false;  // the cloth changed under the run
    std::vector<Vec3> result;
};

SimulationController::SimulationController(Document* doc, ClothView* view, SimulationPanel* panel,
                                           BackgroundJobs* jobs, QObject* parent)
    : QObject(parent),
      m_doc(doc),
      m_view(view),
      m_panel(panel),
      m_jobs(jobs),
      m_frameTimer(new QTimer(this)) {
    m_frameTimer->setInterval(16);
    connect(m_frameTimer, &QTimer::timeout, this, &SimulationController::showFrame);
    connect(doc, &Document::changed, this,
            [this](Document::ChangeSet c) { onDocumentChanged(unsigned(c)); });
    connect(doc, &Document::replaced, this, [this] {
        if (m_run) {
            m_run->discarded = true;
            stop();
        }
    });
}

SimulationController::~SimulationController() = default;

bool SimulationController::start(int frames, bool realTime) {
    if (m_run || m_jobs->busy()) return false;
    auto run = std::make_shared<Run>();
    try {
        run->solver = std::make_unique<ClothSolver>(m_doc->mesh(), m_doc->state().cloth,
                                                    m_doc->state().colliders);
    } catch (const std::exception& e) {
        emit failed(tr("Cannot simulate"), QString::fromStdString(e.what()));
        return false;
    }
    // A stiff cloth needs many sub-steps a frame: say what the run will cost before it starts.
    const int substeps = run->solver->stats().substeps;
    const double seconds =
        double(std::max(frames, 1)) * substeps * m_doc->mesh().n_vertices() * kSecondsPerVertexStep;
    if (substeps >= kManySubsteps && m_confirm) {
        const QString cost =
            frames > 0 ? tr("a run of %1 frames takes about %2").arg(frames).arg(duration(seconds))
                       : tr("each frame takes about %1").arg(duration(seconds));
        if (!m_confirm(tr("At k = %1 the cloth needs %2 sub-steps a frame: %3 (Stop ends it "
                          "early and keeps it). Run it?")
                           .arg(m_doc->state().cloth.k, 0, 'g', 4)
                           .arg(substeps)
                           .arg(cost)))
            return false;
    }
    run->start = positions(m_doc->mesh());
    Job job;
    job.title = tr("Simulation");
    job.cancelKeepsResult = true;  // Stop keeps the run
    job.work = [run, frames, realTime](JobControl& control) {
        using Clock = std::chrono::steady_clock;
        const auto frameTime = std::chrono::microseconds(16667);
        auto next = Clock::now();
        std::vector<Vec3> out;
        try {
            for (int i = 0; (frames == 0 || i < frames) && !control.cancelled(); ++i) {
                {
                    std::lock_guard lock(run->mutex);
                    if (run->pending) run->solver->setParams(*run->pending);
                    run->pending.reset();
                }
                run->solver->frame();
                run->solver->positions(out);
                {
                    std::lock_guard lock(run->mutex);
                    run->latest.swap(out);
                    run->stats = run->solver->stats();
                    run->fresh = true;
                }
                if (frames > 0) control.progress(double(i + 1) / frames);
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
            throw SimulationDiverged(std::string(e.what()) +
                                     ". The cloth is as it was before the run.");
        }
        run->result = run->solver->stats().frames > 0 ? run->solver->positions() : run->start;
    };
    job.finish = [this, run]() -> JobResult {
        showFrame();  // the last frame's figures, if the timer has not shown them yet
        if (run->discarded)
            return {nullptr, tr("The cloth changed during the run; the run was discarded")};
        m_applying = true;
        return {makeSimulateCommand(m_doc, run->result),
                tr("Simulated; Ctrl+Z undoes the whole run")};
    };
    job.after = [this](bool) {
        m_applying = false;
        m_frameTimer->stop();
        m_run.reset();
        m_panel->setRunning(false);
        m_view->showPreview({});
        emit finished();
    };
    m_run = run;
    if (!m_jobs->start(std::move(job), m_doc)) {
        m_run.reset();
        return false;
    }
    m_panel->setRunning(true);
    m_frameTimer->start();
    // A cloth with no pins and no bodies only falls: say so, as an imported mesh starts that way.
    const auto& colliders = m_doc->state().colliders;
    const bool held =
        m_doc->mesh().pinnedCount() > 0 || std::any_of(colliders.begin(), colliders.end(),
                                                       [](const Collider& c) { return c.enabled; });
    emit message(held ? tr("Simulating… (Stop or Space ends the run; it becomes one undo step)")
                      : tr("Simulating, but nothing holds the cloth (no pins, no bodies): it "
                           "falls freely. Pin vertices with the Pin Tool (P) or add a body under "
                           "Simulation → Bodies."),
                 held ? 4000 : 12000);
    return true;
}

void SimulationController::stop() {
    if (m_run) m_jobs->cancel();
}

void SimulationController::finishNow() {
    if (!m_run) return;
    stop();
    m_jobs->waitForAll();
}

void SimulationController::showFrame() {
    if (!m_run) return;
    std::vector<Vec3> p;
    SimulationStats stats;
    {
        std::lock_guard lock(m_run->mutex);
        if (!m_run->fresh) return;
        p = m_run->latest;
        stats = m_run->stats;
        m_run->fresh = false;
    }
    m_view->showPreview(p);
    showStats(stats);
}

void SimulationController::showStats(const SimulationStats& stats) {
    m_panel->setStatus(tr("Frame %1 · %2 sub-steps · stretch %3 · energy %4 J")
                           .arg(stats.frames)
                           .arg(stats.substeps)
                           .arg(stats.maxStretch, 0, 'f', 3)
                           .arg(stats.kineticEnergy, 0, 'g', 3));
}

void SimulationController::onDocumentChanged(unsigned changes) {
    const Document::ChangeSet c(changes);
    if (m_run && (c & Document::Settings)) {
        // Validated by the parameter command; the solver takes it between two frames.
        std::lock_guard lock(m_run->mutex);
        m_run->pending = m_doc->state().cloth;
    }
    // An edit of the cloth during a run makes the run's result meaningless.
    if (m_run && !m_applying &&
        (c & (Document::Geometry | Document::Topology | Document::Pins | Document::Colliders))) {
        m_run->discarded = true;
        stop();
    }
    // The panel's frame, stretch and energy describe the cloth the last run left; once the cloth
    // is another (an undo of the run, an edit), they go.
    if (!m_run && !m_applying && (c & (Document::Geometry | Document::Topology)))
        m_panel->setStatus(QString());
}

}  // namespace drapery
