#pragma once
// The eraser's selection: the faces of the document mesh chosen for erasing, added to by the
// lasso and the brush, grown by a ring, cleared, and erased as one undoable step (paper §3.2.1).
// It is a pending choice, not part of the document: it is not saved or undone, and it empties when
// the mesh's faces change (their indices would no longer mean the same faces).

#include <QObject>
#include <vector>

#include "folds/eraser.h"

namespace drapery {

class Document;

class EraseSelection : public QObject {
    Q_OBJECT
public:
    explicit EraseSelection(QObject* parent = nullptr);

    void setDocument(Document* doc);
    // Adds faces (indices into the document mesh); returns how many were new.
    size_t add(const std::vector<int>& faces);
    void grow();
    void clear();
    std::vector<int> faces() const;
    size_t count() const { return m_count; }
    // Erases the selected faces with these parameters (one undo step); false, with failed()
    // emitted, when it is refused. The selection empties with the mesh's new topology.
    bool erase(const EraseParams& params);

signals:
    void changed();
    void message(const QString& text, int timeoutMs);
    void failed(const QString& title, const QString& message);

private:
    void announce();
    Document* m_doc = nullptr;
    std::vector<char> m_selected;  // per face
    size_t m_count = 0;
    QMetaObject::Connection m_changed, m_replaced;
};

}  // namespace drapery
