#pragma once
// The import options step: which axis a mesh file is up along, and its unit. Shown when a mesh
// (not a project) is opened, after it is read, with guesses from the mesh itself (its openings
// for the axis, its size for the unit). The choice is remembered between imports (settings
// import/up, import/unit); "Don't ask again" skips the step, the remembered choice then applies
// (import/ask; File → Ask Import Options turns it back on).

#include <QDialog>
#include <optional>

#include "document.h"
#include "geometry/orient.h"
#include "mesh/mesh_stats.h"

class QCheckBox;
class QComboBox;

namespace drapery {

struct ImportChoice {
    UpAxis up;                         // the axis the file is up along
    const LengthUnit* unit = nullptr;  // null: guessed from the size
};

ImportChoice rememberedImportChoice();
bool askOnImport();
void rememberImportChoice(const ImportChoice& choice, bool ask);

// Turns an imported document from `up` to +Y and sets its unit (the guess when none is chosen).
void applyImportChoice(Document::Opened& opened, const ImportChoice& choice);

class ImportOptionsDialog : public QDialog {
    Q_OBJECT
public:
    ImportOptionsDialog(const QString& fileName, const ClothMesh& mesh,
                        const ImportChoice& remembered, QWidget* parent = nullptr);
    ImportChoice choice() const;
    bool dontAskAgain() const;

private:
    QComboBox* m_up;
    QComboBox* m_unit;
    QCheckBox* m_dontAsk;
};

}  // namespace drapery
