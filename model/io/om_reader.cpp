#include "io/om_reader.h"

#include "errors.h"
#include "io/byte_cursor.h"

namespace drapery {

namespace {

// Chunk header fields (16 bits, least significant first): reserved 1, named 1, entity 3, type 4,
// signed 1, float 1, dimension - 1 (3 bits), size code 2.
struct ChunkHeader {
    bool named = false;
    int entity = 0, type = 0;
    bool isFloat = false;
    int dim = 1;
    int sizeCode = 0;
    size_t scalarBytes() const { return isFloat ? size_t(4) << sizeCode : size_t(1) << sizeCode; }
};

enum Entity { kVertex = 0, kMesh = 1, kFace = 2, kEdge = 4, kHalfedge = 6, kSentinel = 7 };
enum Type {
    kPos = 0,
    kNormal = 1,
    kTexcoord = 2,
    kStatus = 3,
    kColor = 4,
    kCustom = 6,
    kTopology = 7
};

// The .om reader's view of the bytes: little-endian, and indices as OpenMesh stores them.
class Cursor : public ByteCursor {
public:
    using ByteCursor::ByteCursor;
    uint64_t unsignedLE(size_t n, const char* what) { return unsignedInt(n, what); }
    // An index as OpenMesh stores it: unsigned of the chunk's width, 32 bits read as signed so
    // that -1 ("none") survives.
    int64_t index(size_t n, const char* what) {
        const uint64_t u = unsignedLE(n, what);
        return n == 4 ? int64_t(int32_t(uint32_t(u))) : int64_t(u);
    }
};

int version(int major, int minor) {
    return ((major & 0x07) << 5) | (minor & 0x1f);
}

}  // namespace

PolygonSoup readOmSoup(std::string_view bytes, const std::string& what) {
    Cursor in(bytes, what);
    if (bytes.size() < 16 || bytes[0] != 'O' || bytes[1] != 'M')
        throw FileFormatError(what + ": not an OpenMesh .om file (no 'OM' header)");
    in.skip(2, "the header");
    const char kind = char(in.unsignedLE(1, "the header"));
    if (kind != 'T' && kind != 'Q' && kind != 'P')
        in.fail(std::string("unknown mesh kind '") +
                (kind >= 32 && kind < 127 ? std::string(1, kind) : "?") + "'");
    const int fileVersion = int(in.unsignedLE(1, "the header"));
    if (fileVersion > version(2, 2))
        in.fail("written by a newer OpenMesh (format " + std::to_string(fileVersion >> 5) + "." +
                std::to_string(fileVersion & 0x1f) + "; Drapery reads up to 2.2)");
    const uint64_t nv = in.unsignedLE(4, "the header"), nf = in.unsignedLE(4, "the header"),
                   ne = in.unsignedLE(4, "the header");
    // Every element takes at least a byte in some chunk: counts beyond the file's size are lies.
    const uint64_t limit = bytes.size();
    if (nv > limit || nf > limit || ne > limit)
        in.fail("the header declares " + std::to_string(nv) + " vertices, " + std::to_string(nf) +
                " faces and " + std::to_string(ne) + " edges, more than the file can hold");

    PolygonSoup soup;
    bool havePositions = false, haveFaces = false;
    std::vector<int64_t> faceHalfedge;  // format >= 2.0
    std::vector<int64_t> next, target;  // per halfedge
    bool haveHalfedges = false;
    while (!in.atEnd()) {
        const uint64_t raw = in.unsignedLE(2, "a chunk header");
        ChunkHeader h;
        h.named = (raw >> 1) & 1;
        h.entity = int((raw >> 2) & 7);
        h.type = int((raw >> 5) & 15);
        h.isFloat = (raw >> 10) & 1;
        h.dim = int((raw >> 11) & 7) + 1;
        h.sizeCode = int((raw >> 14) & 3);
        if (h.entity == kSentinel) break;
        if (h.named) in.skip(in.unsignedLE(1, "a property name"), "a property name");
        uint64_t count = 0;
        switch (h.entity) {
            case kVertex:
                count = nv;
                break;
            case kFace:
                count = nf;
                break;
            case kEdge:
                count = ne;
                break;
            case kHalfedge:
                count = 2 * ne;
                break;
            case kMesh:
                count = 1;
                break;
            default:
                in.fail("a chunk of unknown kind " + std::to_string(h.entity));
        }
        if (h.type == kCustom) {
            // [type name, format > 2.1] a 32-bit byte count, then the bytes.
            if (fileVersion > version(2, 1))
                in.skip(in.unsignedLE(1, "a property type"), "a property type");
            in.skip(in.unsignedLE(4, "a custom property"), "a custom property");
            continue;
        }
        const size_t width = size_t(1) << h.sizeCode;  // integer bytes for topology
        if (h.type == kTopology) {
            // Topology is always integers (OpenMesh sets the float flag on these chunks anyway).
            if (h.entity == kFace && fileVersion < version(2, 0)) {
                // Faces as vertex indices: a 16-bit corner count per face for polygon meshes.
                soup.reserveFaces(size_t(std::min<uint64_t>(nf, in.left())));
                for (uint64_t f = 0; f < nf; ++f) {
                    const uint64_t corners = kind == 'T'   ? 3
                                             : kind == 'Q' ? 4
                                                           : in.unsignedLE(2, "a face");
                    in.need(size_t(corners) * width, "a face");
                    for (uint64_t k = 0; k < corners; ++k)
                        soup.corners.push_back(in.index(width, "a face"));
                    soup.faceStart.push_back(soup.corners.size());
                }
                haveFaces = true;
            } else if (h.entity == kFace) {
                in.need(size_t(nf) * width, "the face topology");
                faceHalfedge.resize(size_t(nf));
                for (auto& e : faceHalfedge) e = in.index(width, "the face topology");
                haveFaces = true;
            } else if (h.entity == kHalfedge) {
                // Per edge, for each of its two halfedges: next halfedge, target vertex, face.
                in.need(size_t(ne) * 6 * width, "the halfedge topology");
                next.resize(size_t(2 * ne));
                target.resize(size_t(2 * ne));
                for (uint64_t e = 0; e < 2 * ne; ++e) {
                    next[size_t(e)] = in.index(width, "the halfedge topology");
                    target[size_t(e)] = in.index(width, "the halfedge topology");
                    in.index(width,
                             "the halfedge topology");  // its face: implied by the face loops
                }
                haveHalfedges = true;
            } else {
                in.skip(count * width, "a topology chunk");  // vertex → outgoing halfedge
            }
            continue;
        }
        const uint64_t itemBytes = uint64_t(h.dim) * (h.type == kStatus ? 4 : h.scalarBytes());
        if (h.type == kPos && h.entity == kVertex) {
            if (!h.isFloat || h.dim != 3 || (h.sizeCode != 0 && h.sizeCode != 1))
                in.fail("vertex positions that are not 3 floats or doubles");
            const size_t scalar = h.scalarBytes();
            in.need(size_t(nv) * 3 * scalar, "the vertex positions");
            soup.points.resize(size_t(nv));
            for (auto& p : soup.points)
                for (int k = 0; k < 3; ++k) p[k] = in.real(scalar, "the vertex positions");
            havePositions = true;
            continue;
        }
        if (count > 0 && itemBytes > in.left() / count)
            in.fail("a chunk larger than the rest of the file");
        in.skip(count * itemBytes, "a property chunk");
    }
    if (!havePositions) throw FileFormatError(what + ": the .om file has no vertex positions");
    if (!haveFaces) throw FileFormatError(what + ": the .om file has no faces");
    if (!faceHalfedge.empty()) {
        if (!haveHalfedges)
            throw FileFormatError(what + ": the .om file has faces but no halfedge topology");
        const int64_t nh = int64_t(next.size());
        for (size_t f = 0; f < faceHalfedge.size(); ++f) {
            std::vector<int64_t> face;
            const int64_t start = faceHalfedge[f];
            int64_t h = start;
            do {
                if (h < 0 || h >= nh || target[size_t(h)] < 0 || target[size_t(h)] >= int64_t(nv) ||
                    int64_t(face.size()) >= nh)
                    throw FileFormatError(what + ": face " + std::to_string(f) +
                                          " has a broken halfedge loop (corrupt topology)");
                face.push_back(target[size_t(h)]);
                h = next[size_t(h)];
            } while (h != start);
            soup.addFace(face);
        }
    }
    return soup;
}

}  // namespace drapery
