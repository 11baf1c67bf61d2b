#pragma once
// Base of every Drapery command: the only holder of the Document's edit key.

#include "document.h"

#include <QUndoCommand>

namespace drapery {

class DocumentCommand : public QUndoCommand {
public:
    DocumentCommand(Document* doc, const QString& text, QUndoCommand* parent = nullptr)
        : QUndoCommand(text, parent), m_doc(doc) {}

protected:
    Document* document() const { return m_doc; }
    ClothMesh& mesh() const { return m_doc->mesh(EditKey()); }
    ProjectState& state() const { return m_doc->state(EditKey()); }
    void notify(Document::ChangeSet changes) const { m_doc->notify(changes, EditKey()); }

private:
    Document* m_doc;
};

}  // namespace drapery
