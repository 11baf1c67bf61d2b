#include "io/mesh_io.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "errors.h"
#include "io/atomic_file.h"
#include "io/om_reader.h"

namespace drapery {

namespace {

constexpr double kMaxCoordinate = 1e15;

struct SoupOverflow {};

// OpenMesh's readers and writers chat on their log streams; Drapery reports findings itself.
void quietOpenMesh() {
    static const bool done = [] {
        omlog().disable();
        omout().disable();
        return true;
    }();
    (void)done;
}

// Records what a reader finds without interpreting it. Element counts are capped by what the file
// could possibly hold, so a header claiming 10^9 vertices cannot exhaust memory.
class SoupImporter final : public OpenMesh::IO::BaseImporter {
public:
    SoupImporter(PolygonSoup& soup, size_t maxElements) : m_soup(soup), m_max(maxElements) {}

    VertexHandle add_vertex(const OpenMesh::Vec3f& p) override {
        return add_vertex(OpenMesh::Vec3d(p[0], p[1], p[2]));
    }
    VertexHandle add_vertex(const OpenMesh::Vec3d& p) override {
        if (m_soup.points.size() >= m_max) throw SoupOverflow{};
        m_soup.points.push_back(p);
        return VertexHandle(int(m_soup.points.size() - 1));
    }
    VertexHandle add_vertex() override { return add_vertex(OpenMesh::Vec3d(0, 0, 0)); }
    HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
    FaceHandle add_face(const VHandles& idx) override {
        if (m_soup.faces.size() >= m_max) throw SoupOverflow{};
        std::vector<int64_t> f;
        f.reserve(idx.size());
        for (auto v : idx) f.push_back(v.idx());
        m_soup.faces.push_back(std::move(f));
        return FaceHandle(int(m_soup.faces.size() - 1));
    }
    FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
    void add_face_texcoords(FaceHandle, VertexHandle,
                            const std::vector<OpenMesh::Vec2f>&) override {}
    void add_face_texcoords(FaceHandle, VertexHandle,
                            const std::vector<OpenMesh::Vec3f>&) override {}
    void set_face_texindex(FaceHandle, int) override {}
    void set_point(VertexHandle v, const OpenMesh::Vec3f& p) override {
        if (v.is_valid() && size_t(v.idx()) < m_soup.points.size())
            m_soup.points[v.idx()] = OpenMesh::Vec3d(p[0], p[1], p[2]);
    }
    void set_halfedge(VertexHandle, HalfedgeHandle) override {}
    void set_normal(VertexHandle, const OpenMesh::Vec3f&) override {}
    void set_normal(VertexHandle, const OpenMesh::Vec3d&) override {}
    void set_color(VertexHandle, const OpenMesh::Vec3uc&) override {}
    void set_color(VertexHandle, const OpenMesh::Vec4uc&) override {}
    void set_color(VertexHandle, const OpenMesh::Vec3f&) override {}
    void set_color(VertexHandle, const OpenMesh::Vec4f&) override {}
    void set_texcoord(VertexHandle, const OpenMesh::Vec2f&) override {}
    void set_status(VertexHandle, const OpenMesh::Attributes::StatusInfo&) override {}
    void set_next(HalfedgeHandle, HalfedgeHandle) override {}
    void set_face(HalfedgeHandle, FaceHandle) override {}
    void request_face_texcoords2D() override {}
    void set_texcoord(HalfedgeHandle, const OpenMesh::Vec2f&) override {}
    void set_texcoord(VertexHandle, const OpenMesh::Vec3f&) override {}
    void set_texcoord(HalfedgeHandle, const OpenMesh::Vec3f&) override {}
    void set_status(HalfedgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
    void set_color(EdgeHandle, const OpenMesh::Vec3uc&) override {}
    void set_color(EdgeHandle, const OpenMesh::Vec4uc&) override {}
    void set_color(EdgeHandle, const OpenMesh::Vec3f&) override {}
    void set_color(EdgeHandle, const OpenMesh::Vec4f&) override {}
    void set_status(EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
    void set_normal(FaceHandle, const OpenMesh::Vec3f&) override {}
    void set_normal(FaceHandle, const OpenMesh::Vec3d&) override {}
    void set_color(FaceHandle, const OpenMesh::Vec3uc&) override {}
    void set_color(FaceHandle, const OpenMesh::Vec4uc&) override {}
    void set_color(FaceHandle, const OpenMesh::Vec3f&) override {}
    void set_color(FaceHandle, const OpenMesh::Vec4f&) override {}
    void set_status(FaceHandle, const OpenMesh::Attributes::StatusInfo&) override {}
    void add_texture_information(int, std::string) override {}
    void reserve(unsigned int nv, unsigned int, unsigned int nf) override {
        m_soup.points.reserve(std::min<size_t>(nv, m_max));
        m_soup.faces.reserve(std::min<size_t>(nf, m_max));
    }
    size_t n_vertices() const override { return m_soup.points.size(); }
    size_t n_faces() const override { return m_soup.faces.size(); }
    size_t n_edges() const override { return 0; }

private:
    PolygonSoup& m_soup;
    size_t m_max;
};

struct DoubleTraits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
    using Normal = OpenMesh::Vec3d;
};
using PolyMeshD = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

std::string plural(size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

// Reads the first bytes of a file (headers are small).
std::string readHead(const std::string& path, size_t n) {
    std::ifstream in(path, std::ios::binary);
    std::string head(n, '\0');
    in.read(head.data(), std::streamsize(n));
    head.resize(size_t(in.gcount()));
    return head;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

// ASCII OFF: OpenMesh's reader trusts each face's corner count and reads that many indices even
// past the line (a garbage count of 74 million took seconds and gigabytes: found by fuzzing), so
// every face line is checked to hold its count of indices first, and every vertex line its three
// coordinates (so both read the same lines as faces).
// Whether an OFF file is binary: the word BINARY right after the magic word, as OpenMesh's
// reader decides. (Looking for "binary" anywhere in the head took a text file whose vertex lines
// held the word for binary, skipped the check of its faces, and let OpenMesh read a face of 74
// million corners: found by fuzzing.)
bool offIsBinary(const std::string& head) {
    std::istringstream in(head);
    std::string magic, word;
    in >> magic >> word;
    return lower(word) == "binary";
}

void checkOffFaces(const std::string& path, uint64_t nv, uint64_t nf) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    size_t lineNo = 0;
    bool header = true;
    uint64_t vertices = 0, faces = 0;
    int countsSeen = 0;
    while (faces < nf && std::getline(in, line)) {
        ++lineNo;
        const size_t hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        std::istringstream ls(line);
        std::vector<std::string> tokens;
        for (std::string t; ls >> t;) tokens.push_back(t);
        if (tokens.empty()) continue;
        if (header) {
            // The magic word, then the counts: on its line, or the whole next line.
            if (countsSeen++ == 0 && tokens.size() == 1) continue;
            header = false;
            continue;
        }
        if (vertices < nv) {
            // OpenMesh reads a vertex's three coordinates word by word, across lines, and then
            // the rest of the line: a vertex line with fewer than three made it read one line
            // more than this check, and then take a coordinate for a face's corner count
            // (10^13 of them: found by fuzzing).
            if (tokens.size() < 3)
                throw FileFormatError(path + ": line " + std::to_string(lineNo) +
                                      " is a vertex with " + std::to_string(tokens.size()) +
                                      " coordinate" + (tokens.size() == 1 ? "" : "s") +
                                      ", not three");
            ++vertices;
            continue;
        }
        const std::string& k = tokens[0];
        if (k.empty() || k.size() > 9 || k.find_first_not_of("0123456789") != std::string::npos ||
            std::stoull(k) + 1 > tokens.size())
            throw FileFormatError(path + ": line " + std::to_string(lineNo) +
                                  " is a face whose corner count '" + k.substr(0, 24) +
                                  "' does not match its " + std::to_string(tokens.size() - 1) +
                                  " indices");
        ++faces;
    }
    if (faces < nf)
        throw FileFormatError(path + ": the file ends after " + std::to_string(faces) + " of its " +
                              std::to_string(nf) + " faces (truncated)");
}

// ---- PLY ------------------------------------------------------------------------------------
// OpenMesh's PLY reader trusts what it reads: an element without a count or a count beyond 32 bits
// made it loop forever, a property before any element crashed it, and a list count that is
// negative or larger than the file made it read billions of values or reserve gigabytes (all
// found by fuzzing). So the file is checked first the way that reader will read it: the header
// token by token (it reads the header as a stream of words, not as lines, so a line with extra
// words is refused here rather than read two ways), the binary body from the byte OpenMesh seeks
// to, and the body value by value, every list count checked against its type and the bytes left.

struct PlyProperty {
    int size = 0;           // a scalar's or a list item's bytes
    bool integer = false;   // a scalar's or a list item's type is an integer type
    int countSize = 0;      // 0: a scalar; else the list count's bytes
    uint64_t countMax = 0;  // the largest count the list's count type holds
};

struct PlyElement {
    std::string name;
    uint64_t count = 0;
    std::vector<PlyProperty> properties;
};

int plyTypeSize(const std::string& t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "double" || t == "float64") return 8;
    return 4;
}

bool plyTypeIsInteger(const std::string& t) {
    return t != "float" && t != "double" && t != "float32" && t != "float64";
}

uint64_t plyCountMax(const std::string& t) {
    if (t == "char" || t == "int8") return 127;
    if (t == "uchar" || t == "uint8") return 255;
    if (t == "short" || t == "int16") return 32767;
    if (t == "ushort" || t == "uint16") return 65535;
    return 0x7fffffff;
}

bool isPlyInteger(const std::string& t) {
    const size_t start = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
    return t.size() > start && t.size() <= 20 &&
           t.find_first_not_of("0123456789", start) == std::string::npos;
}

bool isPlyReal(const std::string& t) {
    if (t.empty() || t.size() > 64 || t.find_first_not_of("0123456789+-.eE") != std::string::npos)
        return false;
    char* end = nullptr;
    std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size();
}

// std::getline that stops after `limit` characters: a hostile file that is one multi-gigabyte
// line is not read into memory. False at the end of the input with nothing read.
bool getlineAtMost(std::istream& in, std::string& line, size_t limit) {
    line.clear();
    for (int c; line.size() < limit && (c = in.get()) != std::char_traits<char>::eof();) {
        if (c == '\n') return true;
        line.push_back(char(c));
    }
    return !line.empty();
}

void checkPly(const std::string& path, uint64_t size) {
    static const std::set<std::string> types{
        "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
        "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
    std::ifstream in(path, std::ios::binary);
    std::string line, previous;
    bool binary = false, bigEndian = false, previousComment = false, previousCrlf = false;
    uint64_t minBytes = 0, headerBytes = 0;
    int lineNo = 0;
    std::vector<PlyElement> elements;
    const auto bad = [&](const std::string& why) {
        throw FileFormatError(path + ": line " + std::to_string(lineNo) + " of the PLY header " +
                              why + " ('" + line.substr(0, 40) + "')");
    };
    bool ended = false;
    constexpr uint64_t kMaxHeader = 1u << 16;
    while (getlineAtMost(in, line, size_t(kMaxHeader + 1 - headerBytes))) {
        ++lineNo;
        headerBytes += line.size() + 1;
        if (headerBytes > kMaxHeader) break;
        const bool crlf = !line.empty() && line.back() == '\r';
        if (crlf) line.pop_back();
        for (char ch : line)
            if ((unsigned char)ch < 32 && ch != '\t')
                bad("holds a control character");
            else if ((unsigned char)ch > 126)
                bad("holds a byte that is not ASCII");
        std::istringstream ls(line);
        std::vector<std::string> w;
        for (std::string t; ls >> t;) w.push_back(t);
        const std::string word = w.empty() ? std::string() : w[0];
        if (lineNo == 1) {
            if (w.size() != 1 || word != "ply") bad("is not 'ply'");
        } else if (lineNo == 2) {
            if (w.size() != 3 || word != "format" || w[2] != "1.0" ||
                (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
                bad("is not 'format ascii|binary_little_endian|binary_big_endian 1.0'");
            binary = w[1] != "ascii";
            bigEndian = w[1] == "binary_big_endian";
        } else if (word == "element") {
            if (w.size() != 3 || !isPlyInteger(w[2]) || w[2][0] == '-' || w[2][0] == '+')
                bad("is not 'element NAME COUNT'");
            const uint64_t count = std::stoull(w[2]);
            if (count > 0xffffffffu)  // OpenMesh reads counts as 32 bits
                throw FileFormatError(path + ": the header declares " + w[2] + " " + w[1] +
                                      " elements (corrupt)");
            elements.push_back({w[1], count, {}});
        } else if (word == "property") {
            if (elements.empty()) bad("is a property before any element");
            PlyProperty p;
            if (w.size() >= 2 && w[1] == "list") {
                if (w.size() != 5) bad("is not 'property list COUNT_TYPE ITEM_TYPE NAME'");
                if (!types.count(w[2]) || !types.count(w[3])) bad("has a list of an unknown type");
                if (!plyTypeIsInteger(w[2])) bad("has a list whose count is not an integer type");
                p.countSize = plyTypeSize(w[2]);
                p.countMax = plyCountMax(w[2]);
                p.size = plyTypeSize(w[3]);
                p.integer = plyTypeIsInteger(w[3]);
            } else {
                if (w.size() != 3) bad("is not 'property TYPE NAME'");
                if (!types.count(w[1])) bad("has a property of an unknown type");
                p.size = plyTypeSize(w[1]);
                p.integer = plyTypeIsInteger(w[1]);
            }
            elements.back().properties.push_back(p);
            minBytes += elements.back().count * (binary ? 1 : 2);
        } else if (word == "comment") {
        } else if (word == "obj_info" || word.empty()) {
            // OpenMesh reads an obj_info line's words as keywords.
            for (const std::string& t : w)
                if (t == "element" || t == "property" || t == "end_header" || t == "comment")
                    bad("is ambiguous");
        } else if (word == "end_header") {
            if (w.size() != 1) bad("is not 'end_header' alone");
            // Binary data: OpenMesh seeks 12 bytes (14 with CR LF) past the end of the last word
            // before end_header; that is where the data starts only if end_header directly follows
            // a line that is not a comment and ends in its last word.
            if (binary && (previousComment || previous.empty() ||
                           std::isspace((unsigned char)previous.back()) || previousCrlf != crlf))
                bad("follows a comment, a blank line, trailing spaces or another line ending (its "
                    "binary data "
                    "would be misread)");
            ended = true;
            break;
        } else {
            bad("is not a PLY header line");
        }
        previous = line;
        previousComment = word == "comment";
        previousCrlf = crlf;
    }
    if (!ended) {
        if (headerBytes > kMaxHeader)
            throw FileFormatError(
                path + ": the PLY header runs past 64 KB without an end_header line (not a PLY)");
        throw FileFormatError(path +
                              ": the PLY header has no end_header line (truncated or not a PLY)");
    }
    if (minBytes > size)
        throw FileFormatError(
            path +
            ": the header declares more elements than the file can hold (truncated or corrupt)");
    if (size > (uint64_t(512) << 20)) return;

    const auto truncated = [&](const PlyElement& e, uint64_t i) {
        return FileFormatError(path + ": the file ends in " + e.name + " " + std::to_string(i) +
                               " of " + std::to_string(e.count) + " (truncated)");
    };
    if (binary) {
        for (const PlyElement& e : elements) {
            if (e.properties.empty()) continue;
            for (uint64_t i = 0; i < e.count; ++i) {
                for (const PlyProperty& p : e.properties) {
                    if (p.countSize == 0) {
                        if (!in.ignore(p.size) || in.gcount() != p.size) throw truncated(e, i);
                        continue;
                    }
                    unsigned char raw[4] = {};
                    if (!in.read(reinterpret_cast<char*>(raw), p.countSize)) throw truncated(e, i);
                    uint64_t n = 0;
                    for (int k = 0; k < p.countSize; ++k)
                        n = n << 8 | raw[bigEndian ? k : p.countSize - 1 - k];
                    if (n > p.countMax)
                        throw FileFormatError(path + ": " + e.name + " " + std::to_string(i) +
                                              " has a list count " + std::to_string(n) +
                                              ", beyond its type's " + std::to_string(p.countMax) +
                                              " (negative or corrupt)");
                    const std::streamsize bytes = std::streamsize(n) * p.size;
                    if (bytes > 0 && (!in.ignore(bytes) || in.gcount() != bytes))
                        throw truncated(e, i);
                }
            }
        }
        return;
    }
    std::istringstream ls;
    std::string token;
    const auto next = [&]() -> bool {
        while (!(ls >> token)) {
            if (!std::getline(in, line)) return false;
            ++lineNo;
            ls.clear();
            ls.str(line);
        }
        return true;
    };
    const auto value = [&](const PlyElement& e, uint64_t i, bool integer) {
        if (!next()) throw truncated(e, i);
        if (!(integer ? isPlyInteger(token) : isPlyReal(token)))
            throw FileFormatError(path + ": line " + std::to_string(lineNo) + " has '" +
                                  token.substr(0, 24) + "' in " + e.name + " " + std::to_string(i) +
                                  " where " + (integer ? "an integer" : "a number") + " belongs");
    };
    for (const PlyElement& e : elements) {
        if (e.properties.empty()) continue;
        for (uint64_t i = 0; i < e.count; ++i) {
            for (const PlyProperty& p : e.properties) {
                if (p.countSize == 0) {
                    value(e, i, p.integer);
                    continue;
                }
                value(e, i, true);
                if (token[0] == '-' || token.size() > 10 ||
                    std::stoull(token.substr(token[0] == '+')) > p.countMax)
                    throw FileFormatError(
                        path + ": line " + std::to_string(lineNo) + " has a list count '" +
                        token.substr(0, 24) + "' in " + e.name + " " + std::to_string(i) +
                        " that is not a count from 0 to " + std::to_string(p.countMax));
                for (uint64_t k = std::stoull(token.substr(token[0] == '+')); k > 0; --k)
                    value(e, i, p.integer);
            }
        }
    }
}

// OFF and PLY headers declare element counts that their readers trust; a header claiming more
// elements than the file's bytes could hold is refused before any reader loops over it.
void checkDeclaredCounts(const std::string& path, const std::string& ext, uint64_t size) {
    const std::string head = readHead(path, 4096);
    std::istringstream in(head);
    if (ext == ".off") {
        // OpenMesh's OFF reader loops forever on a header it cannot parse: check it here.
        std::string magic;
        in >> magic;
        static const std::regex offMagic("(ST)?C?N?4?n?OFF");
        if (!std::regex_match(magic, offMagic))
            throw FileFormatError(path + ": does not start with an OFF header (found '" +
                                  magic.substr(0, 24) + "')");
        const bool binary = offIsBinary(head);
        std::string w1, w2;
        if (binary) in >> w1;  // "BINARY"
        if (!(in >> w1 >> w2) || w1.find_first_not_of("0123456789") != std::string::npos ||
            w2.find_first_not_of("0123456789") != std::string::npos || w1.empty() || w2.empty() ||
            w1.size() > 19 || w2.size() > 19)
            throw FileFormatError(path + ": the OFF header has no vertex and face counts (found '" +
                                  w1.substr(0, 24) + " " + w2.substr(0, 24) + "')");
        const uint64_t nv = std::stoull(w1), nf = std::stoull(w2);
        const uint64_t minBytes = binary ? nv * 12 + nf * 16 : nv * 6 + nf * 8;
        if (nv > (uint64_t(1) << 40) || nf > (uint64_t(1) << 40) || minBytes > size)
            throw FileFormatError(path + ": the header declares " + std::to_string(nv) +
                                  " vertices and " + std::to_string(nf) +
                                  " faces, more than the file can hold (truncated or corrupt)");
        if (!binary && size <= (uint64_t(512) << 20)) checkOffFaces(path, nv, nf);
    } else if (ext == ".stl") {
        // Binary STL: 80 bytes of header, a triangle count, 50 bytes per triangle.
        if (lower(head).rfind("solid", 0) != 0) {
            if (size < 84)
                throw FileFormatError(path + ": too short for a binary STL (" +
                                      std::to_string(size) + " bytes)");
            const auto* b = reinterpret_cast<const unsigned char*>(head.data());
            const uint64_t n = uint64_t(b[80]) | uint64_t(b[81]) << 8 | uint64_t(b[82]) << 16 |
                               uint64_t(b[83]) << 24;
            if (84 + 50 * n != size)
                throw FileFormatError(path + ": the header declares " + std::to_string(n) +
                                      " triangles but the file holds " +
                                      std::to_string((size - 84) / 50) + " (truncated or corrupt)");
            if (n == 0) throw FileFormatError(path + ": the STL has no triangles");
        }
    } else if (ext == ".ply") {
        checkPly(path, size);
    }
}

// A UTF-8 byte-order mark, which some editors put before a text file's first line.
bool hasByteOrderMark(const std::string& text) {
    return text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0;
}

// OpenMesh's text readers turn "nan" and "inf" into silent zeros or dropped lines; find them
// first, with the line number, in files that are text.
void checkTextNumbers(const std::string& path, const std::string& ext, uint64_t size) {
    if (ext == ".om" || size > (uint64_t(512) << 20)) return;
    const std::string head = readHead(path, 512);
    if (ext == ".ply" && head.find("format ascii") == std::string::npos) return;
    if (ext == ".stl" && lower(head).rfind("solid", 0) != 0) return;
    if (ext == ".off" && offIsBinary(head)) return;
    std::ifstream in(path, std::ios::binary);
    std::string line;
    size_t lineNo = 0;
    auto at = [&](size_t n) { return path + ": line " + std::to_string(n); };
    // OBJ: vertices so far, and the largest index a face gave (checked against them at the end);
    // STL: the vertices of the facet being read.
    int64_t vertices = 0, largest = 0;
    size_t largestLine = 0;
    int facetVertices = -1;
    while (std::getline(in, line)) {
        ++lineNo;
        if (lineNo == 1 && hasByteOrderMark(line)) line.erase(0, 3);
        if (ext == ".stl") {
            std::istringstream ws(line);
            std::string word;
            ws >> word;
            word = lower(word);
            if (word == "outer") facetVertices = 0;
            if (word == "vertex" && facetVertices >= 0) ++facetVertices;
            if (word == "endloop") {
                if (facetVertices != 3)
                    throw FileFormatError(at(lineNo) + " ends a facet of " +
                                          std::to_string(facetVertices) +
                                          " vertices (STL facets are triangles)");
                facetVertices = -1;
            }
        }
        if (ext == ".obj" && line.size() > 1 && line[0] == 'f' &&
            (line[1] == ' ' || line[1] == '\t')) {
            // OpenMesh drops faces with fewer than three corners without a word, and trips an
            // assertion on a corner without a vertex index ("/4", found by fuzzing).
            static const std::regex cornerForm("-?[0-9]+(/-?[0-9]*(/-?[0-9]*)?)?");
            std::istringstream fs(line.substr(1));
            std::string corner;
            int corners = 0;
            while (fs >> corner) {
                if (corner[0] == '#') break;
                if (corner.size() > 64 || !std::regex_match(corner, cornerForm))
                    throw FileFormatError(path + ": line " + std::to_string(lineNo) +
                                          " has a face corner '" + corner.substr(0, 24) +
                                          "' that is not v, v/vt, v//vn or v/vt/vn");
                // The vertex index: from 1 up to the vertices in the file, or from -1 back to
                // the first vertex before this line (OpenMesh wraps larger ones into the
                // wrong vertex or drops the face).
                const std::string digits = corner.substr(0, corner.find('/'));
                const bool negative = digits[0] == '-';
                const std::string magnitude = digits.substr(negative ? 1 : 0);
                const int64_t index = magnitude.size() > 10 ? INT64_MAX : std::stoll(magnitude);
                if (index == 0 || index > INT32_MAX || (negative && index > vertices))
                    throw FileFormatError(
                        path + ": line " + std::to_string(lineNo) + " has a face corner '" +
                        corner.substr(0, 24) + "' whose vertex index is " +
                        (index == 0 ? std::string("0 (OBJ counts from 1)")
                         : negative
                             ? "beyond the " + std::to_string(vertices) + " vertices before it"
                             : std::string("beyond any mesh's (2^31 - 1 at most)")));
                if (!negative && index > largest) {
                    largest = index;
                    largestLine = lineNo;
                }
                ++corners;
            }
            if (corners < 3)
                throw FileFormatError(path + ": line " + std::to_string(lineNo) +
                                      " is a face with " + std::to_string(corners) +
                                      " corners (at least 3; a truncated file?)");
        }
        if (ext == ".obj" && line.size() > 1 && line[0] == 'v' &&
            (line[1] == ' ' || line[1] == '\t')) {
            std::istringstream vs(line.substr(1));
            std::string word;
            int coordinates = 0;
            while (coordinates < 3 && vs >> word && word[0] != '#') {
                // A coordinate that does not read as a number, or reads as one out of a
                // double's range: OpenMesh drops the line, and every later index would shift by
                // one onto the wrong vertex.
                const char* begin = word.c_str();
                char* end = nullptr;
                errno = 0;
                const double value = std::strtod(begin, &end);
                const std::string t = lower(word);
                const bool special =
                    t.find("nan") != std::string::npos || t.find("inf") != std::string::npos;
                if (!special && (end == begin || *end != '\0'))
                    throw FileFormatError(at(lineNo) + " has a vertex coordinate '" +
                                          word.substr(0, 24) + "' that is not a number");
                if (!special && (errno == ERANGE && std::abs(value) > 1))
                    throw FileFormatError(at(lineNo) + " has a vertex coordinate '" +
                                          word.substr(0, 24) + "' beyond the range of a double");
                ++coordinates;
            }
            if (coordinates < 3)
                throw FileFormatError(path + ": line " + std::to_string(lineNo) +
                                      " is a vertex with " + std::to_string(coordinates) +
                                      " coordinates (x y z needed)");
            ++vertices;
        }
        if (line.size() > 4096) continue;
        std::istringstream ls(line);
        std::string tok;
        while (ls >> tok) {
            std::string t = lower(tok);
            if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.erase(0, 1);
            if (t == "nan" || t.rfind("nan(", 0) == 0 || t == "inf" || t == "infinity" ||
                t == "1.#inf" || t == "1.#qnan" || t == "-nan")
                throw FileFormatError(
                    path + ": line " + std::to_string(lineNo) + " has " +
                    (t.find("nan") != std::string::npos ? "a NaN" : "an infinite") + " coordinate");
        }
    }
    if (largest > vertices)
        throw FileFormatError(at(largestLine) + " refers to vertex " + std::to_string(largest) +
                              ", but the file has " + std::to_string(vertices) + " vertices");
    if (ext == ".stl" && facetVertices >= 0)
        throw FileFormatError(path + ": the last facet has no endloop (a truncated file?)");
}

// Garments from other tools often arrive as separate panels whose seam vertices coincide, or with
// vertices duplicated along texture seams; simulated as they are, the panels would fall apart.
// Vertices closer than a tolerance are welded: 1e-5 of the bounding-box diagonal (20 µm on a 2 m
// garment, above the round-off of six written decimals or of single precision), and never more
// than 5% of the shorter of the two vertices' shortest edges, so a fine mesh's real short edges
// and cloth layers lying close together stay apart (edges under 1e-9 of the diagonal do not
// count: they join duplicates within one face, left to the degenerate-face check). Returns, per
// point, the point it is welded to (the nearest earlier point that stays; itself if none), and
// how many points were welded away.
size_t weldCoincidentPoints(const PolygonSoup& soup, std::vector<int64_t>& representative) {
    const size_t n = soup.points.size();
    representative.resize(n);
    for (size_t i = 0; i < n; ++i) representative[i] = int64_t(i);
    Vec3 lo = soup.points[0], hi = soup.points[0];
    for (const auto& p : soup.points) {
        lo.minimize(p);
        hi.maximize(p);
    }
    const double tolerance = 1e-5 * (hi - lo).norm();
    if (!(tolerance > 0)) return 0;

    std::vector<double> shortest(n, std::numeric_limits<double>::infinity());
    for (const auto& f : soup.faces)
        for (size_t k = 0; k < f.size(); ++k) {
            const int64_t a = f[k], b = f[(k + 1) % f.size()];
            const double length = (soup.points[size_t(a)] - soup.points[size_t(b)]).norm();
            if (length < 1e-4 * tolerance) continue;
            shortest[size_t(a)] = std::min(shortest[size_t(a)], length);
            shortest[size_t(b)] = std::min(shortest[size_t(b)], length);
        }

    // Each point is welded to the nearest earlier point within reach that was not itself welded,
    // found through a hashed grid of cells 2 × tolerance wide: a partner then lies in the point's
    // own cell or in the neighbour on its nearer side along each axis, 8 cells in all. Buckets
    // are chains through flat arrays; only unwelded points enter them, so a pile of coincident
    // points stays one entry, and a walk stops after kMaxChain entries, which bounds the work
    // on a hostile file that crowds many distinct points into one cell.
    constexpr int kMaxChain = 64;
    const double cell = 2 * tolerance;
    size_t buckets = 1;
    while (buckets < 2 * n) buckets *= 2;
    std::vector<int64_t> head(buckets, -1), next(n, -1);
    auto bucketOf = [&](int64_t x, int64_t y, int64_t z) {
        const uint64_t h =
            uint64_t(x) * 73856093u ^ uint64_t(y) * 19349663u ^ uint64_t(z) * 83492791u;
        return size_t(h & (buckets - 1));
    };
    size_t welded = 0;
    for (size_t i = 0; i < n; ++i) {
        const Vec3& p = soup.points[i];
        int64_t c[3], side[3];
        for (int k = 0; k < 3; ++k) {
            const double u = (p[k] - lo[k]) / cell;  // box-relative, so below 5e4 + 1
            c[k] = int64_t(std::floor(u));
            side[k] = u - double(c[k]) < 0.5 ? -1 : 1;
        }
        int64_t best = -1;
        double bestDistance = 0;
        for (int corner = 0; corner < 8; ++corner) {
            const size_t b =
                bucketOf(c[0] + ((corner & 1) ? side[0] : 0), c[1] + ((corner & 2) ? side[1] : 0),
                         c[2] + ((corner & 4) ? side[2] : 0));
            int walked = 0;
            for (int64_t j = head[b]; j >= 0 && walked < kMaxChain; j = next[size_t(j)], ++walked) {
                const double d = (soup.points[size_t(j)] - p).norm();
                const double limit =
                    std::min(tolerance, 0.05 * std::min(shortest[i], shortest[size_t(j)]));
                if (d > limit ||
                    (best >= 0 && (d > bestDistance || (d == bestDistance && j > best))))
                    continue;
                best = j;
                bestDistance = d;
            }
        }
        if (best >= 0) {
            representative[i] = best;
            ++welded;
            continue;
        }
        const size_t b = bucketOf(c[0], c[1], c[2]);
        next[i] = head[b];
        head[b] = int64_t(i);
    }
    return welded;
}

}  // namespace

const std::vector<std::string>& supportedMeshExtensions() {
    static const std::vector<std::string> exts{".obj", ".ply", ".off", ".stl", ".om"};
    return exts;
}

PolygonSoup readPolygonSoup(const std::string& path) {
    quietOpenMesh();
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw FileFormatError(path + ": no such file");
    const auto size = fs::file_size(path, ec);
    if (ec) throw FileFormatError(path + ": cannot read (" + ec.message() + ")");
    if (size == 0) throw FileFormatError(path + ": the file is empty");
    const std::string ext = lowerExtension(path);
    const auto& exts = supportedMeshExtensions();
    if (std::find(exts.begin(), exts.end(), ext) == exts.end())
        throw FileFormatError(path + ": unknown mesh format '" + ext +
                              "' (Drapery reads .obj, .ply, .off, .stl and .om)");

    if (ext == ".om") {
        // Our own reader: OpenMesh's trusts the file's halfedge indices (see om_reader.h).
        if (size > (uint64_t(1) << 31)) throw FileFormatError(path + ": larger than 2 GB");
        std::ifstream file(path, std::ios::binary);
        std::string bytes(size_t(size), '\0');
        if (!file.read(bytes.data(), std::streamsize(bytes.size())))
            throw FileFormatError(path + ": cannot read");
        return readOmSoup(bytes, path);
    }
    checkDeclaredCounts(path, ext, size);
    checkTextNumbers(path, ext, size);
    PolygonSoup soup;
    OpenMesh::IO::Options opt;
    // OpenMesh prints reader complaints on std::cerr; the findings that matter are re-derived
    // from the soup below, so keep the terminal quiet while reading.
    std::ostringstream sink;
    auto* old = std::cerr.rdbuf(sink.rdbuf());
    bool ok = false;
    try {
        SoupImporter importer(soup, size_t(size) / 4 + 64);
        if (ext != ".stl" && hasByteOrderMark(readHead(path, 3))) {
            // OpenMesh takes the mark for part of the first word and drops that line (a vertex,
            // and every index after it points one vertex on): read the text after it.
            std::ifstream file(path, std::ios::binary);
            file.seekg(3);
            std::stringstream text;
            text << file.rdbuf();
            ok = OpenMesh::IO::IOManager().read(text, ext, importer, opt);
        } else {
            ok = OpenMesh::IO::IOManager().read(path, importer, opt);
        }
    } catch (const SoupOverflow&) {
        std::cerr.rdbuf(old);
        throw FileFormatError(path +
                              ": the file declares more elements than it can contain "
                              "(corrupt or truncated header)");
    } catch (const std::exception& e) {
        std::cerr.rdbuf(old);
        throw FileFormatError(path + ": unreadable " + ext + " file (" + e.what() + ")");
    }
    std::cerr.rdbuf(old);
    if (!ok) {
        std::string detail = sink.str();
        if (auto nl = detail.find('\n'); nl != std::string::npos) detail.resize(nl);
        throw FileFormatError(path + ": not a readable " + ext + " file" +
                              (detail.empty() ? "" : " (" + detail + ")"));
    }
    return soup;
}

namespace {
constexpr size_t kMaxPolygonCorners = 4096;
}  // namespace

ClothMesh buildClothMesh(const PolygonSoup& soup, ImportReport& report) {
    if (soup.points.empty()) throw FileFormatError("the mesh has no vertices");
    if (soup.faces.empty()) throw FileFormatError("the mesh has no faces (a point cloud?)");
    const int64_t nv = int64_t(soup.points.size());
    for (int64_t i = 0; i < nv; ++i) {
        const auto& p = soup.points[size_t(i)];
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(p[c]))
                throw FileFormatError("vertex " + std::to_string(i + 1) + " has a " +
                                      (std::isnan(p[c]) ? "NaN" : "infinite") + " coordinate");
            if (std::abs(p[c]) > kMaxCoordinate)
                throw FileFormatError("vertex " + std::to_string(i + 1) +
                                      " has an absurd coordinate (" + std::to_string(p[c]) + ")");
        }
    }

    // Triangulate and validate indices.
    std::vector<std::array<int64_t, 3>> tris;
    tris.reserve(soup.faces.size());
    size_t polygons = 0;
    for (size_t fi = 0; fi < soup.faces.size(); ++fi) {
        const auto& f = soup.faces[fi];
        if (f.size() < 3)
            throw FileFormatError("face " + std::to_string(fi + 1) + " has " +
                                  std::to_string(f.size()) + " corners (at least 3 needed)");
        // A polygon becomes a fan of triangles around its first corner, whose valence then grows
        // with it, and building the mesh around a vertex costs its valence: a million corners
        // took 149 s. No cloth has such a face.
        if (f.size() > kMaxPolygonCorners)
            throw FileFormatError("face " + std::to_string(fi + 1) + " is a polygon of " +
                                  std::to_string(f.size()) + " corners; Drapery reads polygons " +
                                  "of up to " + std::to_string(kMaxPolygonCorners) +
                                  " (triangulate it in the modelling tool)");
        for (auto idx : f) {
            if (idx < 0 || idx >= nv)
                throw FileFormatError("face " + std::to_string(fi + 1) + " refers to vertex " +
                                      std::to_string(idx + 1) + " of " + std::to_string(nv));
        }
        if (f.size() > 3) ++polygons;
    }
    std::vector<int64_t> weld;
    if (const size_t welded = weldCoincidentPoints(soup, weld))
        report.repairs.push_back("welded " +
                                 plural(welded, "coincident vertex", "coincident vertices") +
                                 " (pieces meeting at a seam are joined)");
    for (const auto& f : soup.faces)
        for (size_t k = 1; k + 1 < f.size(); ++k)
            tris.push_back({weld[size_t(f[0])], weld[size_t(f[k])], weld[size_t(f[k + 1])]});
    if (polygons)
        report.repairs.push_back("triangulated " + plural(polygons, "polygon", "polygons"));

    // Drop degenerate (repeated corner or zero area) and duplicate faces.
    size_t degenerate = 0, duplicate = 0;
    std::set<std::array<int64_t, 3>> seen;
    std::vector<std::array<int64_t, 3>> kept;
    kept.reserve(tris.size());
    for (const auto& t : tris) {
        const Vec3& a = soup.points[size_t(t[0])];
        const Vec3& b = soup.points[size_t(t[1])];
        const Vec3& c = soup.points[size_t(t[2])];
        const double area2 = ((b - a) % (c - a)).norm();
        const double scale = std::max({(b - a).sqrnorm(), (c - a).sqrnorm(), (c - b).sqrnorm()});
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || !(area2 > 1e-14 * scale)) {
            ++degenerate;
            continue;
        }
        auto key = t;
        std::sort(key.begin(), key.end());
        if (!seen.insert(key).second) {
            ++duplicate;
            continue;
        }
        kept.push_back(t);
    }
    if (degenerate)
        report.repairs.push_back("removed " +
                                 plural(degenerate, "degenerate face", "degenerate faces"));
    if (duplicate)
        report.repairs.push_back("removed " +
                                 plural(duplicate, "duplicate face", "duplicate faces"));
    if (kept.empty()) throw FileFormatError("every face of the mesh is degenerate");

    ClothMesh mesh;
    std::vector<VertexHandle> handle(static_cast<size_t>(nv));
    for (int64_t i = 0; i < nv; ++i)
        if (weld[size_t(i)] == i) handle[size_t(i)] = mesh.add_vertex(soup.points[size_t(i)]);

    size_t flipped = 0, split = 0;
    std::ostringstream sink;
    auto* old = std::cerr.rdbuf(sink.rdbuf());  // add_face complains on stderr; we report instead
    for (const auto& t : kept) {
        VertexHandle a = handle[size_t(t[0])], b = handle[size_t(t[1])], c = handle[size_t(t[2])];
        if (canAddTriangle(mesh, a, b, c) && mesh.add_face(a, b, c).is_valid()) continue;
        if (canAddTriangle(mesh, a, c, b) && mesh.add_face(a, c, b).is_valid()) {
            ++flipped;
            continue;
        }
        // Split the corners that cannot be shared: try one copied corner, then two, then three.
        bool added = false;
        const std::array<VertexHandle, 3> corners{a, b, c};
        for (int mask = 1; mask < 8 && !added; ++mask) {
            std::array<VertexHandle, 3> use = corners;
            for (int k = 0; k < 3; ++k)
                if (mask & (1 << k)) {
                    // A copy: add_vertex may grow the point array under a reference (found by
                    // fuzzing).
                    const Vec3 p = mesh.point(corners[k]);
                    use[k] = mesh.add_vertex(p);
                }
            if (canAddTriangle(mesh, use[0], use[1], use[2]) &&
                mesh.add_face(use[0], use[1], use[2]).is_valid()) {
                added = true;
                split += size_t(__builtin_popcount(unsigned(mask)));
            } else {
                for (int k = 2; k >= 0; --k)
                    if (mask & (1 << k)) mesh.delete_vertex(use[k], false);
            }
        }
        if (!added) {
            std::cerr.rdbuf(old);
            throw TopologyError("a face could not be added even with split vertices");
        }
    }
    // Faces that meet at a vertex but share no edge make a non-manifold "bowtie" vertex: give
    // every fan after the first its own copy of the vertex.
    for (int pass = 0; pass < 3; ++pass) {
        size_t splitHere = 0;
        const size_t count = mesh.n_vertices();
        for (size_t i = 0; i < count; ++i) {
            const VertexHandle v{static_cast<int>(i)};
            if (mesh.status(v).deleted() || mesh.is_manifold(v)) continue;
            std::vector<std::vector<FaceHandle>> fans(1);
            for (auto h : mesh.voh_range(v)) {
                const auto f = mesh.face_handle(h);
                if (!f.is_valid()) {
                    if (!fans.back().empty()) fans.emplace_back();
                } else {
                    fans.back().push_back(f);
                }
            }
            if (fans.back().empty()) fans.pop_back();
            for (size_t k = 1; k < fans.size(); ++k) {
                std::vector<std::array<VertexHandle, 3>> tris;
                for (auto f : fans[k]) {
                    std::array<VertexHandle, 3> t;
                    int c = 0;
                    for (auto fv : mesh.fv_range(f)) t[size_t(c++)] = fv;
                    tris.push_back(t);
                    mesh.delete_face(f, false);
                }
                const Vec3 p = mesh.point(v);  // a copy: add_vertex may grow the point array
                const VertexHandle copy = mesh.add_vertex(p);
                for (auto& t : tris) {
                    for (auto& c : t)
                        if (c == v) c = copy;
                    if (canAddTriangle(mesh, t[0], t[1], t[2])) mesh.add_face(t[0], t[1], t[2]);
                }
                ++splitHere;
            }
        }
        split += splitHere;
        if (!splitHere) break;
    }
    std::cerr.rdbuf(old);
    if (flipped)
        report.repairs.push_back("re-oriented " + plural(flipped, "inconsistently oriented face",
                                                         "inconsistently oriented faces"));
    if (split)
        report.repairs.push_back("split non-manifold geometry by duplicating " +
                                 plural(split, "vertex", "vertices"));

    size_t isolated = 0;
    for (auto v : mesh.vertices()) {
        if (mesh.is_isolated(v)) {
            mesh.delete_vertex(v, false);
            ++isolated;
        }
    }
    if (isolated)
        report.repairs.push_back("removed " +
                                 plural(isolated, "unreferenced vertex", "unreferenced vertices"));
    mesh.garbage_collection();
    mesh.setRestFromCurrent();
    for (auto v : mesh.vertices()) mesh.setFold(v, kNoFold);
    mesh.update_normals();
    return mesh;
}

ClothMesh importMesh(const std::string& path, ImportReport& report) {
    try {
        return buildClothMesh(readPolygonSoup(path), report);
    } catch (const FileFormatError& e) {
        const std::string what = e.what();
        if (what.rfind(path, 0) == 0) throw;
        throw FileFormatError(path + ": " + what);
    }
}

void exportMesh(const ClothMesh& mesh, const std::string& path, const MeshExportOptions& options) {
    quietOpenMesh();
    const std::string ext = lowerExtension(path);
    const auto& exts = supportedMeshExtensions();
    if (std::find(exts.begin(), exts.end(), ext) == exts.end())
        throw InvalidInputError("cannot export to '" + ext +
                                "': choose .obj, .ply, .off, .stl or .om");
    if (mesh.n_faces() == 0) throw InvalidInputError("the mesh is empty; nothing to export");
    OpenMesh::IO::Options opt;
    if (options.binary && (ext == ".ply" || ext == ".stl" || ext == ".om"))
        opt += OpenMesh::IO::Options::Binary;
    if (ext == ".om") opt += OpenMesh::IO::Options::Binary;
    std::ostringstream out(std::ios::out | std::ios::binary);
    std::string writeExt = ext;
    if (ext == ".stl") writeExt = options.binary ? ".stlb" : ".stla";
    // Plain mesh: only the geometry leaves Drapery, never its private properties.
    PolyMeshD plain;
    for (auto v : mesh.vertices()) plain.add_vertex(mesh.point(v));
    for (auto f : mesh.faces()) {
        std::vector<PolyMeshD::VertexHandle> vs;
        for (auto v : mesh.fv_range(f)) vs.emplace_back(v.idx());
        plain.add_face(vs);
    }
    if (!OpenMesh::IO::write_mesh(plain, out, writeExt, opt, 17))
        throw FileWriteError("OpenMesh could not write " + path + " as " + ext);
    atomicWriteFile(path, out.str());
}

}  // namespace drapery
