#include "import_options.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QLabel>
#include <QSettings>
#include <QVBoxLayout>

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
    ProjectState& state = opened.data.state;
    if (choice.up.turns() != 0) turnMesh(opened.data.mesh, choice.up.turnAxis(), choice.up.turns());
    state.importedUp = choice.up.name();
    if (choice.unit) {
        state.cloth.metresPerUnit = choice.unit->metres;
        opened.report.units = std::string("read in ") + choice.unit->name + " (as chosen)";
    }
    if (choice.up.turns() != 0)
        opened.report.units += ", turned from " + choice.up.name() + " up to +Y";
}

ImportOptionsDialog::ImportOptionsDialog(const QString& fileName, const ClothMesh& mesh,
                                         const ImportChoice& remembered, QWidget* parent)
    : QDialog(parent), m_up(new QComboBox), m_unit(new QComboBox), m_dontAsk(new QCheckBox) {
    setWindowTitle(tr("Import %1").arg(fileName));
    const std::optional<UpAxis> guess = guessUpAxis(mesh);
    const LengthUnit& sized = guessLengthUnit(computeStats(mesh));
    for (const UpAxis& up : allUpAxes())
        m_up->addItem(QString::fromStdString(up.name()).toUpper(),
                      QString::fromStdString(up.name()));
    // The file's own evidence first; else what was chosen last time.
    const UpAxis preselect = guess ? *guess : remembered.up;
    m_up->setCurrentIndex(m_up->findData(QString::fromStdString(preselect.name())));
    m_up->setObjectName("ImportUp");
    m_unit->addItem(tr("From its size: %1").arg(sized.name), QString());
    for (const LengthUnit& u : lengthUnits()) m_unit->addItem(u.name, QString(u.symbol));
    if (remembered.unit)
        m_unit->setCurrentIndex(m_unit->findData(QString(remembered.unit->symbol)));
    m_unit->setObjectName("ImportUnit");
    m_dontAsk->setText(tr("Don't ask again (File → Ask Import Options brings it back)"));

    auto* form = new QFormLayout;
    form->addRow(tr("Up axis in the file:"), m_up);
    auto* hint =
        new QLabel(guess ? tr("Its largest opening (a hem or a waist) faces %1: up is probably %2.")
                               .arg(QString::fromStdString(guess->name()).toUpper().mid(1),
                                    QString::fromStdString(guess->name()).toUpper())
                         : tr("No opening to tell by; Drapery is up along +Y."));
    hint->setWordWrap(true);
    form->addRow(QString(), hint);
    form->addRow(tr("Units:"), m_unit);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(m_dontAsk);
    layout->addWidget(buttons);
}

ImportChoice ImportOptionsDialog::choice() const {
    ImportChoice c;
    if (const auto up = parseUpAxis(m_up->currentData().toString().toStdString())) c.up = *up;
    const std::string unit = m_unit->currentData().toString().toStdString();
    for (const LengthUnit& u : lengthUnits())
        if (unit == u.symbol) c.unit = &u;
    return c;
}

bool ImportOptionsDialog::dontAskAgain() const {
    return m_dontAsk->isChecked();
}

}  // namespace drapery
