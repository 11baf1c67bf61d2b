#include "io/stroke_file.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <cmath>

#include "errors.h"
#include "io/atomic_file.h"
#include "io/project_io.h"

namespace drapery {

StrokeFile parseStrokeFile(const std::string& json, const std::string& what) {
    const QJsonObject o = parseJsonObject(json, what);
    StrokeFile s;
    auto numbers = [&](const QJsonValue& v, int n, const std::string& path) {
        const QJsonArray a = v.toArray();
        if (!v.isArray() || a.size() != n)
            throw FileFormatError(what + ": '" + path + "' must hold " + std::to_string(n) +
                                  " numbers");
        std::vector<double> out;
        for (const auto& e : a) {
            if (!e.isDouble() || !std::isfinite(e.toDouble()) || std::abs(e.toDouble()) > 1e12)
                throw FileFormatError(what + ": '" + path + "' must hold finite numbers");
            out.push_back(e.toDouble());
        }
        return out;
    };
    if (o.contains("points")) {
        if (!o.value("points").isArray())
            throw FileFormatError(what + ": 'points' must be an array");
        const QJsonArray a = o.value("points").toArray();
        for (int i = 0; i < a.size(); ++i) {
            const auto p = numbers(a[i], 3, "points[" + std::to_string(i) + "]");
            s.points.emplace_back(p[0], p[1], p[2]);
        }
    } else if (o.contains("screen")) {
        s.screen = true;
        if (!o.value("camera").isObject())
            throw FileFormatError(what + ": a screen stroke needs a 'camera' object");
        s.camera = cameraFromJson(
            QJsonDocument(o.value("camera").toObject()).toJson().toStdString(), what);
        const auto vp = numbers(o.value("viewport"), 2, "viewport");
        if (vp[0] < 1 || vp[1] < 1)
            throw FileFormatError(what + ": 'viewport' must be at least 1 x 1 pixels");
        s.viewportWidth = vp[0];
        s.viewportHeight = vp[1];
        if (!o.value("screen").isArray())
            throw FileFormatError(what + ": 'screen' must be an array");
        const QJsonArray a = o.value("screen").toArray();
        for (int i = 0; i < a.size(); ++i) {
            const auto p = numbers(a[i], 2, "screen[" + std::to_string(i) + "]");
            s.screenPoints.push_back({p[0], p[1]});
        }
    } else {
        throw FileFormatError(what + ": expected 'points' or 'camera' with 'screen'");
    }
    if (o.contains("pressure")) {
        const QJsonArray a = o.value("pressure").toArray();
        const size_t samples = s.screen ? s.screenPoints.size() : s.points.size();
        if (!o.value("pressure").isArray() || size_t(a.size()) != samples)
            throw FileFormatError(what + ": 'pressure' must hold one number per sample (" +
                                  std::to_string(samples) + ")");
        for (int i = 0; i < a.size(); ++i) {
            const double v = a[i].toDouble(-1);
            if (!a[i].isDouble() || !(v > 0 && v <= 1))
                throw FileFormatError(what + ": 'pressure[" + std::to_string(i) +
                                      "]' must lie in (0, 1]");
            s.pressure.push_back(v);
        }
    }
    return s;
}

StrokeFile readStrokeFile(const std::string& path) {
    return parseStrokeFile(readWholeFile(path, 64u << 20), path);
}

StrokeProjection projectStrokeFile(const StrokeFile& s, const TriangleBvh& bvh, Vec3* viewer) {
    if (!s.screen) return projectWorldStroke(bvh, s.points);
    if (viewer) *viewer = s.camera.position;
    return projectScreenStroke(bvh, s.camera, s.viewportWidth, s.viewportHeight, s.screenPoints);
}

}  // namespace drapery
