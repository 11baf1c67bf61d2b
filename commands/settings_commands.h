#pragma once
// Undoable parameter changes. Consecutive changes of the same parameter block by the same action
// (a slider drag: same block, same step name) merge into one step; a different action on the
// same block (a style change, then a toggle) is a step of its own. A merge that ends where it
// started makes the step obsolete.

#include <type_traits>

#include "cloth_param_table.h"
#include "command_ids.h"
#include "document_command.h"

namespace drapery {

template <typename T, T ProjectState::*Member, int Id, unsigned Change>
class SetStateValueCommand : public DocumentCommand {
public:
    // Throws InvalidInputError, before anything is pushed, for a value the document cannot hold
    // (simulation parameters beyond the parameter table's limits).
    SetStateValueCommand(Document* doc, const QString& text, T value,
                         QUndoCommand* parent = nullptr)
        : DocumentCommand(doc, text, parent),
          m_before(doc->state().*Member),
          m_after(std::move(value)) {
        if constexpr (std::is_same_v<T, ClothParams>) validateClothParams(m_after);
    }
    void undo() override { apply(m_before); }
    void redo() override {
        apply(m_after);
        setObsolete(m_before == m_after);
    }
    int id() const override { return Id; }
    size_t undoBytes() const override { return 2 * valueBytes(m_before); }
    bool mergeWith(const QUndoCommand* other) override {
        if (other->id() != id() || other->text() != text()) return false;
        m_after = static_cast<const SetStateValueCommand*>(other)->m_after;
        setObsolete(m_before == m_after);
        return true;
    }

private:
    static size_t valueBytes(const T& v) {
        if constexpr (std::is_same_v<T, std::vector<Collider>>) {
            size_t bytes = 0;
            for (const Collider& c : v)
                bytes += sizeof(Collider) + c.points.size() * sizeof(Vec3) + c.faces.size() * 12;
            return bytes;
        } else if constexpr (std::is_same_v<T, std::vector<CameraBookmark>>) {
            return v.size() * sizeof(CameraBookmark);
        } else {
            return sizeof(T);  // the overlay's image is shared between steps, not copied
        }
    }
    void apply(const T& value) {
        state().*Member = value;
        notify(Document::ChangeSet(Change));
    }
    T m_before, m_after;
};

using SetClothParamsCommand =
    SetStateValueCommand<ClothParams, &ProjectState::cloth, kSetClothParamsId, Document::Settings>;
using SetCollidersCommand = SetStateValueCommand<std::vector<Collider>, &ProjectState::colliders,
                                                 kSetCollidersId, Document::Colliders>;
// Bookmarks never merge (id -1): each save or removal is its own step.
using SetBookmarksCommand = SetStateValueCommand<std::vector<CameraBookmark>,
                                                 &ProjectState::bookmarks, -1, Document::Render>;
// Moving, scaling or fading the sketch overlay merges per drag; importing or removing it does not.
using SetOverlayCommand =
    SetStateValueCommand<SketchOverlay, &ProjectState::overlay, kSetOverlayId, Document::Overlay>;
using ReplaceOverlayCommand =
    SetStateValueCommand<SketchOverlay, &ProjectState::overlay, -1, Document::Overlay>;
using SetRenderSettingsCommand = SetStateValueCommand<RenderSettings, &ProjectState::render,
                                                      kSetRenderSettingsId, Document::Render>;

}  // namespace drapery
