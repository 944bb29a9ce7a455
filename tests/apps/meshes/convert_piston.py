#!/usr/bin/env python3
"""convert_piston.py SRC_DIR OUT_DIR: the piston's mechanism as a user with
meshes from other tools has it. Reads scenarios/piston (SRC_DIR) and writes
OUT_DIR/scenario.json (the piston's, unchanged) and OUT_DIR/mechanism.json
whose links use
  rod:    scan/ROD_MM.PLY, a binary PLY in millimetres (upper-case name),
          with "mesh_transform": {"scale": 0.001};
  piston: cad/piston.gltf, a glTF whose buffer is the external file
          cad/bin/piston.bin (the common layout);
  block, crank: the piston's own .glb files (absolute paths).
Colours stay the piston's: the PLY's as the link's "color", the glTF's as
its baseColorFactor.
The .glb files are the ones lctrack-meshgen writes (save_mesh_glb: one
primitive, float VEC3 POSITION and NORMAL, uint32 indices, tightly packed)."""
import json
import os
import struct
import sys

src, out = sys.argv[1], sys.argv[2]


def read_glb(path):
    data = open(path, "rb").read()
    magic, _, _ = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF", path
    jlen, jtype = struct.unpack_from("<I4s", data, 12)
    doc = json.loads(data[20:20 + jlen])
    blen, btype = struct.unpack_from("<I4s", data, 20 + jlen)
    assert jtype == b"JSON" and btype == b"BIN\0", path
    binary = data[28 + jlen:28 + jlen + blen]
    prim = doc["meshes"][0]["primitives"][0]

    def accessor(i, fmt, n):
        acc = doc["accessors"][i]
        view = doc["bufferViews"][acc["bufferView"]]
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        count = acc["count"] * n
        return list(struct.unpack_from("<%d%s" % (count, fmt), binary, start))

    pos = accessor(prim["attributes"]["POSITION"], "f", 3)
    idx = accessor(prim["indices"], "I", 1)
    colour = doc["materials"][prim["material"]]["pbrMetallicRoughness"]["baseColorFactor"][:3]
    return pos, idx, colour


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)


def write_ply_mm(path, pos, idx):  # a PLY carries no material: the link's "color" gives it
    header = ("ply\nformat binary_little_endian 1.0\ncomment millimetres\nelement vertex %d\n"
              "property float x\nproperty float y\nproperty float z\nelement face %d\n"
              "property list uchar int vertex_indices\nend_header\n" % (len(pos) // 3, len(idx) // 3))
    body = struct.pack("<%df" % len(pos), *[v * 1000.0 for v in pos])
    body += b"".join(struct.pack("<B3i", 3, *idx[t:t + 3]) for t in range(0, len(idx), 3))
    write(path, header.encode() + body)


def write_gltf_external(path, bin_uri, pos, idx, colour):
    positions = struct.pack("<%df" % len(pos), *pos)
    indices = struct.pack("<%dI" % len(idx), *idx)
    write(os.path.join(os.path.dirname(path), bin_uri), positions + indices)
    lo = [min(pos[k::3]) for k in range(3)]
    hi = [max(pos[k::3]) for k in range(3)]
    doc = {"asset": {"version": "2.0", "generator": "lctrack tests/apps/meshes/convert_piston.py"},
           "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
           "materials": [{"pbrMetallicRoughness": {"baseColorFactor": colour + [1.0]}}],
           "buffers": [{"byteLength": len(positions) + len(indices), "uri": bin_uri}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
                           {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos) // 3, "type": "VEC3",
                          "min": lo, "max": hi},
                         {"bufferView": 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"}]}
    write(path, json.dumps(doc, indent=1).encode())


mech = json.load(open(os.path.join(src, "mechanism.json")))
for link in mech["links"]:
    glb = os.path.abspath(os.path.join(src, link["mesh"]))
    if link["name"] == "rod":
        pos, idx, colour = read_glb(glb)
        write_ply_mm(os.path.join(out, "scan", "ROD_MM.PLY"), pos, idx)
        link["mesh"] = "scan/ROD_MM.PLY"
        link["mesh_transform"] = {"scale": 0.001}
        link["color"] = colour
    elif link["name"] == "piston":
        write_gltf_external(os.path.join(out, "cad", "piston.gltf"), "bin/piston.bin", *read_glb(glb))
        link["mesh"] = "cad/piston.gltf"
    else:
        link["mesh"] = glb
write(os.path.join(out, "mechanism.json"), json.dumps(mech, indent=1).encode())
write(os.path.join(out, "scenario.json"), open(os.path.join(src, "scenario.json"), "rb").read())
