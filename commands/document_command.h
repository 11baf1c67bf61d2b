#pragma once
// Base of every Drapery command: the only holder of the Document's edit key.

#include <QUndoCommand>
#include <vector>

#include "document.h"

namespace drapery {

class DocumentCommand : public QUndoCommand, public UndoFootprint {
public:
    DocumentCommand(Document* doc, const QString& text, QUndoCommand* parent = nullptr)
        : QUndoCommand(text, parent), m_doc(doc) {}
    // Commands holding more than a few bytes say how much (UndoStack's memory budget).
    size_t undoBytes() const override { return 0; }

protected:
    Document* document() const { return m_doc; }
    ClothMesh& mesh() const { return m_doc->mesh(EditKey()); }
    ProjectState& state() const { return m_doc->state(EditKey()); }
    void notify(Document::ChangeSet changes) const { m_doc->notify(changes, EditKey()); }

private:
    Document* m_doc;
};

// The memory a fold list holds (its strokes and construction records).
size_t foldsBytes(const std::vector<Fold>& folds);

}  // namespace drapery
