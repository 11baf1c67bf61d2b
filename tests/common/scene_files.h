#pragma once
// glTF, FBX (ASCII, 7.4) and COLLADA files written in code for the import tests and benchmarks:
// each format's own way of stating nodes, transforms, axes and units, kept as small as the
// format allows. The meshes are triangles; a piece's offset is its node's translation.

#include <QByteArray>
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mesh/cloth_mesh.h"

namespace drapery::test {

struct ScenePiece {
    std::string name;
    std::vector<Vec3> points;
    std::vector<std::array<uint32_t, 3>> triangles;
    Vec3 offset{0, 0, 0};  // the node's translation
};

inline ScenePiece pieceOf(const ClothMesh& mesh, const std::string& name, Vec3 offset = {0, 0, 0}) {
    ScenePiece p{name, {}, {}, offset};
    for (auto v : mesh.vertices()) p.points.push_back(mesh.point(v));
    for (auto f : mesh.faces()) {
        std::array<uint32_t, 3> t{};
        int k = 0;
        for (auto v : mesh.fv_range(f)) t[size_t(k++)] = uint32_t(v.idx());
        p.triangles.push_back(t);
    }
    return p;
}

// A closed box (12 triangles, outward), a body.
inline ScenePiece boxPiece(const std::string& name, Vec3 lo, Vec3 hi) {
    ScenePiece p{name, {}, {}, {0, 0, 0}};
    for (int i = 0; i < 8; ++i)
        p.points.push_back(
            Vec3(i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]));
    p.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    return p;
}

inline std::string numbers(const std::vector<double>& v, char sep = ' ') {
    std::ostringstream s;
    s.precision(17);
    for (size_t i = 0; i < v.size(); ++i) s << (i ? std::string(1, sep) : "") << v[i];
    return s.str();
}

// COLLADA 1.4.1 with <up_axis> (e.g. "Z_UP") and <unit meter=...>.
inline std::string colladaFile(const std::vector<ScenePiece>& pieces, const std::string& upAxis,
                               double meter) {
    std::ostringstream s;
    s << R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit name="unit" meter=")"
      << meter << R"("/><up_axis>)" << upAxis << "</up_axis></asset>\n<library_geometries>\n";
    for (size_t i = 0; i < pieces.size(); ++i) {
        const ScenePiece& p = pieces[i];
        std::vector<double> xyz;
        for (const Vec3& q : p.points) xyz.insert(xyz.end(), {q[0], q[1], q[2]});
        std::vector<double> idx;
        for (const auto& t : p.triangles)
            idx.insert(idx.end(), {double(t[0]), double(t[1]), double(t[2])});
        const std::string g = "g" + std::to_string(i);
        s << "<geometry id=\"" << g << "\" name=\"" << p.name << "\"><mesh>\n<source id=\"" << g
          << "-p\"><float_array id=\"" << g << "-a\" count=\"" << xyz.size() << "\">"
          << numbers(xyz) << "</float_array><technique_common><accessor source=\"#" << g
          << "-a\" count=\"" << p.points.size()
          << R"(" stride="3"><param name="X" type="float"/><param name="Y" type="float"/>)"
          << R"(<param name="Z" type="float"/></accessor></technique_common></source>)"
          << "\n<vertices id=\"" << g << "-v\"><input semantic=\"POSITION\" source=\"#" << g
          << "-p\"/></vertices>\n<triangles count=\"" << p.triangles.size()
          << "\"><input semantic=\"VERTEX\" source=\"#" << g << "-v\" offset=\"0\"/><p>"
          << numbers(idx) << "</p></triangles>\n</mesh></geometry>\n";
    }
    s << "</library_geometries>\n<library_visual_scenes><visual_scene id=\"s\">\n";
    for (size_t i = 0; i < pieces.size(); ++i) {
        const Vec3& o = pieces[i].offset;
        s << "<node id=\"n" << i << "\" name=\"" << pieces[i].name << "\"><matrix>1 0 0 " << o[0]
          << " 0 1 0 " << o[1] << " 0 0 1 " << o[2]
          << " 0 0 0 1</matrix><instance_geometry url=\"#g" << i << "\"/></node>\n";
    }
    s << "</visual_scene></library_visual_scenes>\n"
      << "<scene><instance_visual_scene url=\"#s\"/></scene>\n</COLLADA>\n";
    return s.str();
}

// ASCII FBX 7.4 with its global settings: up axis (0 x, 1 y, 2 z), its sign, and the unit in
// centimetres per unit.
inline std::string fbxFile(const std::vector<ScenePiece>& pieces, int upAxis, int upSign,
                           double unitScaleFactor) {
    std::ostringstream s;
    s.precision(17);
    s << "; FBX 7.4.0 project file\nFBXHeaderExtension:  {\n\tFBXHeaderVersion: 1003\n"
      << "\tFBXVersion: 7400\n}\nGlobalSettings:  {\n\tVersion: 1000\n\tProperties70:  {\n"
      << "\t\tP: \"UpAxis\", \"int\", \"Integer\", \"\"," << upAxis << "\n"
      << "\t\tP: \"UpAxisSign\", \"int\", \"Integer\", \"\"," << upSign << "\n"
      << "\t\tP: \"UnitScaleFactor\", \"double\", \"Number\", \"\"," << unitScaleFactor
      << "\n\t}\n}\nObjects:  {\n";
    for (size_t i = 0; i < pieces.size(); ++i) {
        const ScenePiece& p = pieces[i];
        std::vector<double> xyz, idx;
        for (const Vec3& q : p.points) xyz.insert(xyz.end(), {q[0], q[1], q[2]});
        for (const auto& t : p.triangles)  // a polygon's last index is stored as -(index + 1)
            idx.insert(idx.end(), {double(t[0]), double(t[1]), -double(t[2]) - 1});
        const Vec3& o = p.offset;
        s << "\tGeometry: " << 1000 + i << ", \"Geometry::" << p.name << "\", \"Mesh\" {\n"
          << "\t\tVertices: *" << xyz.size() << " {\n\t\t\ta: " << numbers(xyz, ',') << "\n\t\t}\n"
          << "\t\tPolygonVertexIndex: *" << idx.size() << " {\n\t\t\ta: " << numbers(idx, ',')
          << "\n\t\t}\n\t\tGeometryVersion: 124\n\t}\n"
          << "\tModel: " << 2000 + i << ", \"Model::" << p.name << "\", \"Mesh\" {\n"
          << "\t\tVersion: 232\n\t\tProperties70:  {\n"
          << "\t\t\tP: \"Lcl Translation\", \"Lcl Translation\", \"\", \"A\"," << o[0] << ","
          << o[1] << "," << o[2] << "\n\t\t}\n\t}\n";
    }
    s << "}\nConnections:  {\n";
    for (size_t i = 0; i < pieces.size(); ++i)
        s << "\tC: \"OO\"," << 2000 + i << ",0\n\tC: \"OO\"," << 1000 + i << "," << 2000 + i
          << "\n";
    s << "}\n";
    return s.str();
}

// glTF 2.0 text with the buffer embedded as base64: a node and a mesh per piece.
inline std::string gltfFile(const std::vector<ScenePiece>& pieces) {
    QByteArray bin;
    std::ostringstream views, accessors, meshes, nodes;
    int view = 0;
    for (size_t i = 0; i < pieces.size(); ++i) {
        const ScenePiece& p = pieces[i];
        const size_t start = size_t(bin.size());
        float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
        for (const Vec3& q : p.points)
            for (int k = 0; k < 3; ++k) {
                const float x = float(q[k]);
                lo[k] = std::min(lo[k], x);
                hi[k] = std::max(hi[k], x);
                bin.append(reinterpret_cast<const char*>(&x), 4);
            }
        const size_t indices = size_t(bin.size());
        for (const auto& t : p.triangles) bin.append(reinterpret_cast<const char*>(t.data()), 12);
        const std::string sep = i ? "," : "";
        views << sep << R"({"buffer":0,"byteOffset":)" << start << R"(,"byteLength":)"
              << indices - start << R"(},{"buffer":0,"byteOffset":)" << indices
              << R"(,"byteLength":)" << size_t(bin.size()) - indices << "}";
        accessors << sep << R"({"bufferView":)" << view << R"(,"componentType":5126,"count":)"
                  << p.points.size() << R"(,"type":"VEC3","min":[)" << lo[0] << "," << lo[1] << ","
                  << lo[2] << R"(],"max":[)" << hi[0] << "," << hi[1] << "," << hi[2]
                  << R"(]},{"bufferView":)" << view + 1 << R"(,"componentType":5125,"count":)"
                  << 3 * p.triangles.size() << R"(,"type":"SCALAR"})";
        meshes << sep << R"({"name":")" << p.name << R"(","primitives":[{"attributes":{"POSITION":)"
               << view << R"(},"indices":)" << view + 1 << "}]}";
        nodes << sep << R"({"name":")" << p.name << R"(","mesh":)" << i << R"(,"translation":[)"
              << p.offset[0] << "," << p.offset[1] << "," << p.offset[2] << "]}";
        view += 2;
    }
    std::ostringstream s;
    s << R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[)";
    for (size_t i = 0; i < pieces.size(); ++i) s << (i ? "," : "") << i;
    s << R"(]}],"nodes":[)" << nodes.str() << R"(],"meshes":[)" << meshes.str()
      << R"(],"buffers":[{"byteLength":)" << bin.size()
      << R"(,"uri":"data:application/octet-stream;base64,)" << bin.toBase64().toStdString()
      << R"("}],"bufferViews":[)" << views.str() << R"(],"accessors":[)" << accessors.str()
      << "]}\n";
    return s.str();
}

inline void writeFile(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

}  // namespace drapery::test
