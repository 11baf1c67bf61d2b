#include "undo_stack.h"

#include <memory>
#include <vector>

namespace drapery {

namespace {

// What QUndoStack holds for each step: the real command, shared so the stack can be rebuilt
// without it; while the stack is being rebuilt, the handle neither runs nor merges anything.
class StepHandle final : public QUndoCommand {
public:
    StepHandle(std::shared_ptr<QUndoCommand> real, const bool* replaying)
        : m_real(std::move(real)), m_replaying(replaying) {
        sync();
    }
    void undo() override {
        if (*m_replaying) return;
        m_real->undo();
        sync();
    }
    void redo() override {
        if (*m_replaying) return;
        m_real->redo();
        sync();
    }
    int id() const override { return m_real->id(); }
    bool mergeWith(const QUndoCommand* other) override {
        const auto* h = dynamic_cast<const StepHandle*>(other);
        if (*m_replaying || !h || !m_real->mergeWith(h->m_real.get())) return false;
        sync();
        return true;
    }
    const std::shared_ptr<QUndoCommand>& real() const { return m_real; }

private:
    void sync() {
        setText(m_real->text());
        setObsolete(m_real->isObsolete());
    }
    std::shared_ptr<QUndoCommand> m_real;
    const bool* m_replaying;
};

}  // namespace

UndoStack::UndoStack(QObject* parent) : QUndoStack(parent) {}
UndoStack::~UndoStack() = default;

void UndoStack::push(QUndoCommand* command) {
    QUndoStack::push(new StepHandle(std::shared_ptr<QUndoCommand>(command), &m_replaying));
    enforceBudget();
}

void UndoStack::clear() {
    QUndoStack::clear();
    m_dropped = 0;
}

void UndoStack::beginMacro(const QString& text) {
    ++m_macroDepth;
    QUndoStack::beginMacro(text);
}

void UndoStack::endMacro() {
    QUndoStack::endMacro();
    m_macroDepth = std::max(0, m_macroDepth - 1);
    enforceBudget();
}

void UndoStack::setMemoryBudget(size_t bytes) {
    m_budget = bytes;
    enforceBudget();
}

size_t UndoStack::commandBytes(const QUndoCommand* c) {
    if (!c) return 0;
    if (const auto* h = dynamic_cast<const StepHandle*>(c)) return commandBytes(h->real().get());
    size_t bytes = sizeof(QUndoCommand) + size_t(c->text().size()) * 2;
    if (const auto* f = dynamic_cast<const UndoFootprint*>(c)) bytes += f->undoBytes();
    for (int i = 0; i < c->childCount(); ++i) bytes += commandBytes(c->child(i));
    return bytes;
}

const QUndoCommand* UndoStack::step(int index) const {
    const auto* h = dynamic_cast<const StepHandle*>(command(index));
    return h ? h->real().get() : command(index);
}

size_t UndoStack::memoryUsed() const {
    size_t total = 0;
    for (int i = 0; i < count(); ++i) total += commandBytes(command(i));
    return total;
}

void UndoStack::enforceBudget() {
    if (m_budget == 0 || m_macroDepth > 0 || m_replaying) return;
    std::vector<size_t> sizes(static_cast<size_t>(count()));
    size_t total = 0;
    for (int i = 0; i < count(); ++i) total += sizes[size_t(i)] = commandBytes(command(i));
    if (total <= m_budget) return;
    // First the cheap way: older steps (all but the newest two) store their data compactly.
    for (int i = 0; i + 2 < count() && total > m_budget; ++i) {
        const auto* h = dynamic_cast<const StepHandle*>(command(i));
        auto* f = h ? dynamic_cast<UndoFootprint*>(h->real().get()) : nullptr;
        if (!f) continue;
        f->compactUndo();
        const size_t now = commandBytes(command(i));
        total = total - sizes[size_t(i)] + now;
        sizes[size_t(i)] = now;
    }
    // Then the oldest steps go, keeping the newest done step and every step that can be redone.
    int drop = 0;
    while (total > m_budget && drop + 1 < index()) total -= sizes[size_t(drop++)];
    if (drop > 0) dropOldest(drop);
}

void UndoStack::dropOldest(int drop) {
    std::vector<std::shared_ptr<QUndoCommand>> keep;
    for (int i = drop; i < count(); ++i) {
        const auto* h = dynamic_cast<const StepHandle*>(command(i));
        if (!h) return;  // a step not pushed through push(): leave the stack alone
        keep.push_back(h->real());
    }
    const int current = index() - drop;
    const int clean = cleanIndex() >= drop ? cleanIndex() - drop : -1;
    // Rebuild QUndoStack with the kept steps; handles do nothing meanwhile, so the document is
    // not touched.
    m_replaying = true;
    QUndoStack::clear();
    for (auto& real : keep) QUndoStack::push(new StepHandle(real, &m_replaying));
    if (clean >= 0) {
        setIndex(clean);
        setClean();
    } else {
        resetClean();
    }
    setIndex(current);
    m_replaying = false;
    m_dropped += drop;
    emit stepsDropped(drop, m_budget);
}

}  // namespace drapery
