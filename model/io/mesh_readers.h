#pragma once
// Drapery's own readers for OBJ, OFF, PLY and STL, from the file's bytes to a polygon soup.
//
// OpenMesh's readers trusted their input (a garbage corner count read 74 million indices, a PLY
// list count past the end looped for minutes), dropped what they could not parse without a word
// (an OBJ vertex line of words shifted every later index onto the wrong vertex), and refused
// valid files (a PLY whose faces come before its vertices, integer PLY coordinates, OFF counts on
// the header line). So each format is parsed here once, with every element and value checked as
// it is read: a file either yields exactly the vertices and faces it states, or the reader throws
// FileFormatError naming the file, the line (text) or byte (binary) and the problem.
//
// Accepted beyond the plain formats: a UTF-8 byte-order mark, UTF-16 text with a byte-order mark
// (converted when it holds only ASCII), CR LF line ends, OBJ negative (relative) indices and
// line continuations, OBJ vertex colours, OFF variants (ST, C, N, 4, n, BINARY), PLY elements in
// any order and coordinates of any PLY type, several solids in one ASCII STL. STL vertices that
// are bit-identical are one vertex (STL has no indices; every other format keeps its numbering).
//
// Cost: O(file size), numbers through std::from_chars; memory bounded by what the bytes hold.

#include <string>
#include <string_view>

#include "io/mesh_io.h"

namespace drapery {

// `path` names the file in messages; `bytes` is its whole content; progress is reported as the
// share of the bytes read.
PolygonSoup readObjSoup(std::string_view bytes, const std::string& path,
                        const ImportProgress& progress = {});
PolygonSoup readOffSoup(std::string_view bytes, const std::string& path,
                        const ImportProgress& progress = {});
PolygonSoup readPlySoup(std::string_view bytes, const std::string& path,
                        const ImportProgress& progress = {});
PolygonSoup readStlSoup(std::string_view bytes, const std::string& path,
                        const ImportProgress& progress = {});

}  // namespace drapery
