#pragma once
// The redo -> undo -> redo harness every command test reuses (STYLE.md rule 10): pushing the
// command must change the document to "after"; undo must restore "before" bit for bit; redo must
// give "after" again bit for bit.

#include <QTest>
#include <QUndoCommand>

#include "document.h"

namespace drapery::test {

struct UndoCheck {
    MeshSnapshot before, after;
    ProjectState stateBefore, stateAfter;
};

// Returns false (with a QTest failure message) if any of the three comparisons fails.
inline bool checkRedoUndoRedo(Document& doc, QUndoCommand* command, UndoCheck* out = nullptr) {
    UndoCheck c;
    c.before = takeSnapshot(doc.mesh());
    c.stateBefore = doc.state();
    const int index = doc.undoStack()->index();
    doc.undoStack()->push(command);  // calls redo()
    if (doc.undoStack()->index() != index + 1) {
        QTest::qFail("the command was not pushed (obsolete or merged)", __FILE__, __LINE__);
        return false;
    }
    c.after = takeSnapshot(doc.mesh());
    c.stateAfter = doc.state();
    doc.undoStack()->undo();
    if (!bitIdentical(takeSnapshot(doc.mesh()), c.before) || !(doc.state() == c.stateBefore)) {
        QTest::qFail("undo did not restore the document bit-exactly", __FILE__, __LINE__);
        return false;
    }
    doc.undoStack()->redo();
    if (!bitIdentical(takeSnapshot(doc.mesh()), c.after) || !(doc.state() == c.stateAfter)) {
        QTest::qFail("redo did not reproduce the document bit-exactly", __FILE__, __LINE__);
        return false;
    }
    if (out) *out = std::move(c);
    return true;
}

}  // namespace drapery::test
