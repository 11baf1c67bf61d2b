#pragma once
// The import options step: which axis a mesh file is up along, its unit, and for a glTF, FBX or
// COLLADA file of several meshes which are cloth and which bodies. Shown when a mesh (not a
// project) is opened, after it is read, with guesses from the file (the axis and unit it states)
// or from the mesh itself (its openings for the axis, its size for the unit). The choice is
// remembered between imports (settings import/up, import/unit); "Don't ask again" skips the step,
// the remembered choice then applies (import/ask; File → Ask Import Options turns it back on).

#include <QDialog>
#include <optional>

#include "document.h"
#include "geometry/orient.h"
#include "mesh/mesh_stats.h"

class QCheckBox;
class QComboBox;
class QDialogButtonBox;

namespace drapery {

struct ImportChoice {
    UpAxis up;                         // the axis the file is up along
    const LengthUnit* unit = nullptr;  // null: the file's own, else guessed from the size
    std::vector<MeshRole> roles;       // a scene's meshes; empty: keep the roles read with
};

ImportChoice rememberedImportChoice();
// `choice` with what the file states in its place: a glTF, FBX or COLLADA file's up axis and unit
// win over the ones remembered from other files.
ImportChoice withFileFrame(const Document::Opened& opened, ImportChoice choice);
bool askOnImport();
void rememberImportChoice(const ImportChoice& choice, bool ask);

// Builds a scene again when its roles changed (Document::rebuild), turns an imported document
// from `up` to +Y and sets its unit (the file's or the guess when none is chosen).
void applyImportChoice(Document::Opened& opened, const ImportChoice& choice);

class ImportOptionsDialog : public QDialog {
    Q_OBJECT
public:
    ImportOptionsDialog(const QString& fileName, const Document::Opened& opened,
                        const ImportChoice& remembered, QWidget* parent = nullptr);
    ImportChoice choice() const;
    bool dontAskAgain() const;

private:
    void updateOk();

    QComboBox* m_up;
    QComboBox* m_unit;
    QCheckBox* m_dontAsk;
    std::vector<QComboBox*> m_roles;  // one per mesh of a scene of several
    QDialogButtonBox* m_buttons = nullptr;
};

}  // namespace drapery
