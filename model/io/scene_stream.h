#pragma once
// The stream in which drapery-scene-reader (app/scene_reader_main.cpp), the process that runs
// assimp on a glTF, FBX or COLLADA file, hands the file's meshes to Drapery (io/scene_import.h).
//
// Little-endian, on the reader's standard output:
//   magic        8 bytes "DRSCENE1"
//   format       string: the format assimp read ("glTF 2.0", "FBX", "COLLADA", ...)
//   up           string: the axis the file says is up ("+y", "-z", ...), empty when it says none
//   metres       f64: metres per unit the file states, 0 when it states none
//   mesh count   u32
//   each mesh    string name; u32 vertices; u32 triangles; u8 1 when it has texture coordinates;
//                f64 x, y, z per vertex (in the scene's frame: every node transform applied);
//                f32 u, v per vertex when it has them; u32 a, b, c per triangle
//   end          4 bytes "END!"
// A string is a u32 byte count and the bytes (UTF-8). On its standard error the reader writes
// lines "progress F" (0 <= F <= 1) while it reads, and "error MESSAGE" when it refuses the file
// (exit status 2). Any other exit, or a signal, means it failed without a word (assimp crashed).

#include <cstdint>

namespace drapery::scene_stream {

inline constexpr char kMagic[8] = {'D', 'R', 'S', 'C', 'E', 'N', 'E', '1'};
inline constexpr char kEnd[4] = {'E', 'N', 'D', '!'};
inline constexpr int kRefused = 2;  // exit status: the file was read and refused, "error" says why

}  // namespace drapery::scene_stream
