#pragma once
// A bounds-checked reader over the bytes of a binary file: every read names what it was reading
// when the file ends early, and every failure names the file and the byte offset. Shared by the
// binary readers (.om, binary PLY, STL and OFF).

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "errors.h"

namespace drapery {

class ByteCursor {
public:
    // `what` names the file in messages (it must outlive the cursor).
    ByteCursor(std::string_view bytes, const std::string& what, size_t start = 0,
               bool bigEndian = false)
        : m_bytes(bytes), m_what(what), m_pos(start), m_bigEndian(bigEndian) {}

    bool atEnd() const { return m_pos >= m_bytes.size(); }
    size_t left() const { return m_pos < m_bytes.size() ? m_bytes.size() - m_pos : 0; }
    size_t position() const { return m_pos; }

    [[noreturn]] void fail(const std::string& why) const {
        throw FileFormatError(m_what + ": " + why + " (at byte " + std::to_string(m_pos) + ")");
    }
    void need(uint64_t n, const char* what) const {
        if (n > left())
            fail(std::string("the file ends inside ") + what + " (truncated or corrupt)");
    }
    // An unsigned integer of n bytes (1 to 8) in the cursor's byte order.
    uint64_t unsignedInt(size_t n, const char* what) {
        need(n, what);
        const auto* p = reinterpret_cast<const unsigned char*>(m_bytes.data() + m_pos);
        uint64_t v = 0;
        for (size_t i = 0; i < n; ++i) v |= uint64_t(p[m_bigEndian ? n - 1 - i : i]) << (8 * i);
        m_pos += n;
        return v;
    }
    // A two's-complement integer of n bytes, sign-extended.
    int64_t signedInt(size_t n, const char* what) {
        const uint64_t u = unsignedInt(n, what);
        if (n >= 8) return int64_t(u);
        const uint64_t sign = uint64_t(1) << (8 * n - 1);
        return int64_t(u ^ sign) - int64_t(sign);
    }
    // An IEEE float (n = 4) or double (n = 8).
    double real(size_t n, const char* what) {
        const uint64_t u = unsignedInt(n, what);
        if (n == 4) {
            float f;
            const uint32_t w = uint32_t(u);
            std::memcpy(&f, &w, 4);
            return f;
        }
        double d;
        std::memcpy(&d, &u, 8);
        return d;
    }
    void skip(uint64_t n, const char* what) {
        need(n, what);
        m_pos += size_t(n);
    }

private:
    std::string_view m_bytes;
    const std::string& m_what;
    size_t m_pos = 0;
    bool m_bigEndian = false;
};

}  // namespace drapery
