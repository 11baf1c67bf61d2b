#include "import_options.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QTableWidget>
#include <QVBoxLayout>
#include <algorithm>

#include "io/project_io.h"

namespace drapery {

ImportChoice rememberedImportChoice() {
    QSettings settings;
    ImportChoice c;
    if (const auto up = parseUpAxis(settings.value("import/up", "+y").toString().toStdString()))
        c.up = *up;
    const std::string unit = settings.value("import/unit").toString().toStdString();
    for (const LengthUnit& u : lengthUnits())
        if (unit == u.symbol) c.unit = &u;
    return c;
}

ImportChoice withFileFrame(const Document::Opened& opened, ImportChoice choice) {
    if (!opened.scene) return choice;
    if (const auto up = parseUpAxis(opened.scene->up)) choice.up = *up;
    if (opened.scene->metresPerUnit > 0) choice.unit = nullptr;  // already the file's
    return choice;
}

bool askOnImport() {
    return QSettings().value("import/ask", true).toBool();
}

void rememberImportChoice(const ImportChoice& choice, bool ask) {
    QSettings settings;
    settings.setValue("import/up", QString::fromStdString(choice.up.name()));
    settings.setValue("import/unit", choice.unit ? QString(choice.unit->symbol) : QString());
    settings.setValue("import/ask", ask);
}

void applyImportChoice(Document::Opened& opened, const ImportChoice& choice) {
    if (opened.scene && !choice.roles.empty() && choice.roles != opened.roles)
        Document::rebuild(opened, choice.roles);
    turnImport(opened.data, choice.up);
    if (choice.unit) {
        opened.data.state.cloth.metresPerUnit = choice.unit->metres;
        opened.report.units = std::string("read in ") + choice.unit->name + " (as chosen)";
    }
    if (choice.up.turns() != 0)
        opened.report.units += ", turned from " + choice.up.name() + " up to +Y";
}

ImportOptionsDialog::ImportOptionsDialog(const QString& fileName, const Document::Opened& opened,
                                         const ImportChoice& remembered, QWidget* parent)
    : QDialog(parent), m_up(new QComboBox), m_unit(new QComboBox), m_dontAsk(new QCheckBox) {
    setWindowTitle(tr("Import %1").arg(fileName));
    const ClothMesh& mesh = opened.data.mesh;
    const Scene* scene = opened.scene.get();
    // The axis the file states (FBX, and glTF by its specification) is better evidence than
    // the cloth's openings.
    const std::optional<UpAxis> stated = scene ? parseUpAxis(scene->up) : std::nullopt;
    const std::optional<UpAxis> guess = stated ? stated : guessUpAxis(mesh);
    for (const UpAxis& up : allUpAxes())
        m_up->addItem(QString::fromStdString(up.name()).toUpper(),
                      QString::fromStdString(up.name()));
    // The file's own evidence first; else what was chosen last time.
    const UpAxis preselect = guess ? *guess : remembered.up;
    m_up->setCurrentIndex(m_up->findData(QString::fromStdString(preselect.name())));
    m_up->setObjectName("ImportUp");
    const bool statedUnit = scene && scene->metresPerUnit > 0;
    const LengthUnit* fileUnit = statedUnit ? findLengthUnit(scene->metresPerUnit) : nullptr;
    if (statedUnit)
        m_unit->addItem(fileUnit ? tr("As the file says: %1").arg(fileUnit->name)
                                 : tr("As the file says: %1 m").arg(scene->metresPerUnit),
                        QString());
    else
        m_unit->addItem(tr("From its size: %1").arg(guessLengthUnit(computeStats(mesh)).name),
                        QString());
    for (const LengthUnit& u : lengthUnits()) m_unit->addItem(u.name, QString(u.symbol));
    // A unit the file states wins over the one remembered from other files.
    if (remembered.unit && !statedUnit)
        m_unit->setCurrentIndex(m_unit->findData(QString(remembered.unit->symbol)));
    m_unit->setObjectName("ImportUnit");
    m_dontAsk->setText(tr("Don't ask again (File → Ask Import Options brings it back)"));

    auto* form = new QFormLayout;
    form->addRow(tr("Up axis in the file:"), m_up);
    const QString named = guess ? QString::fromStdString(guess->name()).toUpper() : QString();
    auto* hint = new QLabel(
        stated  ? tr("The %1 file says %2 is up.").arg(QString::fromStdString(scene->format), named)
        : guess ? tr("Its largest opening (a hem or a waist) faces %1: up is probably %2.")
                      .arg(named.mid(1), named)
                : tr("No opening to tell by; Drapery is up along +Y."));
    hint->setWordWrap(true);
    form->addRow(QString(), hint);
    form->addRow(tr("Units:"), m_unit);

    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    if (scene && scene->meshes.size() > 1) {
        // Which meshes are the cloth (merged, seams welded) and which are bodies it drapes on.
        auto* table = new QTableWidget(int(scene->meshes.size()), 3);
        table->setObjectName("ImportRoles");
        table->setHorizontalHeaderLabels({tr("Mesh"), tr("Triangles"), tr("Use as")});
        table->verticalHeader()->hide();
        table->setEditTriggers(QAbstractItemView::NoEditTriggers);
        table->setSelectionMode(QAbstractItemView::NoSelection);
        for (size_t i = 0; i < scene->meshes.size(); ++i) {
            const SceneMesh& m = scene->meshes[i];
            const QString name = QString::fromStdString(m.name);
            table->setItem(int(i), 0,
                           new QTableWidgetItem(m.closed ? tr("%1 (closed)").arg(name) : name));
            auto* count = new QTableWidgetItem(QString::number(m.soup.faceCount()));
            count->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
            table->setItem(int(i), 1, count);
            auto* role = new QComboBox;
            role->setObjectName(QString("ImportRole%1").arg(i));
            role->addItem(tr("Cloth"), int(MeshRole::Cloth));
            role->addItem(tr("Body"), int(MeshRole::Body));
            role->addItem(tr("Leave out"), int(MeshRole::Ignore));
            const MeshRole r = i < opened.roles.size() ? opened.roles[i] : MeshRole::Cloth;
            role->setCurrentIndex(role->findData(int(r)));
            connect(role, &QComboBox::currentIndexChanged, this, &ImportOptionsDialog::updateOk);
            table->setCellWidget(int(i), 2, role);
            m_roles.push_back(role);
        }
        table->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
        table->resizeColumnsToContents();
        table->setMinimumHeight(std::min<int>(320, 40 + 30 * int(scene->meshes.size())));
        auto* label = new QLabel(tr("The file holds %1 meshes. Pieces of cloth are merged into "
                                    "one cloth and sewn where their edges meet; bodies are what "
                                    "it drapes on.")
                                     .arg(scene->meshes.size()));
        label->setWordWrap(true);
        layout->addWidget(label);
        layout->addWidget(table);
    }
    m_buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    connect(m_buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(m_buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    layout->addWidget(m_dontAsk);
    layout->addWidget(m_buttons);
    updateOk();
}

void ImportOptionsDialog::updateOk() {
    bool cloth = m_roles.empty();
    for (QComboBox* r : m_roles) cloth = cloth || r->currentData().toInt() == int(MeshRole::Cloth);
    m_buttons->button(QDialogButtonBox::Ok)->setEnabled(cloth);
    m_buttons->button(QDialogButtonBox::Ok)
        ->setToolTip(cloth ? QString() : tr("Choose at least one mesh as cloth"));
}

ImportChoice ImportOptionsDialog::choice() const {
    ImportChoice c;
    if (const auto up = parseUpAxis(m_up->currentData().toString().toStdString())) c.up = *up;
    const std::string unit = m_unit->currentData().toString().toStdString();
    for (const LengthUnit& u : lengthUnits())
        if (unit == u.symbol) c.unit = &u;
    for (QComboBox* r : m_roles) c.roles.push_back(MeshRole(r->currentData().toInt()));
    return c;
}

bool ImportOptionsDialog::dontAskAgain() const {
    return m_dontAsk->isChecked();
}

}  // namespace drapery
