#include "io/mesh_readers.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <unordered_map>

#include "errors.h"
#include "io/byte_cursor.h"

namespace drapery {

namespace {

// ---- Text ---------------------------------------------------------------------------------

bool isBlank(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// The next blank-separated word of `rest`, which moves past it; empty at the end.
std::string_view nextWord(std::string_view& rest) {
    size_t i = 0;
    while (i < rest.size() && isBlank(rest[i])) ++i;
    size_t j = i;
    while (j < rest.size() && !isBlank(rest[j])) ++j;
    const std::string_view word = rest.substr(i, j - i);
    rest.remove_prefix(j);
    return word;
}

std::string counted(uint64_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string quoted(std::string_view word) {
    return "'" + std::string(word.substr(0, 24)) + (word.size() > 24 ? "…'" : "'");
}

std::string lowerAscii(std::string_view s) {
    std::string out(s);
    for (char& c : out)
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    return out;
}

// Reports a reader's progress every 65536 steps (a step is a line or an element); throws
// OperationCancelled when the progress callback says stop.
class Ticker {
public:
    explicit Ticker(const ImportProgress& progress) : m_progress(progress) {}
    void step(double fraction) {
        if (!m_progress || (++m_steps & 0xFFFF) != 0) return;
        if (!m_progress(std::clamp(fraction, 0.0, 1.0))) throw OperationCancelled();
    }

private:
    const ImportProgress& m_progress;
    uint64_t m_steps = 0;
};

// Lines of a text, numbered from 1, without their line end (LF or CR LF).
class Lines {
public:
    explicit Lines(std::string_view text, size_t start = 0, Ticker* ticker = nullptr)
        : m_text(text), m_pos(start), m_ticker(ticker) {}
    bool next(std::string_view& line) {
        if (m_pos >= m_text.size()) return false;
        if (m_ticker) m_ticker->step(double(m_pos) / double(m_text.size()));
        const void* nl = std::memchr(m_text.data() + m_pos, '\n', m_text.size() - m_pos);
        const size_t end =
            nl ? size_t(static_cast<const char*>(nl) - m_text.data()) : m_text.size();
        line = m_text.substr(m_pos, end - m_pos);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        m_pos = end + 1;
        ++m_number;
        return true;
    }
    size_t number() const { return m_number; }
    size_t offset() const { return std::min(m_pos, m_text.size()); }

private:
    std::string_view m_text;
    size_t m_pos = 0, m_number = 0;
    Ticker* m_ticker = nullptr;
};

[[noreturn]] void failAt(const std::string& path, size_t line, const std::string& why) {
    throw FileFormatError(path + ": line " + std::to_string(line) + " " + why);
}

// Text as the readers see it: after a UTF-8 byte-order mark, or converted from UTF-16 with one
// (`storage` then holds it). Refuses bytes no text file holds, which also catches UTF-16 without
// a mark and binary files given a text extension. `checkUpTo` bounds the scan (a binary PLY's
// body follows its text header).
std::string_view textOf(std::string_view bytes, std::string& storage, const std::string& path,
                        size_t checkUpTo = std::string_view::npos) {
    const auto u = [&](size_t i) { return static_cast<unsigned char>(bytes[i]); };
    if (bytes.size() >= 2 && ((u(0) == 0xFF && u(1) == 0xFE) || (u(0) == 0xFE && u(1) == 0xFF))) {
        const bool little = u(0) == 0xFF;
        if (bytes.size() % 2)
            throw FileFormatError(path + ": UTF-16 text of an odd number of bytes (truncated)");
        storage.clear();
        storage.reserve(bytes.size() / 2);
        size_t line = 1;
        for (size_t i = 2; i < bytes.size(); i += 2) {
            const unsigned unit = little ? u(i) | u(i + 1) << 8 : u(i) << 8 | u(i + 1);
            if (unit >= 0x80)
                failAt(path, line,
                       "holds a character that is not ASCII in UTF-16 text (save the file as "
                       "UTF-8 or ASCII)");
            if (unit == '\n') ++line;
            storage.push_back(char(unit));
        }
        bytes = storage;
    } else if (bytes.size() >= 3 && u(0) == 0xEF && u(1) == 0xBB && u(2) == 0xBF) {
        bytes.remove_prefix(3);
    }
    const size_t end = std::min(checkUpTo, bytes.size());
    for (size_t i = 0; i < end; ++i) {
        const unsigned char c = static_cast<unsigned char>(bytes[i]);
        if (c >= 0x20 || c == '\n' || c == '\r' || c == '\t' || c == '\v' || c == '\f') continue;
        const size_t line = size_t(std::count(bytes.begin(), bytes.begin() + long(i), '\n')) + 1;
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", c);
        failAt(path, line,
               std::string("holds the byte ") + hex +
                   (c == 0 ? ", which no text file holds (UTF-16 without a byte-order mark, or a "
                             "binary file?)"
                           : ", a control character no text mesh file holds (a binary file?)"));
    }
    return bytes;
}

enum class Number { ok, notNumber, nan, infinite, outOfRange };

// A real number spelled as the whole of `word`: decimal or exponent form, with an optional sign.
Number parseReal(std::string_view word, double& value) {
    const char* begin = word.data();
    const char* end = begin + word.size();
    if (begin != end && *begin == '+') ++begin;  // from_chars takes no plus sign
    if (begin == end || *begin == '+') return Number::notNumber;
    const auto r = std::from_chars(begin, end, value);
    if (r.ec == std::errc::result_out_of_range) {
        // An underflow reads as zero (or the nearest subnormal); only an overflow is refused.
        const double v = std::strtod(std::string(word).c_str(), nullptr);
        if (std::abs(v) <= 1) {
            value = v;
            return Number::ok;
        }
        return Number::outOfRange;
    }
    if (r.ec != std::errc() || r.ptr != end) {
        const std::string w = lowerAscii(word);  // spellings of other C libraries
        if (w.find("#inf") != std::string::npos) return Number::infinite;
        if (w.find("#qnan") != std::string::npos || w.find("#ind") != std::string::npos ||
            w.find("#snan") != std::string::npos)
            return Number::nan;
        return Number::notNumber;
    }
    if (std::isnan(value)) return Number::nan;
    if (std::isinf(value)) return Number::infinite;
    return Number::ok;
}

// What is wrong with a coordinate word, for a message ("" when it is fine).
std::string realProblem(Number n, std::string_view word) {
    switch (n) {
        case Number::ok:
            return {};
        case Number::nan:
            return "has a NaN coordinate (" + quoted(word) + ")";
        case Number::infinite:
            return "has an infinite coordinate (" + quoted(word) + ")";
        case Number::outOfRange:
            return "has a coordinate " + quoted(word) + " beyond the range of a double";
        case Number::notNumber:
            break;
    }
    return "has " + quoted(word) + " where a number belongs";
}

double realOrFail(std::string_view word, const std::string& path, size_t line) {
    double v = 0;
    const Number n = parseReal(word, v);
    if (n != Number::ok) failAt(path, line, realProblem(n, word));
    return v;
}

// An integer spelled as the whole of `word`, with an optional sign. False if it is not one or
// lies beyond ±9.2e18.
bool parseInteger(std::string_view word, int64_t& value) {
    const char* begin = word.data();
    const char* end = begin + word.size();
    if (begin != end && *begin == '+') ++begin;
    if (begin == end || *begin == '+') return false;
    const auto r = std::from_chars(begin, end, value);
    return r.ec == std::errc() && r.ptr == end;
}

// ---- OBJ ----------------------------------------------------------------------------------

// The vertex index of an OBJ face corner (v, v/vt, v//vn or v/vt/vn), as written; false if the
// corner has another form.
bool objCornerIndex(std::string_view corner, std::string_view& index) {
    size_t i = 0;
    const auto integer = [&](bool required) {
        const size_t start = i;
        if (i < corner.size() && (corner[i] == '-' || corner[i] == '+')) ++i;
        const size_t digits = i;
        while (i < corner.size() && corner[i] >= '0' && corner[i] <= '9') ++i;
        if (i == digits) {
            i = start;
            return !required && (i == corner.size() || corner[i] == '/');
        }
        return true;
    };
    if (!integer(true)) return false;
    index = corner.substr(0, i);
    for (int part = 0; part < 2 && i < corner.size(); ++part) {
        if (corner[i] != '/') return false;
        ++i;
        if (!integer(false)) return false;
    }
    return i == corner.size();
}

}  // namespace

PolygonSoup readObjSoup(std::string_view bytes, const std::string& path,
                        const ImportProgress& progress) {
    std::string storage;
    const std::string_view text = textOf(bytes, storage, path);
    PolygonSoup soup;
    soup.points.reserve(text.size() / 64);
    soup.reserveFaces(text.size() / 64);
    Ticker ticker(progress);
    Lines lines(text, 0, &ticker);
    std::string_view line;
    std::string joined;  // a line continued with a backslash
    int64_t largest = 0;
    size_t largestLine = 0;
    std::vector<int64_t> corners;
    while (lines.next(line)) {
        const size_t lineNo = lines.number();
        if (!line.empty() && line.back() == '\\') {
            joined.assign(line.substr(0, line.size() - 1));
            std::string_view more;
            while (lines.next(more)) {
                const bool again = !more.empty() && more.back() == '\\';
                joined.append(" ").append(more.substr(0, more.size() - (again ? 1 : 0)));
                if (!again) break;
            }
            line = joined;
        }
        if (const size_t hash = line.find('#'); hash != std::string_view::npos)
            line = line.substr(0, hash);
        std::string_view rest = line;
        const std::string_view key = nextWord(rest);
        if (key == "v") {
            Vec3 p;
            std::string_view word;
            for (int c = 0; c < 3; ++c) {
                word = nextWord(rest);
                if (word.empty())
                    failAt(path, lineNo,
                           "is a vertex with " + std::to_string(c) + " coordinate" +
                               (c == 1 ? "" : "s") + " (x y z needed)");
                double v = 0;
                const Number n = parseReal(word, v);
                if (n == Number::notNumber || n == Number::outOfRange)
                    failAt(path, lineNo,
                           "has a vertex coordinate " + quoted(word) +
                               (n == Number::notNumber ? " that is not a number"
                                                       : " beyond the range of a double"));
                if (n != Number::ok) failAt(path, lineNo, realProblem(n, word));
                p[c] = v;
            }
            // A weight or a colour (some tools write "v x y z r g b"): numbers, not read.
            for (int extra = 0; !(word = nextWord(rest)).empty(); ++extra) {
                double v = 0;
                if (extra == 4 || parseReal(word, v) == Number::notNumber)
                    failAt(path, lineNo,
                           "has " + quoted(word) +
                               " after a vertex's coordinates (at most a "
                               "weight or a colour may follow)");
            }
            soup.points.push_back(p);
        } else if (key == "f") {
            corners.clear();
            const int64_t before = int64_t(soup.points.size());
            for (std::string_view corner; !(corner = nextWord(rest)).empty();) {
                std::string_view digits;
                if (!objCornerIndex(corner, digits))
                    failAt(path, lineNo,
                           "has a face corner " + quoted(corner) +
                               " that is not v, v/vt, v//vn or v/vt/vn");
                int64_t index = 0;
                if (!parseInteger(digits, index) || index > INT32_MAX || index < -INT32_MAX)
                    failAt(path, lineNo,
                           "has a face corner " + quoted(corner) +
                               " whose vertex index is beyond any mesh's (2^31 - 1 at most)");
                if (index == 0)
                    failAt(path, lineNo,
                           "has a face corner " + quoted(corner) +
                               " whose vertex index is 0 (OBJ counts from 1)");
                if (index < 0) {
                    if (-index > before)
                        failAt(path, lineNo,
                               "has a face corner " + quoted(corner) +
                                   " whose vertex index is beyond the " + std::to_string(before) +
                                   " vertices before it");
                    corners.push_back(before + index);
                } else {
                    if (index > largest) {
                        largest = index;
                        largestLine = lineNo;
                    }
                    corners.push_back(index - 1);
                }
            }
            if (corners.size() < 3)
                failAt(path, lineNo,
                       "is a face with " + std::to_string(corners.size()) +
                           (corners.size() == 1 ? " corner" : " corners") +
                           " (at least 3; a truncated file?)");
            soup.addFace(corners);
        }
        // Every other statement (vt, vn, g, o, s, usemtl, mtllib, l, p, curves) holds nothing
        // Drapery reads.
    }
    if (largest > int64_t(soup.points.size()))
        failAt(path, largestLine,
               "refers to vertex " + std::to_string(largest) + ", but the file has " +
                   std::to_string(soup.points.size()) + " vertices");
    return soup;
}

// ---- OFF ----------------------------------------------------------------------------------

namespace {

// The OFF header's keyword: [ST][C][N][4][n]OFF.
struct OffKind {
    bool valid = false, texture = false, colour = false, normal = false, homogeneous = false,
         dimensioned = false;
};

OffKind offKind(std::string_view w) {
    OffKind k;
    size_t i = 0;
    const auto take = [&](std::string_view s) {
        if (w.substr(i, s.size()) != s) return false;
        i += s.size();
        return true;
    };
    k.texture = take("ST");
    k.colour = take("C");
    k.normal = take("N");
    k.homogeneous = take("4");
    k.dimensioned = take("n");
    k.valid = take("OFF") && i == w.size();
    return k;
}

// A count written in an OFF header or face: a plain non-negative integer.
bool offCount(std::string_view word, uint64_t& value) {
    if (word.empty() || word.size() > 18 || word.find_first_not_of("0123456789") != word.npos)
        return false;
    std::from_chars(word.data(), word.data() + word.size(), value);
    return true;
}

PolygonSoup readBinaryOff(std::string_view bytes, size_t start, const OffKind& kind,
                          uint64_t dimension, const std::string& path, Ticker& ticker) {
    // Geomview's binary OFF: big-endian 32-bit counts, floats and indices after the header line.
    ByteCursor in(bytes, path, start, /*bigEndian=*/true);
    const uint64_t nv = in.unsignedInt(4, "the counts"), nf = in.unsignedInt(4, "the counts");
    in.unsignedInt(4, "the counts");  // edges: not used
    const uint64_t perVertex = dimension + (kind.homogeneous ? 1 : 0) + (kind.normal ? 3 : 0) +
                               (kind.colour ? 4 : 0) + (kind.texture ? 2 : 0);
    if (nv * perVertex * 4 + nf * 8 > in.left())
        in.fail("the header declares " + counted(nv, "vertex", "vertices") + " and " +
                counted(nf, "face", "faces") +
                ", more than the file can hold (truncated or corrupt)");
    PolygonSoup soup;
    soup.points.resize(size_t(nv));
    for (uint64_t i = 0; i < nv; ++i) {
        double c[4] = {0, 0, 0, 1};
        for (uint64_t k = 0; k < perVertex; ++k) {
            const double v = in.real(4, "a vertex");
            if (k < 3 || (kind.homogeneous && k == dimension)) c[k < 3 ? k : 3] = v;
        }
        for (int k = 0; k < 4; ++k)
            if (!std::isfinite(c[k]))
                in.fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
        if (c[3] == 0) in.fail("vertex " + std::to_string(i) + " has a homogeneous weight of 0");
        soup.points[size_t(i)] = Vec3(c[0], c[1], c[2]) / c[3];
    }
    soup.reserveFaces(size_t(nf));
    for (uint64_t f = 0; f < nf; ++f) {
        ticker.step(double(f) / double(nf));
        const uint64_t k = in.unsignedInt(4, "a face");
        if (k < 3 || k * 4 > in.left())
            in.fail("face " + std::to_string(f) + " has a corner count of " + std::to_string(k) +
                    (k < 3 ? " (at least 3)" : ", more than the file holds"));
        std::vector<int64_t> face(static_cast<size_t>(k));
        for (auto& v : face) {
            v = in.signedInt(4, "a face");
            if (v < 0 || uint64_t(v) >= nv)
                in.fail("face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                        "; the file has " + std::to_string(nv) + " (counted from 0)");
        }
        const uint64_t colours = in.unsignedInt(4, "a face");
        in.skip(colours * 4, "a face's colour");
        soup.addFace(face);
    }
    return soup;
}

}  // namespace

PolygonSoup readOffSoup(std::string_view bytes, const std::string& path,
                        const ImportProgress& progress) {
    Ticker ticker(progress);
    std::string storage;
    // A binary OFF's body is not text: only its header line is checked as text.
    const bool binaryKeyword = [&] {
        std::string_view head = bytes.substr(0, 256);
        if (head.size() >= 3 && head.substr(0, 3) == "\xEF\xBB\xBF") head.remove_prefix(3);
        std::string_view firstLine = head.substr(0, head.find('\n'));
        nextWord(firstLine);
        return lowerAscii(nextWord(firstLine)) == "binary";
    }();
    const std::string_view text =
        textOf(bytes, storage, path, binaryKeyword ? bytes.find('\n') : std::string_view::npos);
    Lines lines(text, 0, &ticker);
    std::string_view line;
    // The words of the next line that holds any (comments removed); false at the end.
    const auto nextLine = [&](std::string_view& words) {
        while (lines.next(line)) {
            if (const size_t hash = line.find('#'); hash != std::string_view::npos)
                line = line.substr(0, hash);
            words = line;
            std::string_view probe = words;
            if (!nextWord(probe).empty()) return true;
        }
        return false;
    };
    std::string_view words;
    if (!nextLine(words)) throw FileFormatError(path + ": the file holds no OFF header");
    const std::string_view magic = nextWord(words);
    const OffKind kind = offKind(magic);
    if (!kind.valid)
        throw FileFormatError(path + ": does not start with an OFF header (found " + quoted(magic) +
                              ")");
    std::string_view word = nextWord(words);
    const bool binary = lowerAscii(word) == "binary";
    if (binary) word = nextWord(words);
    uint64_t dimension = 3;
    // The dimension (nOFF) and the counts follow on the keyword's line or on the next ones.
    const auto nextHeaderWord = [&]() -> std::string_view {
        if (word.empty() && !binary) {
            if (!nextLine(words)) return {};
            word = nextWord(words);
        }
        const std::string_view w = word;
        word = nextWord(words);
        return w;
    };
    if (kind.dimensioned) {
        const std::string_view d = binary ? std::string_view() : nextHeaderWord();
        if (binary) {
            ByteCursor in(text, path, lines.offset(), true);
            dimension = in.unsignedInt(4, "the dimension");
        } else if (!offCount(d, dimension)) {
            failAt(path, lines.number(), "has no dimension after nOFF (found " + quoted(d) + ")");
        }
        if (dimension < 2 || dimension > 16)
            throw FileFormatError(path + ": an nOFF dimension of " + std::to_string(dimension) +
                                  " (Drapery reads 2 to 16)");
    }
    if (binary)
        return readBinaryOff(text, lines.offset() + (kind.dimensioned ? 4 : 0), kind, dimension,
                             path, ticker);
    uint64_t nv = 0, nf = 0;
    const std::string_view w1 = nextHeaderWord(), w2 = nextHeaderWord();
    if (!offCount(w1, nv) || !offCount(w2, nf))
        failAt(path, lines.number(),
               "has no vertex and face counts in the OFF header (found " + quoted(w1) + " " +
                   quoted(w2) + ")");
    const size_t countsLine = lines.number();
    // The edge count may follow; it is not used.
    // Each vertex line holds at least "0 0 0\n", each face "3 0 0 0\n".
    if (nv > text.size() / 6 || nf > text.size() / 8 || nv * 6 + nf * 8 > text.size())
        failAt(path, countsLine,
               "declares " + counted(nv, "vertex", "vertices") + " and " +
                   counted(nf, "face", "faces") +
                   ", more than the file can hold (truncated or corrupt)");
    PolygonSoup soup;
    soup.points.reserve(size_t(nv));
    soup.reserveFaces(size_t(nf));
    const uint64_t coordinates = dimension + (kind.homogeneous ? 1 : 0);
    for (uint64_t i = 0; i < nv; ++i) {
        if (!nextLine(words))
            throw FileFormatError(path + ": the file ends after " + std::to_string(i) + " of its " +
                                  std::to_string(nv) + " vertices (truncated)");
        double c[4] = {0, 0, 0, 1};
        for (uint64_t k = 0; k < coordinates; ++k) {
            const std::string_view w = nextWord(words);
            if (w.empty())
                failAt(path, lines.number(),
                       "is a vertex with " + std::to_string(k) + " coordinate" +
                           (k == 1 ? "" : "s") + ", not " + std::to_string(coordinates));
            const double v = realOrFail(w, path, lines.number());
            if (k < 3) c[k] = v;
            if (kind.homogeneous && k == dimension) c[3] = v;
        }
        // Normals, colours and texture coordinates may follow: numbers, not read.
        for (std::string_view w; !(w = nextWord(words)).empty();)
            realOrFail(w, path, lines.number());
        if (c[3] == 0) failAt(path, lines.number(), "is a vertex with a homogeneous weight of 0");
        soup.points.emplace_back(c[0] / c[3], c[1] / c[3], c[2] / c[3]);
    }
    for (uint64_t f = 0; f < nf; ++f) {
        if (!nextLine(words))
            throw FileFormatError(path + ": the file ends after " + std::to_string(f) + " of its " +
                                  std::to_string(nf) + " faces (truncated)");
        const size_t lineNo = lines.number();
        const std::string_view k = nextWord(words);
        std::vector<int64_t> face;
        uint64_t count = 0;
        if (!offCount(k, count) || count > 1000000)
            failAt(path, lineNo, "is a face whose corner count " + quoted(k) + " is not a count");
        face.reserve(size_t(std::min<uint64_t>(count, 64)));
        for (uint64_t c = 0; c < count; ++c) {
            const std::string_view w = nextWord(words);
            int64_t index = 0;
            if (w.empty())
                failAt(path, lineNo,
                       "is a face whose corner count " + quoted(k) + " does not match its " +
                           std::to_string(c) + " indices");
            if (!parseInteger(w, index))
                failAt(path, lineNo, "has a face index " + quoted(w) + " that is not an integer");
            if (index < 0 || uint64_t(index) >= nv)
                failAt(path, lineNo,
                       "refers to vertex " + std::to_string(index) + ", but the file has " +
                           std::to_string(nv) + " vertices (counted from 0)");
            face.push_back(index);
        }
        if (count < 3)
            failAt(path, lineNo,
                   "is a face with " + std::to_string(count) + " corners (at least 3)");
        // A colour may follow: numbers, not read.
        for (std::string_view w; !(w = nextWord(words)).empty();) realOrFail(w, path, lineNo);
        soup.addFace(face);
    }
    return soup;
}

// ---- PLY ----------------------------------------------------------------------------------

namespace {

enum class PlyType { i8, u8, i16, u16, i32, u32, f32, f64, none };

PlyType plyType(std::string_view t) {
    if (t == "char" || t == "int8") return PlyType::i8;
    if (t == "uchar" || t == "uint8") return PlyType::u8;
    if (t == "short" || t == "int16") return PlyType::i16;
    if (t == "ushort" || t == "uint16") return PlyType::u16;
    if (t == "int" || t == "int32") return PlyType::i32;
    if (t == "uint" || t == "uint32") return PlyType::u32;
    if (t == "float" || t == "float32") return PlyType::f32;
    if (t == "double" || t == "float64") return PlyType::f64;
    return PlyType::none;
}

size_t plySize(PlyType t) {
    switch (t) {
        case PlyType::i8:
        case PlyType::u8:
            return 1;
        case PlyType::i16:
        case PlyType::u16:
            return 2;
        case PlyType::f64:
            return 8;
        default:
            return 4;
    }
}

bool plyIsReal(PlyType t) {
    return t == PlyType::f32 || t == PlyType::f64;
}

bool plyIsSigned(PlyType t) {
    return t == PlyType::i8 || t == PlyType::i16 || t == PlyType::i32;
}

// The range of an integer type, for values written in ASCII.
bool plyFits(PlyType t, int64_t v) {
    const unsigned bits = unsigned(plySize(t)) * 8;
    if (plyIsSigned(t)) return v >= -(int64_t(1) << (bits - 1)) && v < (int64_t(1) << (bits - 1));
    return v >= 0 && v < (int64_t(1) << bits);
}

struct PlyProperty {
    std::string name;
    PlyType type = PlyType::none;   // a scalar's, or a list item's
    PlyType count = PlyType::none;  // a list's count; none for a scalar
};

struct PlyElement {
    std::string name;
    uint64_t count = 0;
    size_t line = 0;  // of its header line
    std::vector<PlyProperty> properties;
};

// What a value is for: the vertex's coordinates and the face's corner list are kept.
enum class PlyRole { skip, x, y, z, corners };

}  // namespace

PolygonSoup readPlySoup(std::string_view bytes, const std::string& path,
                        const ImportProgress& progress) {
    Ticker ticker(progress);
    constexpr size_t kMaxHeader = 1 << 16;
    std::string storage;
    // The header is text; a binary body follows it, so only the header is checked as text.
    const size_t headerEnd = [&] {
        const size_t e = bytes.substr(0, kMaxHeader + 16).find("end_header");
        return e == std::string_view::npos ? std::min(bytes.size(), kMaxHeader + 16) : e;
    }();
    const std::string_view text = textOf(bytes, storage, path, headerEnd);
    Lines lines(text);
    std::string_view line;
    const auto bad = [&](const std::string& why) {
        failAt(path, lines.number(),
               "of the PLY header " + why + " (" + quoted(line.substr(0, 40)) + ")");
    };
    enum { kAscii, kLittle, kBig } format = kAscii;
    std::vector<PlyElement> elements;
    bool ended = false;
    while (lines.next(line)) {
        if (lines.offset() > kMaxHeader)
            throw FileFormatError(
                path + ": the PLY header runs past 64 KB without an end_header line (not a PLY)");
        std::string_view rest = line;
        const std::string_view word = nextWord(rest);
        std::vector<std::string_view> w;
        for (std::string_view t; !(t = nextWord(rest)).empty();) w.push_back(t);
        if (lines.number() == 1) {
            if (word != "ply" || !w.empty()) bad("is not 'ply'");
        } else if (lines.number() == 2) {
            if (word != "format" || w.size() != 2 || w[1] != "1.0" ||
                (w[0] != "ascii" && w[0] != "binary_little_endian" && w[0] != "binary_big_endian"))
                bad("is not 'format ascii|binary_little_endian|binary_big_endian 1.0'");
            format = w[0] == "ascii" ? kAscii : w[0] == "binary_big_endian" ? kBig : kLittle;
        } else if (word == "element") {
            uint64_t count = 0;
            if (w.size() != 2 || !offCount(w[1], count)) bad("is not 'element NAME COUNT'");
            elements.push_back({std::string(w[0]), count, lines.number(), {}});
        } else if (word == "property") {
            if (elements.empty()) bad("is a property before any element");
            PlyProperty p;
            if (!w.empty() && w[0] == "list") {
                if (w.size() != 4) bad("is not 'property list COUNT_TYPE ITEM_TYPE NAME'");
                p.count = plyType(w[1]);
                p.type = plyType(w[2]);
                if (p.count == PlyType::none || p.type == PlyType::none)
                    bad("has a list of an unknown type");
                if (plyIsReal(p.count)) bad("has a list whose count is not an integer type");
                p.name = std::string(w[3]);
            } else {
                if (w.size() != 2) bad("is not 'property TYPE NAME'");
                p.type = plyType(w[0]);
                if (p.type == PlyType::none) bad("has a property of an unknown type");
                p.name = std::string(w[1]);
            }
            elements.back().properties.push_back(p);
        } else if (word == "end_header") {
            if (!w.empty()) bad("is not 'end_header' alone");
            ended = true;
            break;
        } else if (word != "comment" && word != "obj_info" && !word.empty()) {
            bad("is not a PLY header line");
        }
    }
    if (!ended)
        throw FileFormatError(path +
                              ": the PLY header has no end_header line (truncated or not a PLY)");

    // Which values are kept, and a lower bound on the bytes each element needs.
    const PlyElement* vertexElement = nullptr;
    std::vector<std::vector<PlyRole>> roles(elements.size());
    uint64_t minBytes = 0;
    const size_t body = lines.offset();
    for (size_t e = 0; e < elements.size(); ++e) {
        const PlyElement& el = elements[e];
        uint64_t perItem = 0;
        for (const PlyProperty& p : el.properties) {
            PlyRole role = PlyRole::skip;
            if (el.name == "vertex" && p.count == PlyType::none)
                role = p.name == "x"   ? PlyRole::x
                       : p.name == "y" ? PlyRole::y
                       : p.name == "z" ? PlyRole::z
                                       : PlyRole::skip;
            if (el.name == "face" && p.count != PlyType::none &&
                (p.name == "vertex_indices" || p.name == "vertex_index")) {
                if (plyIsReal(p.type))
                    failAt(path, el.line,
                           "declares face corners of type float (indices are integers)");
                role = PlyRole::corners;
            }
            roles[e].push_back(role);
            perItem += format == kAscii ? 2 : plySize(p.count != PlyType::none ? p.count : p.type);
        }
        if (el.name == "vertex") {
            if (vertexElement) failAt(path, el.line, "declares a second vertex element");
            vertexElement = &el;
            int found = 0;
            for (PlyRole r : roles[e])
                found += r == PlyRole::x || r == PlyRole::y || r == PlyRole::z;
            if (found != 3 && el.count > 0)
                failAt(path, el.line,
                       "declares vertices without scalar x, y and z properties (each once)");
        }
        if (el.name == "face" &&
            std::count(roles[e].begin(), roles[e].end(), PlyRole::corners) != 1 && el.count > 0)
            failAt(path, el.line,
                   "declares faces without one vertex_indices list (the faces' corners)");
        // (An element without properties holds no bytes, and is skipped.)
        if (perItem && el.count > (text.size() - minBytes) / perItem)
            throw FileFormatError(path +
                                  ": the header declares more elements than the file can hold "
                                  "(truncated or corrupt)");
        minBytes += el.count * perItem;
        if (minBytes > text.size())
            throw FileFormatError(path +
                                  ": the header declares more elements than the file can hold "
                                  "(truncated or corrupt)");
    }

    PolygonSoup soup;
    const uint64_t nv = vertexElement ? vertexElement->count : 0;
    soup.points.resize(size_t(nv));
    std::vector<int64_t> corners;
    // Faces and their corners as read; indices are checked once the vertex count is known
    // (elements come in any order).
    const auto keepFace = [&](const PlyElement& el, uint64_t i) {
        if (corners.size() < 3)
            throw FileFormatError(path + ": " + el.name + " " + std::to_string(i) + " has " +
                                  std::to_string(corners.size()) + " corners (at least 3)");
        for (int64_t v : corners)
            if (v < 0 || uint64_t(v) >= nv)
                throw FileFormatError(path + ": face " + std::to_string(i) + " refers to vertex " +
                                      std::to_string(v) + ", but the file has " +
                                      std::to_string(nv) + " vertices (counted from 0)");
        soup.addFace(corners);
    };
    const auto keepVertex = [&](const PlyElement& el, uint64_t i, const double c[3]) {
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(c[k]))
                throw FileFormatError(path + ": " + el.name + " " + std::to_string(i) + " has " +
                                      (std::isnan(c[k]) ? "a NaN" : "an infinite") + " coordinate");
        soup.points[size_t(i)] = Vec3(c[0], c[1], c[2]);
    };

    if (format != kAscii) {
        ByteCursor in(text, path, body, format == kBig);
        const auto scalar = [&](PlyType t, const char* what) -> double {
            if (plyIsReal(t)) return in.real(plySize(t), what);
            return plyIsSigned(t) ? double(in.signedInt(plySize(t), what))
                                  : double(in.unsignedInt(plySize(t), what));
        };
        for (size_t e = 0; e < elements.size(); ++e) {
            const PlyElement& el = elements[e];
            const bool isFace = el.name == "face";
            if (el.properties.empty()) continue;
            if (isFace) soup.reserveFaces(size_t(el.count));
            for (uint64_t i = 0; i < el.count; ++i) {
                ticker.step(double(in.position()) / double(text.size()));
                double c[3] = {0, 0, 0};
                for (size_t k = 0; k < el.properties.size(); ++k) {
                    const PlyProperty& p = el.properties[k];
                    const PlyRole role = roles[e][k];
                    if (p.count == PlyType::none) {
                        const double v = scalar(p.type, el.name.c_str());
                        if (role == PlyRole::x || role == PlyRole::y || role == PlyRole::z)
                            c[int(role) - int(PlyRole::x)] = v;
                        continue;
                    }
                    const int64_t n =
                        plyIsSigned(p.count)
                            ? in.signedInt(plySize(p.count), el.name.c_str())
                            : int64_t(in.unsignedInt(plySize(p.count), el.name.c_str()));
                    if (n < 0 || uint64_t(n) * plySize(p.type) > in.left())
                        in.fail(el.name + " " + std::to_string(i) + " has a list count of " +
                                std::to_string(n) +
                                (n < 0 ? " (negative)" : ", more than the file holds"));
                    if (role != PlyRole::corners) {
                        in.skip(uint64_t(n) * plySize(p.type), el.name.c_str());
                        continue;
                    }
                    corners.resize(size_t(n));
                    for (auto& v : corners)
                        v = plyIsSigned(p.type)
                                ? in.signedInt(plySize(p.type), "a face")
                                : int64_t(in.unsignedInt(plySize(p.type), "a face"));
                }
                if (&el == vertexElement) keepVertex(el, i, c);
                if (isFace) keepFace(el, i);
            }
        }
        return soup;
    }

    // ASCII: values are words, one element per line by custom but not by rule.
    Lines bodyLines(text, body, &ticker);
    std::string_view words;
    size_t lineNo = lines.number();
    const auto next = [&](const PlyElement& el, uint64_t i) {
        for (;;) {
            const std::string_view w = nextWord(words);
            if (!w.empty()) return w;
            if (!bodyLines.next(words))
                throw FileFormatError(path + ": the file ends in " + el.name + " " +
                                      std::to_string(i) + " of " + std::to_string(el.count) +
                                      " (truncated)");
            lineNo = lines.number() + bodyLines.number();
        }
    };
    const auto integer = [&](const PlyElement& el, uint64_t i, PlyType t) {
        const std::string_view w = next(el, i);
        int64_t v = 0;
        if (!parseInteger(w, v))
            failAt(path, lineNo,
                   "has " + quoted(w) + " in " + el.name + " " + std::to_string(i) +
                       " where an integer belongs");
        if (!plyFits(t, v))
            failAt(path, lineNo,
                   "has " + quoted(w) + " in " + el.name + " " + std::to_string(i) +
                       ", beyond the range of its type");
        return v;
    };
    for (size_t e = 0; e < elements.size(); ++e) {
        const PlyElement& el = elements[e];
        const bool isFace = el.name == "face";
        if (el.properties.empty()) continue;
        if (isFace) soup.reserveFaces(size_t(el.count));
        for (uint64_t i = 0; i < el.count; ++i) {
            double c[3] = {0, 0, 0};
            for (size_t k = 0; k < el.properties.size(); ++k) {
                const PlyProperty& p = el.properties[k];
                const PlyRole role = roles[e][k];
                if (p.count == PlyType::none) {
                    double v = 0;
                    if (plyIsReal(p.type)) {
                        const std::string_view w = next(el, i);
                        const Number n = parseReal(w, v);
                        if (n == Number::notNumber || n == Number::outOfRange ||
                            ((n == Number::nan || n == Number::infinite) && role != PlyRole::skip))
                            failAt(path, lineNo,
                                   realProblem(n, w) + " in " + el.name + " " + std::to_string(i));
                    } else {
                        v = double(integer(el, i, p.type));
                    }
                    if (role == PlyRole::x || role == PlyRole::y || role == PlyRole::z)
                        c[int(role) - int(PlyRole::x)] = v;
                    continue;
                }
                const int64_t n = integer(el, i, p.count);
                if (n < 0)
                    failAt(path, lineNo,
                           "has a list count " + std::to_string(n) + " in " + el.name + " " +
                               std::to_string(i) + " (negative)");
                if (role == PlyRole::corners) corners.clear();
                for (int64_t j = 0; j < n; ++j) {
                    if (plyIsReal(p.type)) {
                        double v = 0;
                        const std::string_view w = next(el, i);
                        if (parseReal(w, v) == Number::notNumber)
                            failAt(path, lineNo, realProblem(Number::notNumber, w));
                    } else {
                        const int64_t v = integer(el, i, p.type);
                        if (role == PlyRole::corners) corners.push_back(v);
                    }
                }
            }
            if (&el == vertexElement) keepVertex(el, i, c);
            if (isFace) keepFace(el, i);
        }
    }
    return soup;
}

// ---- STL ----------------------------------------------------------------------------------

namespace {

// One vertex per distinct position: STL repeats a shared corner in every facet around it.
class StlVertices {
public:
    explicit StlVertices(PolygonSoup& soup) : m_soup(soup) {}
    int64_t index(const Vec3& p) {
        std::array<uint64_t, 3> key;
        for (int k = 0; k < 3; ++k) {
            const double v = p[k] == 0 ? 0.0 : p[k];  // -0 and 0 are one position
            std::memcpy(&key[size_t(k)], &v, 8);
        }
        const auto [it, added] = m_index.try_emplace(key, int64_t(m_soup.points.size()));
        if (added) m_soup.points.push_back(p);
        return it->second;
    }
    void reserve(size_t n) { m_index.reserve(n); }

private:
    struct Hash {
        size_t operator()(const std::array<uint64_t, 3>& k) const {
            uint64_t h = k[0] * 0x9E3779B97F4A7C15ull;
            h = (h ^ (h >> 29) ^ k[1]) * 0xBF58476D1CE4E5B9ull;
            h = (h ^ (h >> 31) ^ k[2]) * 0x94D049BB133111EBull;
            return size_t(h ^ (h >> 32));
        }
    };
    PolygonSoup& m_soup;
    std::unordered_map<std::array<uint64_t, 3>, int64_t, Hash> m_index;
};

PolygonSoup readBinaryStl(std::string_view bytes, const std::string& path, Ticker& ticker) {
    ByteCursor in(bytes, path, 80);
    const uint64_t n = in.unsignedInt(4, "the header");
    if (n == 0) throw FileFormatError(path + ": the STL has no triangles");
    PolygonSoup soup;
    StlVertices vertices(soup);
    vertices.reserve(size_t(n / 2 + 3));
    soup.points.reserve(size_t(n / 2 + 3));
    soup.reserveFaces(size_t(n));
    for (uint64_t t = 0; t < n; ++t) {
        ticker.step(double(t) / double(n));
        in.skip(12, "a triangle");  // the normal: recomputed
        std::array<int64_t, 3> face;
        for (int k = 0; k < 3; ++k) {
            Vec3 p;
            for (int c = 0; c < 3; ++c) p[c] = in.real(4, "a triangle");
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
                in.fail("triangle " + std::to_string(t + 1) + " has a " +
                        (std::isnan(p[0] + p[1] + p[2]) ? "NaN" : "infinite") + " coordinate");
            face[size_t(k)] = vertices.index(p);
        }
        in.skip(2, "a triangle");  // attribute bytes
        soup.addFace(face);
    }
    return soup;
}

}  // namespace

PolygonSoup readStlSoup(std::string_view bytes, const std::string& path,
                        const ImportProgress& progress) {
    Ticker ticker(progress);
    // Binary STL: 80 bytes of header, a triangle count, 50 bytes per triangle. Its header may
    // begin with "solid" too (several exporters write that), so the size decides, and a text
    // that sizes up as binary by chance is still text if a facet follows its first line.
    const auto declared = [&]() -> uint64_t {
        if (bytes.size() < 84) return 0;
        uint64_t n = 0;
        for (int k = 3; k >= 0; --k) n = n << 8 | static_cast<unsigned char>(bytes[size_t(80 + k)]);
        return n;
    };
    std::string_view head = bytes.substr(0, 5 + 3);
    if (head.substr(0, 3) == "\xEF\xBB\xBF") head.remove_prefix(3);
    const bool sizedAsBinary = bytes.size() >= 84 && 84 + 50 * declared() == bytes.size();
    const bool utf16 = bytes.size() >= 2 && (static_cast<unsigned char>(bytes[0]) == 0xFF ||
                                             static_cast<unsigned char>(bytes[0]) == 0xFE);
    const bool startsAsText = lowerAscii(head.substr(0, 5)) == "solid" || utf16;
    const bool looksLikeText =
        startsAsText && bytes.substr(0, 512).find("facet") != std::string_view::npos;
    if (sizedAsBinary && !(startsAsText && looksLikeText))
        return readBinaryStl(bytes, path, ticker);
    if (!startsAsText) {
        if (bytes.size() < 84)
            throw FileFormatError(path + ": too short for a binary STL (" +
                                  std::to_string(bytes.size()) + " bytes) and not an ASCII one");
        const uint64_t n = declared(), held = (bytes.size() - 84) / 50,
                       spare = (bytes.size() - 84) % 50;
        throw FileFormatError(path + ": the header declares " + std::to_string(n) +
                              " triangles, but the file holds " + std::to_string(held) +
                              (spare ? " and " + std::to_string(spare) + " bytes more" : "") +
                              " (truncated or corrupt)");
    }

    std::string storage;
    const std::string_view text = textOf(bytes, storage, path);
    PolygonSoup soup;
    StlVertices vertices(soup);
    Lines lines(text, 0, &ticker);
    std::string_view line;
    // The grammar: solid NAME { facet normal N N N  outer loop  vertex X Y Z (x3)  endloop
    // endfacet } endsolid NAME, repeated for several solids.
    enum { kOutside, kSolid, kFacet, kLoop, kEndFacet } state = kOutside;
    std::vector<int64_t> face;
    size_t solids = 0;
    while (lines.next(line)) {
        std::string_view rest = line;
        const std::string key = lowerAscii(nextWord(rest));
        if (key.empty()) continue;
        const auto expected = [&](const char* what) {
            failAt(path, lines.number(),
                   "has " + quoted(key) + " where " + what + " belongs (not an ASCII STL?)");
        };
        switch (state) {
            case kOutside:
                if (key != "solid") expected("'solid'");
                state = kSolid;
                ++solids;
                break;
            case kSolid:
                if (key == "endsolid") {
                    state = kOutside;
                } else if (key == "facet") {
                    state = kFacet;
                } else {
                    expected("'facet' or 'endsolid'");
                }
                break;
            case kFacet:
                if (key != "outer" || lowerAscii(nextWord(rest)) != "loop")
                    expected("'outer loop'");
                state = kLoop;
                face.clear();
                break;
            case kLoop:
                if (key == "vertex") {
                    Vec3 p;
                    for (int c = 0; c < 3; ++c) {
                        const std::string_view w = nextWord(rest);
                        if (w.empty())
                            failAt(path, lines.number(), "is a vertex without three coordinates");
                        p[c] = realOrFail(w, path, lines.number());
                    }
                    face.push_back(vertices.index(p));
                } else if (key == "endloop") {
                    if (face.size() != 3)
                        failAt(path, lines.number(),
                               "ends a facet of " + std::to_string(face.size()) +
                                   " vertices (STL facets are triangles)");
                    soup.addFace(face);
                    state = kEndFacet;
                } else {
                    expected("'vertex' or 'endloop'");
                }
                break;
            case kEndFacet:
                if (key != "endfacet") expected("'endfacet'");
                state = kSolid;
                break;
        }
    }
    if (state == kFacet || state == kLoop || state == kEndFacet)
        throw FileFormatError(path + ": the file ends inside facet " +
                              std::to_string(soup.faceCount() + 1) + " (truncated)");
    // Without its endsolid, a text cut between two facets would load short of its end.
    if (state == kSolid)
        throw FileFormatError(path + ": the file ends after facet " +
                              std::to_string(soup.faceCount()) +
                              " without 'endsolid' (truncated?)");
    if (solids == 0) throw FileFormatError(path + ": the file holds no 'solid' (not an STL)");
    if (soup.faceCount() == 0) throw FileFormatError(path + ": the STL has no triangles");
    return soup;
}

}  // namespace drapery
