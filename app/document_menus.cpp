#include "document_menus.h"

#include <QActionGroup>
#include <QColorDialog>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <algorithm>
#include <cmath>

#include "cloth_view.h"
#include "document.h"
#include "io/mesh_io.h"
#include "io/scene_import.h"
#include "settings_commands.h"
#include "simulation/colliders.h"

namespace drapery {

QString meshImportFilter() {
    QStringList patterns;
    for (const std::string& ext : supportedMeshExtensions())
        patterns << "*" + QString::fromStdString(ext);
    return QObject::tr("Meshes (%1)").arg(patterns.join(' '));
}

QString meshExportFilter() {
    return QObject::tr(
        "OBJ (*.obj);;glTF binary (*.glb);;glTF (*.gltf);;PLY (*.ply);;"
        "OFF (*.off);;STL (*.stl);;OpenMesh (*.om)");
}

namespace {}  // namespace

RenderActions::RenderActions(Document* doc, QMenu* menu, QWidget* dialogParent)
    : QObject(menu), m_doc(doc) {
    QMenu* style = menu->addMenu(tr("&Style"));
    auto* styles = new QActionGroup(this);
    for (auto [label, value] :
         {std::pair{"&Shaded", RenderStyle::Shaded}, std::pair{"&Flat", RenderStyle::Flat},
          std::pair{"&Toon", RenderStyle::Toon}, std::pair{"&Line Art", RenderStyle::LineArt}}) {
        QAction* a = style->addAction(tr(label));
        a->setCheckable(true);
        a->setChecked(value == RenderSettings{}.style);
        styles->addAction(a);
        const RenderStyle v = value;
        connect(a, &QAction::triggered, this, [this, v] {
            RenderSettings r = m_doc->state().render;
            r.style = v;
            m_doc->undoStack()->push(
                new SetRenderSettingsCommand(m_doc, tr("Change the style"), r));
        });
        connect(m_doc, &Document::changed, a, [this, a, v](Document::ChangeSet c) {
            if (c & Document::Render) a->setChecked(m_doc->state().render.style == v);
        });
    }
    // One colour picker per render colour.
    struct ColourChoice {
        const char* label;
        const char* step;
        Color RenderSettings::*member;
    };
    const ColourChoice choices[] = {
        {"Background &Colour…", "Change the background", &RenderSettings::background},
        {"Cloth Colour…", "Change the cloth colour", &RenderSettings::clothFront},
        {"Back Side Colour…", "Change the back colour", &RenderSettings::clothBack}};
    for (const ColourChoice& choice : choices) {
        menu->addAction(tr(choice.label), this, [this, choice, dialogParent] {
            const Color& now = m_doc->state().render.*choice.member;
            const QColor c = QColorDialog::getColor(
                QColor::fromRgbF(float(now[0]), float(now[1]), float(now[2])), dialogParent,
                tr(choice.label).remove('&').remove(QChar(0x2026)));
            if (!c.isValid()) return;
            RenderSettings r = m_doc->state().render;
            r.*choice.member = {c.redF(), c.greenF(), c.blueF()};
            m_doc->undoStack()->push(new SetRenderSettingsCommand(m_doc, tr(choice.step), r));
        });
    }
    // Render switches kept in the document (undoable, saved).
    struct RenderToggle {
        const char* label;
        const char* step;
        bool RenderSettings::*member;
    };
    for (const RenderToggle& t :
         {RenderToggle{"&Ambient Occlusion", "Toggle ambient occlusion",
                       &RenderSettings::ambientOcclusion},
          RenderToggle{"Cast &Shadows", "Toggle shadows", &RenderSettings::castShadows},
          RenderToggle{"Fold &Lines in Line Art", "Toggle fold lines", &RenderSettings::foldLines},
          RenderToggle{"&Drape Lines in Line Art", "Toggle drape lines",
                       &RenderSettings::drapeLines}}) {
        QAction* a = menu->addAction(tr(t.label));
        a->setCheckable(true);
        a->setChecked(RenderSettings{}.*t.member);
        connect(a, &QAction::triggered, this, [this, t](bool on) {
            RenderSettings r = m_doc->state().render;
            r.*t.member = on;
            m_doc->undoStack()->push(new SetRenderSettingsCommand(m_doc, tr(t.step), r));
        });
        connect(m_doc, &Document::changed, a, [this, a, t](Document::ChangeSet c) {
            if (c & Document::Render) a->setChecked(m_doc->state().render.*t.member);
        });
    }
    menu->addAction(tr("Light &Intensity…"), this, [this, dialogParent] {
        bool ok = false;
        const double v = QInputDialog::getDouble(
            dialogParent, tr("Light intensity"), tr("Key light intensity (1 = default):"),
            m_doc->state().render.lightIntensity, 0.05, 4.0, 2, &ok);
        if (!ok) return;
        RenderSettings r = m_doc->state().render;
        r.lightIntensity = v;
        m_doc->undoStack()->push(
            new SetRenderSettingsCommand(m_doc, tr("Change the light intensity"), r));
    });
    menu->addAction(tr("T&oon Bands…"), this, [this, dialogParent] {
        ToonBandsDialog dialog(m_doc->state().render, dialogParent);
        if (dialog.exec() != QDialog::Accepted) return;
        RenderSettings r = m_doc->state().render;
        dialog.apply(r);
        if (r == m_doc->state().render) return;
        m_doc->undoStack()->push(
            new SetRenderSettingsCommand(m_doc, tr("Change the toon bands"), r));
    });
}

ToonBandsDialog::ToonBandsDialog(const RenderSettings& render, QWidget* parent)
    : QDialog(parent), m_bands(new QSpinBox(this)), m_softness(new QSlider(Qt::Horizontal, this)) {
    setWindowTitle(tr("Toon Bands"));
    m_bands->setObjectName("ToonBands");
    m_bands->setRange(2, 8);
    m_bands->setValue(std::clamp(render.toonBands, 2, 8));
    m_softness->setObjectName("ToonSoftness");
    m_softness->setRange(0, 100);
    m_softness->setValue(int(std::lround(std::clamp(render.toonSoftness, 0.0, 1.0) * 100)));
    m_softness->setToolTip(
        tr("How wide a band's edge is: crisp at the left, a smooth blend of "
           "the bands at the right"));
    auto* soft = new QHBoxLayout;
    soft->addWidget(new QLabel(tr("Crisp"), this));
    soft->addWidget(m_softness, 1);
    soft->addWidget(new QLabel(tr("Smooth"), this));
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    auto* form = new QFormLayout(this);
    form->addRow(tr("Bands"), m_bands);
    form->addRow(tr("Edge softness"), soft);
    form->addRow(buttons);
}

void ToonBandsDialog::apply(RenderSettings& render) const {
    render.toonBands = m_bands->value();
    render.toonSoftness = m_softness->value() / 100.0;
}

BookmarksMenu::BookmarksMenu(Document* doc, ClothView* view, QWidget* parent)
    : QMenu(tr("Boo&kmarks"), parent), m_doc(doc), m_view(view) {
    connect(doc, &Document::changed, this, [this](Document::ChangeSet c) {
        if (c & Document::Render) rebuild();
    });
    connect(doc, &Document::replaced, this, &BookmarksMenu::rebuild);
    rebuild();
}

void BookmarksMenu::rebuild() {
    clear();
    addAction(tr("&Save This View…"), this, [this] {
        bool ok = false;
        const QString name =
            QInputDialog::getText(parentWidget(), tr("Save view"), tr("Name:"), QLineEdit::Normal,
                                  tr("View %1").arg(m_doc->state().bookmarks.size() + 1), &ok);
        if (ok) add(name);
    });
    const auto& marks = m_doc->state().bookmarks;
    if (!marks.empty()) addSeparator();
    for (size_t i = 0; i < marks.size(); ++i) {
        const int index = int(i);
        QAction* go =
            addAction(QString::fromStdString(marks[i].name), this, [this, index] { goTo(index); });
        if (i < 9) go->setShortcut(QKeySequence(QString("Alt+%1").arg(i + 1)));
    }
    if (!marks.empty()) {
        QMenu* removal = addMenu(tr("&Remove"));
        for (size_t i = 0; i < marks.size(); ++i) {
            const int index = int(i);
            removal->addAction(QString::fromStdString(marks[i].name), this,
                               [this, index] { remove(index); });
        }
    }
}

bool BookmarksMenu::add(const QString& name) {
    if (name.trimmed().isEmpty()) return false;
    auto marks = m_doc->state().bookmarks;
    marks.push_back({name.trimmed().toStdString(), m_view->camera()});
    m_doc->undoStack()->push(new SetBookmarksCommand(m_doc, tr("Save view"), marks));
    return true;
}

bool BookmarksMenu::goTo(int index) {
    const auto& marks = m_doc->state().bookmarks;
    if (index < 0 || size_t(index) >= marks.size()) return false;
    m_view->setCamera(marks[size_t(index)].camera);
    return true;
}

bool BookmarksMenu::remove(int index) {
    auto marks = m_doc->state().bookmarks;
    if (index < 0 || size_t(index) >= marks.size()) return false;
    marks.erase(marks.begin() + index);
    m_doc->undoStack()->push(new SetBookmarksCommand(m_doc, tr("Remove view"), marks));
    return true;
}

BodiesMenu::BodiesMenu(Document* doc, QWidget* parent) : QMenu(tr("&Bodies"), parent), m_doc(doc) {
    connect(doc, &Document::changed, this, [this](Document::ChangeSet c) {
        if (c & Document::Colliders) rebuild();
    });
    connect(doc, &Document::replaced, this, &BodiesMenu::rebuild);
    rebuild();
}

void BodiesMenu::rebuild() {
    clear();
    const auto& colliders = m_doc->state().colliders;
    for (size_t i = 0; i < colliders.size(); ++i) {
        const Collider& c = colliders[i];
        QAction* a = addAction(QString::fromStdString(c.name.empty() ? "Body" : c.name));
        a->setCheckable(true);
        a->setChecked(c.enabled);
        const int index = int(i);
        connect(a, &QAction::toggled, this, [this, index](bool on) { setBodyEnabled(index, on); });
    }
    if (!colliders.empty()) addSeparator();
    addAction(tr("&Import Body Mesh…"), this, [this] {
        const QString path = QFileDialog::getOpenFileName(parentWidget(), tr("Import a body"),
                                                          QString(), meshImportFilter());
        if (!path.isEmpty()) importBody(path);
    });
}

bool BodiesMenu::setBodyEnabled(int index, bool enabled) {
    auto colliders = m_doc->state().colliders;
    if (index < 0 || size_t(index) >= colliders.size() ||
        colliders[size_t(index)].enabled == enabled)
        return false;
    colliders[size_t(index)].enabled = enabled;
    m_doc->undoStack()->push(new SetCollidersCommand(
        m_doc, enabled ? tr("Enable body") : tr("Disable body"), colliders));
    return true;
}

bool BodiesMenu::importBody(const QString& path) {
    try {
        ImportReport report;
        const std::string file = path.toStdString();
        ClothMesh body;
        if (isSceneFile(file)) {
            // A scene's closed meshes are its bodies; with none, all of it is the body.
            const Scene scene = readScene(file);
            const std::vector<MeshRole> roles = guessRoles(scene);
            const bool closed =
                std::find(roles.begin(), roles.end(), MeshRole::Body) != roles.end();
            body = buildClothMesh(
                mergedSoup(scene, roles, closed ? MeshRole::Body : MeshRole::Cloth), report);
        } else {
            body = importMesh(file, report);
        }
        const MeshSnapshot s = takeSnapshot(body);
        Collider c;
        c.type = ColliderType::Mesh;
        c.name = QFileInfo(path).completeBaseName().toStdString();
        c.points = s.points;
        c.faces = s.faces;
        ColliderSet check({c});  // refuse a body the solver could not use, now
        auto colliders = m_doc->state().colliders;
        colliders.push_back(std::move(c));
        m_doc->undoStack()->push(new SetCollidersCommand(m_doc, tr("Import body"), colliders));
        emit message(
            tr("Body %1 imported (%2 faces)").arg(QFileInfo(path).fileName()).arg(s.faces.size()),
            6000);
        return true;
    } catch (const std::exception& e) {
        emit failed(tr("Cannot import the body"), QString::fromStdString(e.what()));
        return false;
    }
}

RecentFilesMenu::RecentFilesMenu(QWidget* parent) : QMenu(tr("Open &Recent"), parent) {
    rebuild();
}

void RecentFilesMenu::add(const QString& path) {
    constexpr int kMaxRecent = 8;
    QSettings settings;
    QStringList recent = settings.value("recentFiles").toStringList();
    const QString abs = QFileInfo(path).absoluteFilePath();
    recent.removeAll(abs);
    recent.prepend(abs);
    while (recent.size() > kMaxRecent) recent.removeLast();
    settings.setValue("recentFiles", recent);
    rebuild();
}

void RecentFilesMenu::rebuild() {
    clear();
    const QStringList recent = QSettings().value("recentFiles").toStringList();
    for (const QString& path : recent)
        addAction(QFileInfo(path).fileName(), this, [this, path] {
            emit chosen(path);
        })->setToolTip(path);
    setEnabled(!recent.isEmpty());
}

}  // namespace drapery
