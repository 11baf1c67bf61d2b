#include "mesh_dialogs.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QRadioButton>
#include <QSpinBox>
#include <cmath>

#include "mesh/mesh_stats.h"

namespace drapery {

RemeshDialog::RemeshDialog(const ClothMesh& mesh, QWidget* parent)
    : QDialog(parent),
      m_mesh(mesh),
      m_byLength(new QRadioButton(tr("Edge length"))),
      m_length(new QDoubleSpinBox),
      m_faces(new QSpinBox),
      m_iterations(new QSpinBox),
      m_keepCreases(new QCheckBox(tr("Keep creases sharper than"))),
      m_creaseAngle(new QDoubleSpinBox),
      m_adaptive(new QCheckBox(tr("Adapt to curvature"))),
      m_estimate(new QLabel) {
    setWindowTitle(tr("Remesh"));
    const MeshStats stats = computeStats(mesh);
    m_length->setDecimals(5);
    m_length->setRange(std::max(1e-6, stats.meanEdgeLength / 20), std::max(1.0, stats.diagonal()));
    m_length->setSingleStep(stats.meanEdgeLength / 10);
    m_length->setValue(stats.meanEdgeLength);
    m_faces->setRange(20, 5000000);
    m_faces->setSingleStep(1000);
    m_faces->setValue(int(mesh.n_faces()));
    m_iterations->setRange(1, 50);
    m_iterations->setValue(5);
    const RemeshParams defaults;
    m_keepCreases->setChecked(defaults.creaseAngle < 180);
    m_keepCreases->setToolTip(
        tr("Edges where the surface bends this sharply (pressed pleats, seams, the\n"
           "waistband's edge) stay edges of the new mesh, so it keeps its shape there.\n"
           "Runs shorter than four target lengths are not creases."));
    m_creaseAngle->setRange(1, 179);
    m_creaseAngle->setDecimals(0);
    m_creaseAngle->setSuffix(QStringLiteral("°"));
    m_creaseAngle->setValue(defaults.creaseAngle < 180 ? defaults.creaseAngle : 15);
    connect(m_keepCreases, &QCheckBox::toggled, m_creaseAngle, &QWidget::setEnabled);
    m_adaptive->setObjectName("RemeshAdaptive");
    m_adaptive->setToolTip(
        tr("Shorter edges where the surface curves more and longer ones where it is flat\n"
           "(0.3 to 2.5 times the length), for the same number of faces: the shape is kept\n"
           "closer where it matters."));
    auto* byFaces = new QRadioButton(tr("Face count"));
    m_byLength->setChecked(true);
    m_faces->setEnabled(false);
    connect(m_byLength, &QRadioButton::toggled, this, [this](bool on) {
        m_length->setEnabled(on);
        m_faces->setEnabled(!on);
        updateEstimate();
    });
    connect(m_length, &QDoubleSpinBox::valueChanged, this, &RemeshDialog::updateEstimate);
    connect(m_faces, &QSpinBox::valueChanged, this, &RemeshDialog::updateEstimate);

    auto* form = new QFormLayout(this);
    form->addRow(m_byLength, m_length);
    form->addRow(byFaces, m_faces);
    form->addRow(tr("Iterations"), m_iterations);
    form->addRow(m_keepCreases, m_creaseAngle);
    form->addRow(QString(), m_adaptive);
    form->addRow(tr("Result"), m_estimate);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    form->addRow(buttons);
    updateEstimate();
}

void RemeshDialog::updateEstimate() {
    const RemeshParams p = params();
    // By face count the remesh corrects its length until the count is met (within 3%); by
    // length the count is estimated.
    const double L =
        p.edgeLength > 0 ? p.edgeLength : edgeLengthForFaceCount(m_mesh, p.targetFaces);
    const double faces =
        p.edgeLength > 0 ? faceCountForEdgeLength(m_mesh, L) : double(p.targetFaces);
    m_estimate->setText(tr("about %L1 faces at edge length %2 (now %L3 faces)")
                            .arg(qint64(faces))
                            .arg(L, 0, 'g', 4)
                            .arg(qint64(m_mesh.n_faces())));
}

RemeshParams RemeshDialog::params() const {
    RemeshParams p;
    if (m_byLength->isChecked())
        p.edgeLength = m_length->value();
    else
        p.targetFaces = size_t(m_faces->value());
    p.iterations = m_iterations->value();
    p.creaseAngle = m_keepCreases->isChecked() ? m_creaseAngle->value() : 180.0;
    p.adaptive = m_adaptive->isChecked();
    return p;
}

SmoothDialog::SmoothDialog(QWidget* parent)
    : QDialog(parent),
      m_iterations(new QSpinBox),
      m_lambda(new QDoubleSpinBox),
      m_mu(new QDoubleSpinBox),
      m_weights(new QComboBox) {
    setWindowTitle(tr("Smooth"));
    const SmoothParams d;
    m_iterations->setRange(1, 1000);
    m_iterations->setValue(d.iterations);
    m_lambda->setRange(0.01, 0.99);
    m_lambda->setSingleStep(0.01);
    m_lambda->setValue(d.lambda);
    m_mu->setRange(-0.99, -0.01);
    m_mu->setSingleStep(0.01);
    m_mu->setValue(d.mu);
    m_weights->addItems({tr("Uniform"), tr("Cotangent")});
    auto* form = new QFormLayout(this);
    form->addRow(tr("Iterations"), m_iterations);
    form->addRow(tr("λ (shrink step)"), m_lambda);
    form->addRow(tr("μ (inflate step)"), m_mu);
    form->addRow(tr("Weights"), m_weights);
    form->addRow(
        new QLabel(tr("Taubin λ|μ smoothing of the whole cloth; the hems and pinned\n"
                      "vertices stay fixed. μ must be below −λ.")));
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    form->addRow(buttons);
}

SmoothParams SmoothDialog::params() const {
    SmoothParams p;
    p.iterations = m_iterations->value();
    p.lambda = m_lambda->value();
    p.mu = m_mu->value();
    p.weights = m_weights->currentIndex() == 1 ? SmoothParams::Weights::Cotangent
                                               : SmoothParams::Weights::Uniform;
    return p;
}

}  // namespace drapery
