#include "io/mesh_binary.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "errors.h"

namespace drapery {

static_assert(std::endian::native == std::endian::little,
              "the mesh encoding assumes little-endian");

namespace {

constexpr char kMagic[8] = {'D', 'R', 'A', 'P', 'M', 'S', 'H', '1'};
constexpr uint32_t kVersion = 1;
constexpr size_t kHeader = kEncodedMeshHeader;
constexpr uint64_t kMaxElements = uint64_t(1) << 28;

template <typename T>
void put(std::string& out, const T& value) {
    out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
void putArray(std::string& out, const std::vector<T>& values) {
    if (!values.empty())
        out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

}  // namespace

std::string encodeMesh(const MeshSnapshot& s) {
    const uint64_t nv = s.points.size(), nf = s.faces.size();
    std::string out;
    out.reserve(kHeader + nv * (48 + 5) + nf * 12);
    out.append(kMagic, sizeof(kMagic));
    put(out, kVersion);
    put(out, uint32_t(0));
    put(out, nv);
    put(out, nf);
    putArray(out, s.points);
    if (s.rest.size() == nv)
        putArray(out, s.rest);
    else
        putArray(out, s.points);
    std::vector<uint8_t> pinned = s.pinned;
    pinned.resize(nv, 0);
    putArray(out, pinned);
    std::vector<int32_t> fold = s.fold;
    fold.resize(nv, kNoFold);
    putArray(out, fold);
    putArray(out, s.faces);
    return out;
}

uint64_t encodedMeshSize(std::string_view bytes, const std::string& what) {
    auto fail = [&](const std::string& why) { throw FileFormatError(what + ": " + why); };
    if (bytes.size() < kHeader) fail("truncated mesh header");
    if (std::memcmp(bytes.data(), kMagic, 8) != 0) fail("not a Drapery mesh (bad magic)");
    uint32_t version = 0;
    uint64_t nv = 0, nf = 0;
    std::memcpy(&version, bytes.data() + 8, 4);
    std::memcpy(&nv, bytes.data() + 16, 8);
    std::memcpy(&nf, bytes.data() + 24, 8);
    if (version > kVersion)
        fail("mesh encoding version " + std::to_string(version) +
             " is newer than this Drapery understands (" + std::to_string(kVersion) + ")");
    if (version == 0) fail("mesh encoding version 0 is invalid");
    if (nv > kMaxElements || nf > kMaxElements) fail("mesh claims an impossible element count");
    return kHeader + nv * (sizeof(Vec3) * 2 + 1 + 4) + nf * 12;
}

MeshSnapshot decodeMesh(std::string_view bytes, const std::string& what) {
    auto fail = [&](const std::string& why) { throw FileFormatError(what + ": " + why); };
    const uint64_t expected = encodedMeshSize(bytes, what);
    uint64_t nv = 0, nf = 0;
    std::memcpy(&nv, bytes.data() + 16, 8);
    std::memcpy(&nf, bytes.data() + 24, 8);
    if (bytes.size() != expected)
        fail("mesh data has " + std::to_string(bytes.size()) + " bytes, its header needs " +
             std::to_string(expected) + " (truncated or corrupt)");
    MeshSnapshot s;
    const char* p = bytes.data() + kHeader;
    auto take = [&p](auto& vec, uint64_t n) {
        vec.resize(n);
        if (n) std::memcpy(vec.data(), p, n * sizeof(vec[0]));
        p += n * sizeof(vec[0]);
    };
    take(s.points, nv);
    take(s.rest, nv);
    take(s.pinned, nv);
    take(s.fold, nv);
    take(s.faces, nf);
    for (uint64_t i = 0; i < nv; ++i)
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(s.points[i][c]) || !std::isfinite(s.rest[i][c]))
                fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
    for (uint64_t i = 0; i < nf; ++i)
        for (auto idx : s.faces[i])
            if (idx >= nv)
                fail("face " + std::to_string(i) + " refers to vertex " + std::to_string(idx) +
                     " of " + std::to_string(nv));
    for (auto& b : s.pinned) b = b ? 1 : 0;
    return s;
}

}  // namespace drapery
