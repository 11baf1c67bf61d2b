#include "default_models.h"

#include <cmath>

#include "errors.h"

namespace drapery {

namespace {

// One row of vertices with a parameter u increasing along it (the row's "x" in its chart).
struct Row {
    std::vector<VertexHandle> v;
    std::vector<double> u;
};

// Triangulates the band between an upper row a and a lower row b by advancing along whichever
// row's next vertex comes first in u (a greedy zip). Both rows must span the same u interval.
// The triangles face +normal of the (u, down) chart, i.e. towards the viewer of the chart.
void zipRows(ClothMesh& mesh, const Row& a, const Row& b) {
    size_t i = 0, j = 0;
    while (i + 1 < a.v.size() || j + 1 < b.v.size()) {
        const bool advanceA =
            j + 1 >= b.v.size() || (i + 1 < a.v.size() && a.u[i + 1] <= b.u[j + 1]);
        if (advanceA) {
            mesh.add_face(a.v[i], b.v[j], a.v[i + 1]);
            ++i;
        } else {
            mesh.add_face(a.v[i], b.v[j], b.v[j + 1]);
            ++j;
        }
    }
}

void finish(ClothMesh& mesh) {
    mesh.setRestFromCurrent();
    for (auto v : mesh.vertices()) mesh.setFold(v, kNoFold);
    mesh.update_normals();
}

Collider ground(double y) {
    Collider c;
    c.type = ColliderType::Plane;
    c.name = "Ground";
    c.a = Vec3(0, y, 0);
    c.b = Vec3(0, 1, 0);
    return c;
}

}  // namespace

DefaultModel makeDefaultSkirt() {
    constexpr int kSegments = 120;
    constexpr double kWaistY = 1.0, kHemY = 0.45;
    constexpr double kWaistR = 0.17, kHemR = 0.36;
    constexpr int kBandRows = 3;
    const double pi = std::acos(-1.0);
    const double slant = std::hypot(kWaistY - kHemY, kHemR - kWaistR);

    // Row spacing follows the local circumference so triangles stay near equilateral
    // (row height = sqrt(3)/2 of the ring's edge length).
    auto edgeAt = [&](double r) { return 2 * pi * r / kSegments; };
    std::vector<double> rowS;  // distance along the slant of each cone row
    for (double s = 0; s < slant;) {
        rowS.push_back(s);
        const double r = kWaistR + (kHemR - kWaistR) * s / slant;
        s += std::sqrt(3.0) / 2 * edgeAt(r);
    }
    const double stretch = slant / rowS.back();
    for (double& s : rowS) s *= stretch;

    DefaultModel m;
    m.name = "skirt";
    ClothMesh& mesh = m.mesh;
    std::vector<Row> rows;
    auto addRing = [&](double y, double r, int index) {
        Row row;
        const double offset = (index % 2) * 0.5;
        for (int k = 0; k < kSegments; ++k) {
            const double u = (k + offset) * 2 * pi / kSegments;
            // (cos u, -sin u) makes the zipped faces point outward.
            row.v.push_back(mesh.add_vertex(Vec3(r * std::cos(u), y, -r * std::sin(u))));
            row.u.push_back(u);
        }
        row.v.push_back(row.v.front());  // close the ring in u
        row.u.push_back(row.u.front() + 2 * pi);
        rows.push_back(std::move(row));
    };
    const double bandStep = std::sqrt(3.0) / 2 * edgeAt(kWaistR);
    int index = 0;
    for (int b = 0; b < kBandRows; ++b, ++index)
        addRing(kWaistY + (kBandRows - b) * bandStep, kWaistR, index);
    for (double s : rowS) {
        const double t = s / slant;
        addRing(kWaistY + (kHemY - kWaistY) * t, kWaistR + (kHemR - kWaistR) * t, index++);
    }
    // A ring whose first vertex comes later in u gets its last vertex repeated in front (at
    // u - 2pi), so both rings of a band start and end on the same pair of vertices.
    auto wrapFront = [&](Row& row) {
        row.v.pop_back();
        row.u.pop_back();
        row.v.insert(row.v.begin(), row.v.back());
        row.u.insert(row.u.begin(), row.u.back() - 2 * pi);
    };
    for (size_t r = 0; r + 1 < rows.size(); ++r) {
        Row a = rows[r], b = rows[r + 1];
        if (a.u.front() > b.u.front())
            wrapFront(a);
        else if (b.u.front() > a.u.front())
            wrapFront(b);
        zipRows(mesh, a, b);
    }
    for (auto v : rows.front().v) mesh.setPinned(v, true);
    finish(mesh);

    Collider legs;
    legs.type = ColliderType::Capsule;
    legs.name = "Legs";
    legs.a = Vec3(0, 0.05, 0);
    legs.b = Vec3(0, 1.25, 0);
    legs.radius = 0.15;
    Collider hips;
    hips.type = ColliderType::Sphere;
    hips.name = "Hips";
    hips.a = Vec3(0, 0.86, 0);
    hips.radius = 0.19;
    m.colliders = {legs, hips, ground(0.0)};
    return m;
}

DefaultModel makeDefaultCurtain() {
    constexpr int kColumns = 68;
    constexpr double kWidth = 1.4, kHeight = 1.6, kTopY = 1.7;
    const double dx = kWidth / (kColumns - 1);
    const double dy = std::sqrt(3.0) / 2 * dx;
    const int rowsCount = int(std::round(kHeight / dy)) + 1;
    const double ry = kHeight / (rowsCount - 1);

    DefaultModel m;
    m.name = "curtain";
    ClothMesh& mesh = m.mesh;
    std::vector<Row> rows;
    for (int r = 0; r < rowsCount; ++r) {
        Row row;
        const double y = kTopY - r * ry;
        auto add = [&](double u) {
            row.v.push_back(mesh.add_vertex(Vec3(u - kWidth / 2, y, 0.0)));
            row.u.push_back(u);
        };
        if (r % 2 == 0) {
            for (int c = 0; c < kColumns; ++c) add(c * dx);
        } else {  // staggered row, with vertices on both side hems so the sides stay straight
            add(0.0);
            for (int c = 0; c + 1 < kColumns; ++c) add((c + 0.5) * dx);
            add(kWidth);
        }
        rows.push_back(std::move(row));
    }
    for (size_t r = 0; r + 1 < rows.size(); ++r) zipRows(mesh, rows[r], rows[r + 1]);
    for (size_t c = 0; c < rows.front().v.size(); c += 6) mesh.setPinned(rows.front().v[c], true);
    mesh.setPinned(rows.front().v.back(), true);
    finish(mesh);

    Collider rod;
    rod.type = ColliderType::Capsule;
    rod.name = "Rod";
    rod.a = Vec3(-kWidth / 2 - 0.1, kTopY + 0.03, -0.03);
    rod.b = Vec3(kWidth / 2 + 0.1, kTopY + 0.03, -0.03);
    rod.radius = 0.015;
    m.colliders = {rod, ground(0.0)};
    return m;
}

const std::vector<std::string>& defaultModelNames() {
    static const std::vector<std::string> names{"skirt", "curtain"};
    return names;
}

DefaultModel makeDefaultModel(const std::string& name) {
    if (name == "skirt") return makeDefaultSkirt();
    if (name == "curtain") return makeDefaultCurtain();
    throw InvalidInputError("unknown default model '" + name + "' (choose skirt or curtain)");
}

}  // namespace drapery
