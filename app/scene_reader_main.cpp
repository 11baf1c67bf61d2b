// drapery-scene-reader FILE [--max-memory-mb N] [--max-cpu-s N]: reads a glTF, FBX or COLLADA
// file with assimp and writes its meshes to standard output in the stream io/scene_stream.h
// describes.
//
// A process of its own because assimp has a long record of crashing, looping and exhausting
// memory on hostile files: whatever it does here, Drapery sees an exit status and a message, never
// a crash of the editor. The reader caps its own address space and CPU time (the limits Drapery
// passes), lets assimp open only regular files of bounded size (a glTF's buffers may name any
// path, /dev/zero included), checks every index assimp hands back before using it, and stops at
// a cap on the vertices it writes (one mesh instanced by a million nodes would otherwise write
// without end).

#include <assimp/DefaultIOSystem.h>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <assimp/ProgressHandler.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "io/atomic_file.h"
#include "io/scene_stream.h"

namespace {

namespace ss = drapery::scene_stream;

// The most vertices and triangles written in all (what a 2 GB mesh file could hold), and the
// deepest node tree walked.
constexpr uint64_t kMaxVertices = uint64_t(200) << 20;
constexpr uint64_t kMaxTriangles = uint64_t(400) << 20;
constexpr size_t kMaxNodes = size_t(1) << 22;
constexpr int64_t kMaxOpenedFile = int64_t(2) << 30;

[[noreturn]] void refuse(const std::string& why) {
    std::fprintf(stderr, "error %s\n", why.c_str());
    std::fflush(stderr);
    std::_Exit(ss::kRefused);
}

// Only regular files of at most 2 GB are opened (devices, pipes and folders are refused).
class BoundedIOSystem : public Assimp::DefaultIOSystem {
public:
    Assimp::IOStream* Open(const char* file, const char* mode) override {
        if (!file || std::strchr(mode ? mode : "", 'w')) return nullptr;
        struct stat st {};
        if (::stat(file, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size > kMaxOpenedFile)
            return nullptr;
        return Assimp::DefaultIOSystem::Open(file, mode);
    }
    bool Exists(const char* file) const override {
        struct stat st {};
        return file && ::stat(file, &st) == 0 && S_ISREG(st.st_mode);
    }
};

// A binary glTF's header and first chunk must fit in the file: assimp allocates and clears what
// the header claims before it looks further (2 GB, and 9 s, for a 40-byte file).
void checkGlbHeader(const std::string& path) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) refuse("cannot open the file");
    unsigned char head[20] = {};
    const size_t got = std::fread(head, 1, sizeof head, f);
    std::fseek(f, 0, SEEK_END);
    const long size = std::ftell(f);
    std::fclose(f);
    if (got < 12 || std::memcmp(head, "glTF", 4) != 0) return;  // not binary glTF
    auto word = [&](int i) {
        return uint32_t(head[4 * i]) | uint32_t(head[4 * i + 1]) << 8 |
               uint32_t(head[4 * i + 2]) << 16 | uint32_t(head[4 * i + 3]) << 24;
    };
    const uint32_t version = word(1), length = word(2);
    if (version != 1 && version != 2)
        refuse("a binary glTF of version " + std::to_string(version) + " (Drapery reads 2)");
    if (got < 20 || length > uint64_t(size) || length < 20)
        refuse("the binary glTF header states " + std::to_string(length) +
               " bytes, but the file holds " + std::to_string(size) + " (truncated or damaged)");
    // Version 2: the JSON chunk's length; version 1: the content's.
    if (uint64_t(word(3)) + 20 > length)
        refuse("the binary glTF's first chunk of " + std::to_string(word(3)) +
               " bytes runs past the file's end (truncated or damaged)");
}

// assimp's progress, passed on as "progress F" lines at most every 2%.
class ProgressLines : public Assimp::ProgressHandler {
public:
    bool Update(float percentage) override {
        if (!(percentage >= 0) || percentage > 1) return true;
        if (percentage >= m_last + 0.02f) {
            m_last = percentage;
            std::fprintf(stderr, "progress %.3f\n", double(percentage) * 0.9);
            std::fflush(stderr);
        }
        return true;
    }

private:
    float m_last = 0;
};

class Out {
public:
    void bytes(const void* p, size_t n) {
        if (n && std::fwrite(p, 1, n, stdout) != n) refuse("cannot write to Drapery (pipe closed)");
    }
    void u8(uint8_t v) { bytes(&v, 1); }
    void u32(uint32_t v) { bytes(&v, 4); }  // little-endian hosts only (x86-64, arm64)
    void f32(float v) { bytes(&v, 4); }
    void f64(double v) { bytes(&v, 8); }
    void string(const std::string& s) {
        u32(uint32_t(s.size()));
        bytes(s.data(), s.size());
    }
};

// A 4 × 4 transform in double precision (assimp keeps them in float).
using Matrix = std::array<double, 16>;

Matrix identity() {
    return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
}

Matrix times(const Matrix& a, const aiMatrix4x4& b) {
    const double m[16] = {b.a1, b.a2, b.a3, b.a4, b.b1, b.b2, b.b3, b.b4,
                          b.c1, b.c2, b.c3, b.c4, b.d1, b.d2, b.d3, b.d4};
    Matrix r{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[size_t(4 * i + k)] * m[4 * k + j];
            r[size_t(4 * i + j)] = s;
        }
    return r;
}

// A metadata entry as a number, if it is one.
bool metaNumber(const aiMetadata* meta, const char* key, double& value) {
    if (!meta) return false;
    for (unsigned i = 0; i < meta->mNumProperties; ++i) {
        if (std::strcmp(meta->mKeys[i].C_Str(), key) != 0 || !meta->mValues[i].mData) continue;
        const void* d = meta->mValues[i].mData;
        switch (meta->mValues[i].mType) {
            case AI_BOOL:
                value = *static_cast<const bool*>(d);
                return true;
            case AI_INT32:
                value = *static_cast<const int32_t*>(d);
                return true;
            case AI_UINT64:
                value = double(*static_cast<const uint64_t*>(d));
                return true;
            case AI_FLOAT:
                value = *static_cast<const float*>(d);
                return true;
            case AI_DOUBLE:
                value = *static_cast<const double*>(d);
                return true;
            default:
                return false;
        }
    }
    return false;
}

// What the file states of its frame. glTF is Y up in metres by its specification; assimp turns
// COLLADA to Y up and scales it to metres itself; FBX states its up axis and its unit (in
// centimetres per unit) in its global settings, which assimp passes on as metadata without
// applying them.
void frameOf(const aiScene* scene, const std::string& ext, std::string& up, double& metres) {
    up.clear();
    metres = 0;
    if (ext == ".gltf" || ext == ".glb" || ext == ".dae") {
        up = "+y";
        metres = 1;
        return;
    }
    double axis = 0, sign = 1, unit = 0;
    if (metaNumber(scene->mMetaData, "UpAxis", axis) && (axis == 0 || axis == 1 || axis == 2)) {
        if (metaNumber(scene->mMetaData, "UpAxisSign", sign) && sign < 0)
            up = "-";
        else
            up = "+";
        up += char('x' + int(axis));
    }
    if (metaNumber(scene->mMetaData, "UnitScaleFactor", unit) && std::isfinite(unit) && unit > 0)
        metres = unit / 100;
}

std::string formatName(const std::string& path) {
    const std::string ext = drapery::lowerExtension(path);
    if (ext == ".gltf" || ext == ".glb") return "glTF 2.0";
    if (ext == ".fbx") return "FBX";
    if (ext == ".dae") return "COLLADA";
    return ext;
}

struct Instance {
    const aiMesh* mesh;
    Matrix transform;
    std::string name;
};

std::string nameOf(const aiNode* node, const aiMesh* mesh, unsigned index) {
    std::string n = node && node->mName.length ? node->mName.C_Str() : "";
    const std::string m = mesh->mName.length ? mesh->mName.C_Str() : "";
    if (n.empty()) n = m;
    if (n.empty()) n = "mesh " + std::to_string(index + 1);
    // Names reach dialogs and messages: no control characters, at most 200 bytes.
    for (char& c : n)
        if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    if (n.size() > 200) n.resize(200);
    return n;
}

// Every mesh of every node, with the node's transform from the root.
std::vector<Instance> instances(const aiScene* scene) {
    std::vector<Instance> out;
    std::vector<std::pair<const aiNode*, Matrix>> stack;
    if (scene->mRootNode) stack.push_back({scene->mRootNode, identity()});
    size_t visited = 0;
    while (!stack.empty()) {
        auto [node, parent] = stack.back();
        stack.pop_back();
        if (++visited > kMaxNodes)
            refuse("the file holds more than " + std::to_string(kMaxNodes) + " scene nodes");
        const Matrix m = times(parent, node->mTransformation);
        for (unsigned i = 0; i < node->mNumMeshes; ++i) {
            const unsigned k = node->mMeshes[i];
            if (k >= scene->mNumMeshes || !scene->mMeshes[k])
                refuse("a scene node refers to mesh " + std::to_string(k) + " of " +
                       std::to_string(scene->mNumMeshes));
            out.push_back({scene->mMeshes[k], m, nameOf(node, scene->mMeshes[k], k)});
        }
        for (unsigned i = node->mNumChildren; i-- > 0;)
            if (node->mChildren && node->mChildren[i]) stack.push_back({node->mChildren[i], m});
    }
    // A scene without nodes (some readers leave them out) still has its meshes.
    if (out.empty() && !scene->mRootNode)
        for (unsigned k = 0; k < scene->mNumMeshes; ++k)
            if (scene->mMeshes[k])
                out.push_back(
                    {scene->mMeshes[k], identity(), nameOf(nullptr, scene->mMeshes[k], k)});
    return out;
}

// AddressSanitizer reserves terabytes of address space for its shadow: under it (the sanitizer
// test build) the address-space cap is left off, and one allocation is capped at 1 GB instead
// (refused as bad_alloc, as the cap refuses it otherwise), so a file is read or refused alike.
#if defined(__SANITIZE_ADDRESS__)
#define DRAPERY_READER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DRAPERY_READER_ASAN 1
#endif
#endif
#ifdef DRAPERY_READER_ASAN
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

void setLimits(uint64_t memoryMb, uint64_t cpuSeconds) {
    if (memoryMb && !kSanitized) {
        const rlimit as{rlim_t(memoryMb) << 20, rlim_t(memoryMb) << 20};
        setrlimit(RLIMIT_AS, &as);
    }
    if (cpuSeconds) {
        const rlimit cpu{rlim_t(cpuSeconds), rlim_t(cpuSeconds + 5)};
        setrlimit(RLIMIT_CPU, &cpu);
    }
    const rlimit core{0, 0};  // a crash leaves no core file behind
    setrlimit(RLIMIT_CORE, &core);
}

int run(int argc, char** argv) {
    std::string path;
    uint64_t memoryMb = 0, cpuSeconds = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if ((a == "--max-memory-mb" || a == "--max-cpu-s") && i + 1 < argc) {
            const uint64_t v = std::strtoull(argv[++i], nullptr, 10);
            (a == "--max-memory-mb" ? memoryMb : cpuSeconds) = v;
        } else if (path.empty()) {
            path = a;
        } else {
            refuse("usage: drapery-scene-reader FILE [--max-memory-mb N] [--max-cpu-s N]");
        }
    }
    if (path.empty())
        refuse("usage: drapery-scene-reader FILE [--max-memory-mb N] [--max-cpu-s N]");
    setLimits(memoryMb, cpuSeconds);
    checkGlbHeader(path);

    Assimp::Importer importer;
    importer.SetIOHandler(new BoundedIOSystem);  // the importer owns it
    importer.SetProgressHandler(new ProgressLines);
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                                aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    // COLLADA nodes by the names the modelling tool showed, not their ids.
    importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_USE_COLLADA_NAMES, true);
    // Only the geometry: materials, animations, cameras and lights are not read further. FBX
    // and COLLADA come as a vertex per face corner and are joined; glTF is indexed already
    // (joining it took a third of a 100k-face import), and the weld of buildClothMesh joins
    // what coincides in either.
    const std::string ext = drapery::lowerExtension(path);
    unsigned flags =
        aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_ValidateDataStructure;
    if (ext != ".gltf" && ext != ".glb") flags |= aiProcess_JoinIdenticalVertices;
    const aiScene* scene = importer.ReadFile(path, flags);
    if (!scene) {
        std::string why = importer.GetErrorString();
        while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
        for (char& c : why)
            if (static_cast<unsigned char>(c) < 0x20) c = ' ';
        // assimp's words where they say what is wrong; its two vaguest put plainly.
        if (why.find("No suitable reader found") != std::string::npos)
            why = "not a readable " + formatName(path) + " file (damaged, truncated, or another " +
                  "format under this extension)";
        else if (why.find("mNumMeshes is 0") != std::string::npos)
            why = "the file holds no mesh";
        refuse(why.empty() ? std::string("assimp could not read the file") : why);
    }
    if (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)
        refuse(scene->mNumMeshes == 0
                   ? "the file holds no mesh assimp could read (its geometry is damaged, or there "
                     "is none)"
                   : "assimp read the file only in part (it is damaged)");

    const std::vector<Instance> list = instances(scene);
    uint64_t vertices = 0, triangles = 0;
    for (const Instance& in : list) {
        vertices += in.mesh->mNumVertices;
        triangles += in.mesh->mNumFaces;
    }
    if (vertices > kMaxVertices || triangles > kMaxTriangles)
        refuse("the scene holds " + std::to_string(vertices) + " vertices and " +
               std::to_string(triangles) + " triangles with every instance placed, beyond what " +
               "Drapery reads (" + std::to_string(kMaxVertices) + " vertices)");

    std::string up;
    double metres = 0;
    frameOf(scene, drapery::lowerExtension(path), up, metres);
    const std::string format = formatName(path);

    std::vector<char> buffer(size_t(1) << 20);
    std::setvbuf(stdout, buffer.data(), _IOFBF, buffer.size());
    Out out;
    out.bytes(ss::kMagic, sizeof ss::kMagic);
    out.string(format);
    out.string(up);
    out.f64(metres);
    // Meshes without triangles (lines and points that were sorted out) are left out.
    std::vector<const Instance*> kept;
    for (const Instance& in : list)
        if (in.mesh->mNumVertices && in.mesh->mNumFaces && in.mesh->mVertices && in.mesh->mFaces &&
            (in.mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE))
            kept.push_back(&in);
    out.u32(uint32_t(kept.size()));
    for (const Instance* in : kept) {
        const aiMesh* mesh = in->mesh;
        const Matrix& m = in->transform;
        const unsigned nv = mesh->mNumVertices;
        std::vector<std::array<uint32_t, 3>> tris;
        tris.reserve(mesh->mNumFaces);
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices != 3) continue;  // points and lines left in a mixed mesh
            if (!face.mIndices) refuse("a face of mesh '" + in->name + "' has no indices");
            std::array<uint32_t, 3> t{};
            for (int k = 0; k < 3; ++k) {
                t[size_t(k)] = face.mIndices[k];
                if (t[size_t(k)] >= nv)
                    refuse("a face of mesh '" + in->name + "' refers to vertex " +
                           std::to_string(t[size_t(k)]) + " of " + std::to_string(nv));
            }
            tris.push_back(t);
        }
        const bool uv = mesh->mTextureCoords[0] != nullptr;
        out.string(in->name);
        out.u32(nv);
        out.u32(uint32_t(tris.size()));
        out.u8(uv ? 1 : 0);
        for (unsigned i = 0; i < nv; ++i) {
            const aiVector3D& p = mesh->mVertices[i];
            for (int r = 0; r < 3; ++r)
                out.f64(m[size_t(4 * r)] * p.x + m[size_t(4 * r + 1)] * p.y +
                        m[size_t(4 * r + 2)] * p.z + m[size_t(4 * r + 3)]);
        }
        if (uv)
            for (unsigned i = 0; i < nv; ++i) {
                out.f32(mesh->mTextureCoords[0][i].x);
                out.f32(mesh->mTextureCoords[0][i].y);
            }
        for (const auto& t : tris) out.bytes(t.data(), sizeof t);
    }
    out.bytes(ss::kEnd, sizeof ss::kEnd);
    if (std::fflush(stdout) != 0) refuse("cannot write to Drapery (pipe closed)");
    std::fprintf(stderr, "progress 1\n");
    return 0;
}

}  // namespace

#ifdef DRAPERY_READER_ASAN
extern "C" const char* __asan_default_options() {
    return "allocator_may_return_null=1:max_allocation_size_mb=1024";
}
#endif

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::bad_alloc&) {
        refuse("the file needs more memory than Drapery lets its reader take");
    } catch (const std::exception& e) {
        refuse(std::string("assimp failed: ") + e.what());
    } catch (...) {
        refuse("assimp failed with an unknown exception");
    }
}
