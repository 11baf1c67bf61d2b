#pragma once
// UndoStack: Qt's QUndoStack (so QUndoView and the undo/redo actions work unchanged) with a
// memory budget. Every pushed command is held through a small handle, which lets the stack do
// what QUndoStack cannot: drop its oldest steps. When the steps' memory exceeds the budget, old
// steps are first asked to store their data compactly (losslessly), then the oldest ones are
// dropped until the rest fits; the newest step is always kept, and steps that can be redone are
// never dropped. `stepsDropped` tells the History dock.
//
// Commands report their memory through UndoFootprint; others count as a few bytes.

#include <QUndoStack>
#include <cstddef>

namespace drapery {

// The default budget (the editor's setting "undo/budgetMB" overrides it).
inline constexpr size_t kDefaultUndoBudgetMB = 300;

class UndoFootprint {
public:
    virtual ~UndoFootprint() = default;
    // Bytes this step holds for undo and redo.
    virtual size_t undoBytes() const = 0;
    // Stores the step's data more compactly, without losing a bit (called on older steps when
    // memory is short; undo and redo may become a little slower).
    virtual void compactUndo() {}
};

class UndoStack : public QUndoStack {
    Q_OBJECT
public:
    explicit UndoStack(QObject* parent = nullptr);
    ~UndoStack() override;

    // Hide QUndoStack's non-virtual members of the same names: every command goes through the
    // handle and the budget. Call them on an UndoStack (Document::undoStack() returns one).
    void push(QUndoCommand* command);
    void clear();
    void beginMacro(const QString& text);
    void endMacro();

    // 0: unlimited. Applied at once.
    void setMemoryBudget(size_t bytes);
    size_t memoryBudget() const { return m_budget; }
    // The memory the steps hold now.
    size_t memoryUsed() const;
    // Steps dropped since the stack was last cleared.
    int droppedSteps() const { return m_dropped; }

    // The memory of one command and its children.
    static size_t commandBytes(const QUndoCommand* command);
    // The command a step runs (what was pushed), or nullptr.
    const QUndoCommand* step(int index) const;

signals:
    void stepsDropped(int count, size_t budget);

private:
    void enforceBudget();
    void dropOldest(int count);

    size_t m_budget = 0;
    int m_dropped = 0;
    int m_macroDepth = 0;
    bool m_replaying = false;  // rebuilding the stack: handles do nothing
};

}  // namespace drapery
