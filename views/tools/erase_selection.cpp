#include "erase_selection.h"

#include <algorithm>

#include "document.h"
#include "fold_commands.h"

namespace drapery {

EraseSelection::EraseSelection(QObject* parent) : QObject(parent) {}

void EraseSelection::setDocument(Document* doc) {
    disconnect(m_changed);
    disconnect(m_replaced);
    m_doc = doc;
    clear();
    if (!doc) return;
    m_changed = connect(doc, &Document::changed, this, [this](Document::ChangeSet c) {
        if (c & Document::Topology)
            clear();
        else if ((c & Document::Geometry) && m_count > 0)
            emit changed();  // redraw where it moved
    });
    m_replaced = connect(doc, &Document::replaced, this, &EraseSelection::clear);
}

size_t EraseSelection::add(const std::vector<int>& faces) {
    if (!m_doc) return 0;
    m_selected.resize(m_doc->mesh().n_faces(), 0);
    size_t added = 0;
    for (int f : faces)
        if (f >= 0 && size_t(f) < m_selected.size() && !m_selected[size_t(f)]) {
            m_selected[size_t(f)] = 1;
            ++added;
        }
    m_count += added;
    if (added > 0) announce();
    return added;
}

void EraseSelection::grow() {
    if (!m_doc || m_count == 0) return;
    const ClothMesh& mesh = m_doc->mesh();
    std::vector<char> grown = m_selected;
    for (auto f : mesh.faces()) {
        if (!m_selected[size_t(f.idx())]) continue;
        for (auto v : mesh.fv_range(f))
            for (auto g : mesh.vf_range(v)) grown[size_t(g.idx())] = 1;
    }
    m_selected = std::move(grown);
    m_count = size_t(std::count(m_selected.begin(), m_selected.end(), 1));
    announce();
}

void EraseSelection::clear() {
    const bool had = m_count > 0;
    m_selected.clear();
    m_count = 0;
    if (had) emit changed();
}

std::vector<int> EraseSelection::faces() const {
    std::vector<int> out;
    out.reserve(m_count);
    for (size_t f = 0; f < m_selected.size(); ++f)
        if (m_selected[f]) out.push_back(int(f));
    return out;
}

void EraseSelection::announce() {
    emit changed();
    emit message(tr("%1 faces selected: Enter erases, G grows, Esc clears").arg(m_count), 6000);
}

bool EraseSelection::erase(const EraseParams& params) {
    if (!m_doc || m_count == 0) {
        emit message(tr("Nothing is selected to erase (use the Eraser Lasso or Brush)"), 4000);
        return false;
    }
    EraseReport r;
    try {
        m_doc->undoStack()->push(makeEraseCommand(m_doc, faces(), params, &r).release());
    } catch (const std::exception& e) {
        emit failed(tr("Cannot erase"), QString::fromStdString(e.what()));
        return false;
    }
    QString note = tr("Erased %1 faces, filled %2 hole(s) with %3 faces (smallest angle %4°)")
                       .arg(r.facesRemoved)
                       .arg(r.holes)
                       .arg(r.facesAdded)
                       .arg(r.minAngle, 0, 'f', 1);
    if (!r.foldsRemoved.empty())
        note += tr("; %1 fold(s) removed from the list").arg(r.foldsRemoved.size());
    if (!r.foldsShortened.empty())
        note += tr("; %1 fold(s) cut short, the rest still editable").arg(r.foldsShortened.size());
    if (!r.foldsBaked.empty()) note += tr("; %1 fold(s) baked").arg(r.foldsBaked.size());
    if (r.pinsDropped) note += tr("; %1 pin(s) dropped").arg(r.pinsDropped);
    if (r.islandsErased) note += tr("; %1 enclosed island(s) erased too").arg(r.islandsErased);
    emit message(note, 10000);
    return true;
}

}  // namespace drapery
