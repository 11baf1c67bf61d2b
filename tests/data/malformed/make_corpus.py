#!/usr/bin/env python3
"""Writes Drapery's corpus of hostile inputs (issue 9) into this folder.

Every file must be refused with a message that names the problem, or loaded with listed repairs,
within 2 s and without unbounded memory, and must never change the open document
(tests/model/test_malformed.cpp). Run from this folder with a built drapery-cli on PATH or in
../../../build/bin: the OM and project cases corrupt small valid files the CLI writes.
"""
import io, math, os, random, struct, subprocess, sys, zipfile, zlib

here = os.path.dirname(os.path.abspath(__file__))
cli = os.environ.get("DRAPERY_CLI", os.path.join(here, "..", "..", "..", "build", "bin", "drapery-cli"))
rng = random.Random(9)


def write(name, data):
    with open(os.path.join(here, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


GRID = "".join(f"v {i % 3} {i // 3} 0\n" for i in range(9))
GRID_FACES = "f 1 2 5\nf 1 5 4\nf 2 3 6\nf 2 6 5\nf 4 5 8\nf 4 8 7\nf 5 6 9\nf 5 9 8\n"

# --- OBJ -----------------------------------------------------------------------------------
write("obj_empty.obj", "")
write("obj_binary_garbage.obj", bytes(rng.randrange(256) for _ in range(4096)))
write("obj_truncated_mid_line.obj", GRID + "f 1 2 5\nf 1 5")
write("obj_index_zero.obj", GRID + "f 0 1 2\n")
write("obj_index_negative_out_of_range.obj", GRID + "f -10 -11 -12\n")
write("obj_index_past_end.obj", GRID + "f 1 2 99\n")
write("obj_index_2_pow_31.obj", GRID + "f 1 2 2147483648\n")
write("obj_nan.obj", GRID.replace("v 1 1 0", "v nan 1 0") + GRID_FACES)
write("obj_inf.obj", GRID.replace("v 1 1 0", "v 1 inf 0") + GRID_FACES)
write("obj_1e38.obj", GRID.replace("v 1 1 0", "v 1e38 1e38 1e38") + GRID_FACES)
write("obj_all_degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 2 3\n")
write("obj_duplicate_faces.obj", GRID + GRID_FACES * 3)
write("obj_non_manifold_fan.obj", GRID + GRID_FACES + "v 1 0 1\nv 1 0 -1\nf 2 5 10\nf 5 2 11\n")
write("obj_one_mb_face_line.obj", GRID + "f " + " ".join(str(i % 9000 + 1) for i in range(200000)) + "\n")
write("obj_vertices_only.obj", GRID)
write("obj_words_for_numbers.obj", "v a b c\nv 1 2 3\nv 4 5 6\nf 1 2 3\n")
write("obj_two_vertex_face.obj", GRID + "f 1 2\n")
# A polygon of 10k distinct corners on a circle, over the 4096 read (issue 28: a million took
# 149 s, the time growing with the square of the corners).
write("obj_polygon_of_10k_corners.obj",
      "".join(f"v {math.cos(2 * math.pi * i / 10000):.6f} {math.sin(2 * math.pi * i / 10000):.6f} 0\n"
              for i in range(10000)) + "f " + " ".join(str(i + 1) for i in range(10000)) + "\n")
# Issue 28: silently wrong before (a dropped line shifted later indices; an index wrapped or
# dropped its face): each among valid lines.
write("obj_vertex_word_among_valid.obj",
      GRID.replace("v 1 1 0", "v a b c") + GRID_FACES)
write("obj_vertex_1e400_among_valid.obj", GRID.replace("v 1 1 0", "v 1e400 1 0") + GRID_FACES)
write("obj_index_2_pow_31_among_valid.obj", GRID + GRID_FACES + "f 1 2 2147483648\n")
write("obj_index_2_pow_32_plus_1_among_valid.obj", GRID + GRID_FACES + "f 1 2 4294967297\n")
write("obj_index_minus_1e20_among_valid.obj", GRID + GRID_FACES + "f 1 2 -1e20\n")
write("obj_index_huge_digits_among_valid.obj", GRID + GRID_FACES + "f 1 2 " + "9" * 40 + "\n")
# Issue 28, second part: what Drapery's own readers refuse by name (OpenMesh's read or skipped).
write("obj_utf16_with_a_non_ascii_character.obj",
      b"\xff\xfe" + (GRID.replace("v 1 1 0", "v 1 1 0 # \u00e9") + GRID_FACES).encode("utf-16-le"))
write("obj_utf16_without_a_mark.obj", (GRID + GRID_FACES).encode("utf-16-le"))
write("obj_vertex_with_words_after.obj", GRID.replace("v 1 1 0", "v 1 1 0 red") + GRID_FACES)

# --- PLY -----------------------------------------------------------------------------------
def ply_header(fmt, nv, nf, list_type="uchar int", extra=""):
    return (f"ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\n"
            f"property float z\n{extra}element face {nf}\nproperty list {list_type} vertex_indices\nend_header\n")

ascii_v = "".join(f"{i % 3} {i // 3} 0\n" for i in range(9))
ascii_f = "".join("3 " + " ".join(str(int(x) - 1) for x in l.split()[1:]) + "\n" for l in GRID_FACES.splitlines())
write("ply_claims_1e9_vertices.ply", ply_header("ascii", 10**9, 8) + ascii_v + ascii_f)
write("ply_binary_claims_1e9.ply", ply_header("binary_little_endian", 10**9, 10**9) + "\0" * 64)
write("ply_list_of_floats.ply", ply_header("ascii", 9, 8, "float float") + ascii_v + ascii_f)
write("ply_truncated_binary.ply",
      ply_header("binary_little_endian", 9, 8).encode() + b"".join(struct.pack("<3f", i % 3, i // 3, 0) for i in range(9))[:50])
write("ply_no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n")
write("ply_index_negative.ply", ply_header("ascii", 9, 1) + ascii_v + "3 0 -4 2\n")
write("ply_index_past_end.ply", ply_header("ascii", 9, 1) + ascii_v + "3 0 1 40\n")
write("ply_nan.ply", ply_header("ascii", 9, 8) + ascii_v.replace("1 1 0", "nan 1 0") + ascii_f)
write("ply_unknown_property_type.ply", ply_header("ascii", 9, 8, extra="property quaternion q\n") + ascii_v + ascii_f)
write("ply_not_a_ply.ply", "plywood\n" + "x" * 100)
write("ply_huge_list_count.ply",
      ply_header("binary_little_endian", 3, 1).encode() + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + bytes([255]) + struct.pack("<i", 0) * 3)
write("ply_empty.ply", "")
write("ply_value_beyond_its_type.ply",
      ply_header("ascii", 9, 8, "uchar int").replace("float x", "uchar x") + ascii_v.replace("2 2 0", "300 2 0") + ascii_f)
write("ply_ascii_negative_list_count.ply", ply_header("ascii", 9, 1) + ascii_v + "-3 0 1 2\n")
write("ply_binary_index_minus_one.ply",
      ply_header("binary_little_endian", 3, 1).encode() + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + bytes([3]) + struct.pack("<3i", 0, 1, -1))
write("ply_vertices_without_z.ply",
      ply_header("ascii", 9, 8).replace("property float z\n", "") + ascii_v.replace(" 0\n", "\n") + ascii_f)

# --- STL -----------------------------------------------------------------------------------
def stl_binary(tris, claimed=None):
    head = b"binary stl".ljust(80, b"\0")
    body = b"".join(struct.pack("<12fH", 0, 0, 1, *t, 0) for t in tris)
    return head + struct.pack("<I", len(tris) if claimed is None else claimed) + body

tri = (0, 0, 0, 1, 0, 0, 0, 1, 0)
write("stl_empty.stl", "")
write("stl_header_only.stl", b"\0" * 80)
write("stl_claims_1e9_triangles.stl", stl_binary([tri], claimed=10**9))
write("stl_zero_triangles.stl", stl_binary([]))
write("stl_nan_coordinates.stl", stl_binary([(0, 0, 0, float("nan"), 0, 0, 0, 1, 0)]))
write("stl_ascii_truncated.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0")
write("stl_ascii_four_vertex_facet.stl",
      "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
      "vertex 0 1 0\nendloop\nendfacet\nendsolid x\n")
write("stl_ascii_garbage.stl", "solid x\n" + "".join(chr(rng.randrange(32, 127)) for _ in range(2000)))
write("stl_ascii_without_endsolid.stl",
      "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
      "endfacet\n")
write("stl_binary_size_between_triangles.stl", stl_binary([tri, tri]) + b"\0" * 20)
write("stl_all_degenerate.stl", stl_binary([(0, 0, 0, 0, 0, 0, 0, 0, 0)] * 4))

# --- OFF -----------------------------------------------------------------------------------
off_v = "".join(f"{i % 3} {i // 3} 0\n" for i in range(9))
write("off_claims_1e9_vertices.off", f"OFF\n{10**9} 8 0\n" + off_v)
write("off_negative_counts.off", "OFF\n-3 -1 0\n")
write("off_two_vertex_face.off", "OFF\n9 1 0\n" + off_v + "2 0 1\n")
write("off_index_past_end.off", "OFF\n9 1 0\n" + off_v + "3 0 1 77\n")
write("off_truncated.off", "OFF\n9 8 0\n" + off_v[:20])
write("off_inf.off", "OFF\n9 1 0\n" + off_v.replace("1 1 0", "1 -inf 0") + "3 0 1 4\n")
write("off_face_of_a_million.off", "OFF\n9 1 0\n" + off_v + "1000000 0 1 2\n")
write("off_index_minus_one.off", "OFF 9 1 0\n" + off_v + "3 0 1 -1\n")
write("off_binary_truncated.off", b"OFF BINARY\n" + struct.pack(">3i", 9, 1, 0) + struct.pack(">6f", 0, 0, 0, 1, 0, 0))
write("off_not_off.off", "NOFF? no.\n")
# Found by fuzzing: a vertex line of two coordinates made OpenMesh read one line more for the
# vertices than the face check did, and take "10000006666984" for a face's corner count.
write("off_fuzz_vertex_line_of_two.off",
      "OFF\n9 1 0\n0 0 0\n1 0 0\n2 0 0\n01 0\n 1 0\n1 1 0\n2 1 0\n0 2 0\n1 2 0\n2 2 0\n10000006666984")

# --- OM and projects: corrupt small valid files the CLI writes --------------------------------
tmp_obj = os.path.join(here, "_grid.obj")
with open(tmp_obj, "w") as f:
    f.write(GRID + GRID_FACES)
om, project = os.path.join(here, "_grid.om"), os.path.join(here, "_grid.drapery")
for out in (om, project):
    subprocess.run([cli, "convert", tmp_obj, "-o", out], check=True, capture_output=True)
good_om = open(om, "rb").read()
good_project = open(project, "rb").read()
for p in (tmp_obj, om, project):
    os.remove(p)

write("om_empty.om", "")
write("om_garbage.om", bytes(rng.randrange(256) for _ in range(512)))
write("om_truncated_half.om", good_om[: len(good_om) // 2])
write("om_truncated_header.om", good_om[:12])
write("om_header_claims_huge.om", good_om[:8] + struct.pack("<I", 0x7FFFFFFF) * 3 + good_om[20:])
corrupt = bytearray(good_om)
for i in range(len(corrupt) // 2, len(corrupt)):
    corrupt[i] = rng.randrange(256)
write("om_random_tail.om", bytes(corrupt))

def project_with(change):
    src = zipfile.ZipFile(io.BytesIO(good_project))
    entries = {n: src.read(n) for n in src.namelist()}
    change(entries)
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z:
        for n, d in entries.items():
            z.writestr(n, d)
    return out.getvalue()

import json
def manifest_edit(fn):
    def change(entries):
        m = json.loads(entries["manifest.json"])
        fn(m)
        entries["manifest.json"] = json.dumps(m).encode()
    return change

write("project_empty.drapery", "")
write("project_not_a_zip.drapery", "PK\x03\x04 this is not really a zip archive")
write("project_truncated.drapery", good_project[: len(good_project) * 2 // 3])
write("project_no_manifest.drapery", project_with(lambda e: e.pop("manifest.json")))
write("project_manifest_not_json.drapery", project_with(lambda e: e.__setitem__("manifest.json", b"{ nope")))
write("project_future_version.drapery", project_with(manifest_edit(lambda m: m.__setitem__("version", 99))))
write("project_missing_mesh.drapery", project_with(lambda e: e.pop("mesh.dmsh")))
write("project_mistyped_k.drapery", project_with(manifest_edit(lambda m: m["cloth"].__setitem__("k", "stiff"))))
write("project_negative_k.drapery", project_with(manifest_edit(lambda m: m["cloth"].__setitem__("k", -5))))
write("project_corrupt_mesh.drapery", project_with(lambda e: e.__setitem__("mesh.dmsh", b"DRAPMSH1" + b"\xff" * 40)))
write("project_fold_index_out_of_range.drapery", project_with(manifest_edit(lambda m: m.__setitem__("folds", [
    {"id": 1, "convex": True, "height": 0.01, "width": 0.0, "preset": "triangle", "controls": [],
     "stroke": [[0, 0, 0], [1, 1, 0]], "baked": False, "flipNormal": False, "closed": False,
     "record": {"format": 2, "chain": [0], "length": 1.5, "band": [0, 900000],
                "origins": [[0, 0, 0], [1, 1, 0]], "normals": [[0, 0, 1], [0, 0, 1]],
                "along": [0, 1], "across": [0, 0.1], "sides": [[0, 0, 0], [1, 0, 0]],
                "pressure": []}}]))))
write("project_wrong_format.drapery", project_with(manifest_edit(lambda m: m.__setitem__("format", "blender"))))
write("project_overlay_not_image.drapery", project_with(lambda e: (
    e.__setitem__("overlay.image", b"just text"),
    e.__setitem__("manifest.json", json.dumps({**json.loads(e["manifest.json"]), "overlay": {"image": "overlay.image"}}).encode()))))

# --- Images (sketch import) ----------------------------------------------------------------
def png(width, height, body=b""):
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + body
write("image_0x0.png", png(0, 0))
write("image_100000x100000.png", png(100000, 100000, b"\0" * 64))
write("image_truncated.png", png(64, 64, b"\0\0\0\x10IDAT\x78\x9c"))
write("image_jpeg_garbage.jpg", b"\xff\xd8\xff\xe0" + bytes(rng.randrange(256) for _ in range(2000)))
write("image_bmp_huge.bmp", b"BM" + struct.pack("<IHHI", 0, 0, 0, 54) + struct.pack("<IiiHHIIiiII", 40, 200000, 200000, 1, 24, 0, 0, 0, 0, 0, 0))
write("image_text.png", "this is not a picture")
# Issue 28: a real JPEG (the fuzz seed) cut off in its scan: libjpeg decodes it with grey rows.
with open(os.path.join(here, "..", "fuzz-seeds", "sketch.jpg"), "rb") as seed_jpeg:
    jpeg = seed_jpeg.read()
write("image_jpeg_truncated.jpg", jpeg[: len(jpeg) * 3 // 5])
write("image_empty.webp", "")

# --- glTF, FBX, COLLADA (read by assimp in drapery-scene-reader) -------------------------------
# Each is refused with assimp's reason, or with what ended the reader (a crash on the deep tree).
import base64
TRI_POS = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
def gltf(nodes=None, count=3, indices=(0, 1, 2), uri=None, length=None, positions=TRI_POS):
    data = positions + struct.pack("<3I", *indices)
    return json.dumps({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": nodes or [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": length or len(data),
                     "uri": uri or "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 36, "byteLength": 12}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5125, "count": 3, "type": "SCALAR"}]})
def glb(text, binary=b"", claimed=None):
    text = text.encode() + b" " * (-len(text) % 4)
    body = struct.pack("<I", len(text)) + b"JSON" + text
    if binary:
        binary += b"\0" * (-len(binary) % 4)
        body += struct.pack("<I", len(binary)) + b"BIN\0" + binary
    return b"glTF" + struct.pack("<II", 2, claimed or 12 + len(body)) + body
write("gltf_empty.gltf", "")
write("gltf_not_json.gltf", '{"asset": {"version": "2.0"}, "nodes": [ this is not json')
write("gltf_node_cycle.gltf", gltf(nodes=[{"mesh": 0, "children": [1]}, {"children": [0]}]))
write("gltf_node_chain_100k_deep.gltf", gltf(nodes=[{"mesh": 0, "children": [1]}] + [{"children": [i + 2]} for i in range(99998)] + [{"mesh": 0}]))
write("gltf_accessor_claims_1e9.gltf", gltf(count=1000000000))
write("gltf_index_past_end.gltf", gltf(indices=(0, 1, 99)))
write("gltf_nan_position.gltf", gltf(positions=struct.pack("<9f", 0, 0, 0, float("nan"), 0, 0, 0, 1, 0)))
write("gltf_buffer_is_dev_zero.gltf", gltf(uri="/dev/zero", length=1000000000))
write("gltf_buffer_missing.gltf", gltf(uri="missing_buffer.bin"))
write("glb_garbage.glb", b"glTF" + bytes(rng.randrange(256) for _ in range(4096)))
write("glb_claims_4gb.glb", glb(gltf(), claimed=0xFFFFFFF0))
write("glb_truncated.glb", glb(gltf())[:150])
write("glb_chunk_past_end.glb", b"glTF" + struct.pack("<II", 2, 40) + struct.pack("<I", 0x7FFFFFF0) + b"JSON{}  ")
# Its stated length is the file's, its first chunk claims 2 GB: assimp allocated and cleared
# 2 GB (9 s) for it before the header check.
write("glb_chunk_longer_than_file.glb", b"glTF" + struct.pack("<II", 2, 32) + struct.pack("<I", 0x7FFFFFF0) + b"JSON{}          ")
FBX_HEAD = "; FBX 7.4.0 project file\nFBXHeaderExtension:  {\n\tFBXHeaderVersion: 1003\n\tFBXVersion: 7400\n}\n"
def fbx(vertices, indices):
    return (FBX_HEAD + "Objects:  {\n\tGeometry: 1000, \"Geometry::g\", \"Mesh\" {\n"
            f"\t\tVertices: *{vertices[0]} {{\n\t\t\ta: {vertices[1]}\n\t\t}}\n"
            f"\t\tPolygonVertexIndex: *{indices[0]} {{\n\t\t\ta: {indices[1]}\n\t\t}}\n\t}}\n"
            "\tModel: 2000, \"Model::g\", \"Mesh\" {\n\t\tVersion: 232\n\t}\n}\n"
            "Connections:  {\n\tC: \"OO\",2000,0\n\tC: \"OO\",1000,2000\n}\n")
write("fbx_empty.fbx", "")
write("fbx_garbage.fbx", bytes(rng.randrange(256) for _ in range(4096)))
write("fbx_binary_truncated.fbx", b"Kaydara FBX Binary  \x00\x1a\x00" + struct.pack("<I", 7400) + bytes(rng.randrange(256) for _ in range(200)))
write("fbx_index_past_end.fbx", fbx((9, "0,0,0,1,0,0,0,1,0"), (3, "0,1,-100")))
write("fbx_count_claims_1e9.fbx", fbx((1000000000, "0,0,0,1,0,0,0,1,0"), (3, "0,1,-3")))
write("fbx_words_for_numbers.fbx", fbx((9, "a,b,c,1,0,0,0,1,0"), (3, "0,1,-3")))
write("fbx_no_geometry.fbx", FBX_HEAD)
DAE_HEAD = '<?xml version="1.0"?>\n<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">\n'
def dae(floats, count, p):
    return (DAE_HEAD + '<library_geometries><geometry id="g"><mesh><source id="s">'
            f'<float_array id="a" count="{count}">{floats}</float_array><technique_common>'
            f'<accessor source="#a" count="{count // 3}" stride="3"><param name="X" type="float"/>'
            '<param name="Y" type="float"/><param name="Z" type="float"/></accessor>'
            '</technique_common></source><vertices id="v"><input semantic="POSITION" source="#s"/>'
            f'</vertices><triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>{p}</p>'
            '</triangles></mesh></geometry></library_geometries><library_visual_scenes>'
            '<visual_scene id="vs"><node id="n"><instance_geometry url="#g"/></node></visual_scene>'
            '</library_visual_scenes><scene><instance_visual_scene url="#vs"/></scene></COLLADA>\n')
write("dae_empty.dae", "")
write("dae_not_xml.dae", "this is not a COLLADA file at all")
write("dae_index_past_end.dae", dae("0 0 0 1 0 0 0 1 0", 9, "0 1 99"))
write("dae_count_claims_1e9.dae", dae("0 0 0 1 0 0 0 1 0", 999999999, "0 1 2"))
write("dae_truncated.dae", dae("0 0 0 1 0 0 0 1 0", 9, "0 1 2")[:400])

print(len([n for n in os.listdir(here) if not n.endswith(".py")]), "files")
