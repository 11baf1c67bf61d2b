#pragma once
// The two undo kinds of STYLE.md rule 3.
//
// SetPositionsCommand: the vertices only moved (simulation, smoothing, profile edits); it keeps
// the old and new position arrays. ReplaceMeshCommand: the topology changed (remesh, sketch,
// erase); it keeps exact snapshots of the mesh before and after, and the fold list with them.
// Both are handed their "after" state already computed (rule 2): redo only applies it, so redo
// after undo is bit-identical by construction.

#include <QByteArray>
#include <optional>

#include "document_command.h"

namespace drapery {

class SetPositionsCommand : public DocumentCommand {
public:
    // \pre before.size() == after.size() == the document's vertex count
    SetPositionsCommand(Document* doc, const QString& text, std::vector<Vec3> before,
                        std::vector<Vec3> after,
                        std::optional<std::vector<Fold>> foldsAfter = std::nullopt,
                        QUndoCommand* parent = nullptr);
    void undo() override;
    void redo() override;
    size_t undoBytes() const override;
    // Keeps only the vertices that moved (when fewer than half did), bit for bit.
    void compactUndo() override;

protected:
    bool compacted() const { return m_compact; }
    std::vector<Vec3> m_before, m_after;  // every vertex (empty once compacted)
    std::vector<Fold> m_foldsBefore;
    std::optional<std::vector<Fold>> m_foldsAfter;

private:
    void apply(const std::vector<Vec3>& full, const std::vector<Vec3>& moved);
    bool m_compact = false;
    std::vector<uint32_t> m_moved;                  // compacted: the vertices that moved ...
    std::vector<Vec3> m_movedBefore, m_movedAfter;  // ... and where they were and went
};

// The fold list with every fold marked baked by `why`: what remeshing and smoothing leave.
std::optional<std::vector<Fold>> bakedFolds(const Document& doc, const std::string& why);

class ReplaceMeshCommand : public DocumentCommand {
public:
    ReplaceMeshCommand(Document* doc, const QString& text, MeshSnapshot before, MeshSnapshot after,
                       std::optional<std::vector<Fold>> foldsAfter = std::nullopt,
                       QUndoCommand* parent = nullptr);
    void undo() override;
    void redo() override;
    size_t byteSize() const { return m_before.byteSize() + m_after.byteSize(); }
    size_t undoBytes() const override;
    // Keeps both snapshots deflated (zlib over Drapery's binary mesh encoding), bit for bit.
    void compactUndo() override;
    // The "after" mesh already built (restoreSnapshot(after) would give it bit for bit): the first
    // redo moves it in instead of rebuilding it from the snapshot.
    void setPrebuilt(ClothMesh mesh) { m_prebuilt = std::move(mesh); }

private:
    MeshSnapshot m_before, m_after;
    QByteArray m_packedBefore, m_packedAfter;  // compacted: the snapshots, deflated
    std::optional<ClothMesh> m_prebuilt;
    std::vector<Fold> m_foldsBefore;
    std::optional<std::vector<Fold>> m_foldsAfter;
};

// Pins or unpins a set of vertices (by index).
class SetPinsCommand : public DocumentCommand {
public:
    SetPinsCommand(Document* doc, std::vector<int> vertices, bool pin,
                   QUndoCommand* parent = nullptr);
    void undo() override;
    void redo() override;
    bool changesAnything() const { return !m_vertices.empty(); }
    size_t undoBytes() const override { return m_vertices.size() * sizeof(int); }

private:
    std::vector<int> m_vertices;  // only those whose flag actually changes
    bool m_pin;
};

}  // namespace drapery
