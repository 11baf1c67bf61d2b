#include "io/gltf_writer.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <vector>

#include "errors.h"

namespace drapery {

namespace {

void append(std::string& out, const void* p, size_t n) {
    out.append(static_cast<const char*>(p), n);
}

void appendU32(std::string& out, uint32_t v) {
    const unsigned char b[4] = {uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16), uint8_t(v >> 24)};
    append(out, b, 4);
}

void appendF32(std::string& out, float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    appendU32(out, bits);
}

std::string base64(const std::string& bytes) {
    static const char* alphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 |
                           uint32_t(uint8_t(bytes[i + 1])) << 8 | uint8_t(bytes[i + 2]);
        for (int k = 18; k >= 0; k -= 6) out += alphabet[(v >> k) & 63];
    }
    if (i < bytes.size()) {
        uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
        if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
        out += alphabet[(v >> 18) & 63];
        out += alphabet[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? alphabet[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

// Shortest round-tripping text of a float (JSON numbers of the accessors' bounds).
std::string number(float v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", double(v));
    return text;
}

}  // namespace

std::string gltfFile(const ClothMesh& mesh, bool binary, double metresPerUnit) {
    if (mesh.n_faces() == 0) throw InvalidInputError("the mesh is empty; nothing to export");
    if (!(metresPerUnit > 0) || !std::isfinite(metresPerUnit))
        throw InvalidInputError("cannot export to glTF: the mesh unit is not a positive length");
    const size_t nv = mesh.n_vertices(), nf = mesh.n_faces();
    // A GLB states its length in 32 bits: 24 bytes a vertex and 12 a face must fit in 4 GB.
    if (nv * 24 + nf * 12 > (uint64_t(1) << 32) - (uint64_t(1) << 20))
        throw InvalidInputError(
            "the mesh is too large for a glTF file (its buffer would pass 4 GB)");

    // Area-weighted vertex normals (the stored ones may be stale on an undo stack's mesh).
    std::vector<Vec3> normals(nv, Vec3(0, 0, 0));
    std::vector<uint32_t> indices;
    indices.reserve(3 * nf);
    for (auto f : mesh.faces()) {
        uint32_t c[3];
        int k = 0;
        for (auto v : mesh.fv_range(f)) c[k++] = uint32_t(v.idx());
        const Vec3 n = (mesh.point(VertexHandle(int(c[1]))) - mesh.point(VertexHandle(int(c[0])))) %
                       (mesh.point(VertexHandle(int(c[2]))) - mesh.point(VertexHandle(int(c[0]))));
        for (uint32_t i : c) {
            normals[i] += n;
            indices.push_back(i);
        }
    }

    std::string bin;
    bin.reserve(nv * 24 + indices.size() * 4);
    float lo[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::max()};
    float hi[3] = {-lo[0], -lo[1], -lo[2]};
    for (auto v : mesh.vertices())
        for (int k = 0; k < 3; ++k) {
            const float x = float(mesh.point(v)[k] * metresPerUnit);
            if (!std::isfinite(x))
                throw InvalidInputError("cannot export to glTF: vertex " +
                                        std::to_string(v.idx() + 1) + " is not finite in metres");
            lo[k] = std::min(lo[k], x);
            hi[k] = std::max(hi[k], x);
            appendF32(bin, x);
        }
    const size_t normalOffset = bin.size();
    for (const Vec3& n : normals) {
        const double length = n.norm();
        const Vec3 u = length > 0 ? n / length : Vec3(0, 1, 0);
        for (int k = 0; k < 3; ++k) appendF32(bin, float(u[k]));
    }
    const size_t indexOffset = bin.size();
    for (uint32_t i : indices) appendU32(bin, i);

    std::ostringstream json;
    json << R"({"asset":{"version":"2.0","generator":"Drapery )" << DRAPERY_VERSION << R"("},)"
         << R"("scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0,"name":"cloth"}],)"
         << R"("meshes":[{"name":"cloth","primitives":[{"attributes":{"POSITION":0,"NORMAL":1},)"
         << R"("indices":2,"mode":4}]}],"buffers":[{"byteLength":)" << bin.size();
    if (!binary) json << R"(,"uri":"data:application/octet-stream;base64,)" << base64(bin) << '"';
    json << R"(}],"bufferViews":[)"
         << R"({"buffer":0,"byteOffset":0,"byteLength":)" << normalOffset << R"(,"target":34962},)"
         << R"({"buffer":0,"byteOffset":)" << normalOffset << R"(,"byteLength":)"
         << indexOffset - normalOffset << R"(,"target":34962},)"
         << R"({"buffer":0,"byteOffset":)" << indexOffset << R"(,"byteLength":)"
         << bin.size() - indexOffset << R"(,"target":34963}],)"
         << R"("accessors":[{"bufferView":0,"componentType":5126,"count":)" << nv
         << R"(,"type":"VEC3","min":[)" << number(lo[0]) << ',' << number(lo[1]) << ','
         << number(lo[2]) << R"(],"max":[)" << number(hi[0]) << ',' << number(hi[1]) << ','
         << number(hi[2]) << R"(]},)"
         << R"({"bufferView":1,"componentType":5126,"count":)" << nv << R"(,"type":"VEC3"},)"
         << R"({"bufferView":2,"componentType":5125,"count":)" << indices.size()
         << R"(,"type":"SCALAR"}]})";
    std::string text = json.str();
    if (!binary) return text + "\n";

    // GLB: a 12-byte header, then the JSON chunk padded with spaces and the BIN chunk padded with
    // zeros, each to a multiple of four bytes.
    while (text.size() % 4) text += ' ';
    while (bin.size() % 4) bin += '\0';
    std::string out;
    out.reserve(12 + 8 + text.size() + 8 + bin.size());
    appendU32(out, 0x46546C67);  // "glTF"
    appendU32(out, 2);
    appendU32(out, uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    appendU32(out, uint32_t(text.size()));
    appendU32(out, 0x4E4F534A);  // "JSON"
    out += text;
    appendU32(out, uint32_t(bin.size()));
    appendU32(out, 0x004E4942);  // "BIN"
    out += bin;
    return out;
}

}  // namespace drapery
