#include "mesh_commands.h"

#include <cstring>

#include "errors.h"
#include "folds/fold_builder.h"
#include "io/mesh_binary.h"

namespace drapery {

std::optional<std::vector<Fold>> bakedFolds(const Document& doc, const std::string& why) {
    if (doc.state().folds.empty()) return std::nullopt;
    std::vector<Fold> folds = doc.state().folds;
    // The record goes with the edit: a baked fold's vertices no longer follow it (and a saved
    // project keeps no record for it, so the document must not either).
    for (Fold& f : folds) bakeFold(f, why);
    return folds;
}

SetPositionsCommand::SetPositionsCommand(Document* doc, const QString& text,
                                         std::vector<Vec3> before, std::vector<Vec3> after,
                                         std::optional<std::vector<Fold>> foldsAfter,
                                         QUndoCommand* parent)
    : DocumentCommand(doc, text, parent),
      m_before(std::move(before)),
      m_after(std::move(after)),
      m_foldsBefore(doc->state().folds),
      m_foldsAfter(std::move(foldsAfter)) {
    if (m_before.size() != doc->mesh().n_vertices() || m_after.size() != m_before.size())
        throw InvalidInputError("position arrays do not match the mesh's vertex count");
}

size_t foldsBytes(const std::vector<Fold>& folds) {
    size_t bytes = 0;
    for (const Fold& f : folds) {
        bytes += sizeof(Fold) + f.bakedBy.size() +
                 (f.stroke.size() + f.origins.size() + f.normals.size() + f.sides.size()) *
                     sizeof(Vec3) +
                 (f.chain.size() + f.band.size()) * sizeof(uint32_t) +
                 (f.along.size() + f.across.size() + f.pressure.size() + f.strokePressure.size()) *
                     sizeof(double);
    }
    return bytes;
}

size_t SetPositionsCommand::undoBytes() const {
    return (m_before.size() + m_after.size() + m_movedBefore.size() + m_movedAfter.size()) *
               sizeof(Vec3) +
           m_moved.size() * sizeof(uint32_t) + foldsBytes(m_foldsBefore) +
           (m_foldsAfter ? foldsBytes(*m_foldsAfter) : 0);
}

void SetPositionsCommand::compactUndo() {
    if (m_compact) return;
    std::vector<uint32_t> moved;
    for (size_t i = 0; i < m_before.size(); ++i)
        if (std::memcmp(&m_before[i], &m_after[i], sizeof(Vec3)) != 0) moved.push_back(uint32_t(i));
    if (moved.size() * 2 > m_before.size())
        return;  // a simulation moves everything: nothing to gain
    for (uint32_t i : moved) {
        m_movedBefore.push_back(m_before[i]);
        m_movedAfter.push_back(m_after[i]);
    }
    m_moved = std::move(moved);
    m_before = {};
    m_after = {};
    m_compact = true;
}

void SetPositionsCommand::apply(const std::vector<Vec3>& full, const std::vector<Vec3>& moved) {
    if (!m_compact) {
        setPositions(mesh(), full);
        return;
    }
    ClothMesh& m = mesh();
    for (size_t k = 0; k < m_moved.size(); ++k)
        m.set_point(VertexHandle(int(m_moved[k])), moved[k]);
    m.update_normals();
}

void SetPositionsCommand::undo() {
    apply(m_before, m_movedBefore);
    if (m_foldsAfter) state().folds = m_foldsBefore;
    notify(m_foldsAfter ? Document::Geometry | Document::Folds
                        : Document::ChangeSet(Document::Geometry));
}

void SetPositionsCommand::redo() {
    apply(m_after, m_movedAfter);
    if (m_foldsAfter) state().folds = *m_foldsAfter;
    notify(m_foldsAfter ? Document::Geometry | Document::Folds
                        : Document::ChangeSet(Document::Geometry));
}

ReplaceMeshCommand::ReplaceMeshCommand(Document* doc, const QString& text, MeshSnapshot before,
                                       MeshSnapshot after,
                                       std::optional<std::vector<Fold>> foldsAfter,
                                       QUndoCommand* parent)
    : DocumentCommand(doc, text, parent),
      m_before(std::move(before)),
      m_after(std::move(after)),
      m_foldsBefore(doc->state().folds),
      m_foldsAfter(std::move(foldsAfter)) {}

size_t ReplaceMeshCommand::undoBytes() const {
    return m_before.byteSize() + m_after.byteSize() +
           size_t(m_packedBefore.size() + m_packedAfter.size()) + foldsBytes(m_foldsBefore) +
           (m_foldsAfter ? foldsBytes(*m_foldsAfter) : 0);
}

void ReplaceMeshCommand::compactUndo() {
    if (!m_packedBefore.isEmpty() || m_prebuilt) return;  // packed already, or not yet run
    const auto pack = [](MeshSnapshot& s) {
        const std::string bytes = encodeMesh(s);
        s = {};
        return qCompress(reinterpret_cast<const uchar*>(bytes.data()), qsizetype(bytes.size()), 6);
    };
    m_packedBefore = pack(m_before);
    m_packedAfter = pack(m_after);
}

namespace {

// A snapshot as kept: plain, or deflated by compactUndo.
MeshSnapshot unpack(const MeshSnapshot& plain, const QByteArray& packed) {
    if (packed.isEmpty()) return plain;
    const QByteArray bytes = qUncompress(packed);
    return decodeMesh(std::string_view(bytes.constData(), size_t(bytes.size())), "an undo step");
}

}  // namespace

void ReplaceMeshCommand::undo() {
    if (m_packedBefore.isEmpty())
        restoreSnapshot(mesh(), m_before);
    else
        restoreSnapshot(mesh(), unpack(m_before, m_packedBefore));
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
    } else if (m_packedAfter.isEmpty()) {
        restoreSnapshot(mesh(), m_after);
    } else {
        restoreSnapshot(mesh(), unpack(m_after, m_packedAfter));
    }
    Document::ChangeSet changes = Document::Topology | Document::Geometry | Document::Pins;
    if (m_foldsAfter) {
        state().folds = *m_foldsAfter;
        changes |= Document::Folds;
    }
    notify(changes);
}

SetPinsCommand::SetPinsCommand(Document* doc, std::vector<int> vertices, bool pin,
                               QUndoCommand* parent)
    : DocumentCommand(doc, pin ? QObject::tr("Pin vertices") : QObject::tr("Unpin vertices"),
                      parent),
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
