#include "mesh_commands.h"

#include "errors.h"
#include "folds/fold_builder.h"

namespace drapery {

std::optional<std::vector<Fold>> bakedFolds(const Document& doc) {
    if (doc.state().folds.empty()) return std::nullopt;
    std::vector<Fold> folds = doc.state().folds;
    // The record goes with the edit: a baked fold's vertices no longer follow it (and a saved
    // project keeps no record for it, so the document must not either).
    for (Fold& f : folds) bakeFold(f);
    return folds;
}

SetPositionsCommand::SetPositionsCommand(Document* doc, const QString& text, std::vector<Vec3> before,
                                         std::vector<Vec3> after, std::optional<std::vector<Fold>> foldsAfter,
                                         QUndoCommand* parent)
    : DocumentCommand(doc, text, parent),
      m_before(std::move(before)),
      m_after(std::move(after)),
      m_foldsBefore(doc->state().folds),
      m_foldsAfter(std::move(foldsAfter)) {
    if (m_before.size() != doc->mesh().n_vertices() || m_after.size() != m_before.size())
        throw InvalidInputError("position arrays do not match the mesh's vertex count");
}

void SetPositionsCommand::undo() {
    setPositions(mesh(), m_before);
    if (m_foldsAfter) state().folds = m_foldsBefore;
    notify(m_foldsAfter ? Document::Geometry | Document::Folds : Document::ChangeSet(Document::Geometry));
}

void SetPositionsCommand::redo() {
    setPositions(mesh(), m_after);
    if (m_foldsAfter) state().folds = *m_foldsAfter;
    notify(m_foldsAfter ? Document::Geometry | Document::Folds : Document::ChangeSet(Document::Geometry));
}

ReplaceMeshCommand::ReplaceMeshCommand(Document* doc, const QString& text, MeshSnapshot before,
                                       MeshSnapshot after, std::optional<std::vector<Fold>> foldsAfter,
                                       QUndoCommand* parent)
    : DocumentCommand(doc, text, parent),
      m_before(std::move(before)),
      m_after(std::move(after)),
      m_foldsBefore(doc->state().folds),
      m_foldsAfter(std::move(foldsAfter)) {}

void ReplaceMeshCommand::undo() {
    restoreSnapshot(mesh(), m_before);
    Document::ChangeSet changes = Document::Topology | Document::Geometry | Document::Pins;
    if (m_foldsAfter) {
        state().folds = m_foldsBefore;
        changes |= Document::Folds;
    }
    notify(changes);
}

void ReplaceMeshCommand::redo() {
    if (m_prebuilt) {
        mesh() = std::move(*m_prebuilt);
        m_prebuilt.reset();
    } else {
        restoreSnapshot(mesh(), m_after);
    }
    Document::ChangeSet changes = Document::Topology | Document::Geometry | Document::Pins;
    if (m_foldsAfter) {
        state().folds = *m_foldsAfter;
        changes |= Document::Folds;
    }
    notify(changes);
}

SetPinsCommand::SetPinsCommand(Document* doc, std::vector<int> vertices, bool pin, QUndoCommand* parent)
    : DocumentCommand(doc, pin ? QObject::tr("Pin vertices") : QObject::tr("Unpin vertices"), parent),
      m_pin(pin) {
    const auto& m = doc->mesh();
    for (int v : vertices) {
        if (v < 0 || size_t(v) >= m.n_vertices())
            throw InvalidInputError("vertex " + std::to_string(v) + " does not exist");
        if (m.pinned(VertexHandle(v)) != pin) m_vertices.push_back(v);
    }
    std::sort(m_vertices.begin(), m_vertices.end());
    m_vertices.erase(std::unique(m_vertices.begin(), m_vertices.end()), m_vertices.end());
}

void SetPinsCommand::undo() {
    for (int v : m_vertices) mesh().setPinned(VertexHandle(v), !m_pin);
    notify(Document::Pins);
}

void SetPinsCommand::redo() {
    for (int v : m_vertices) mesh().setPinned(VertexHandle(v), m_pin);
    notify(Document::Pins);
}

}  // namespace drapery
