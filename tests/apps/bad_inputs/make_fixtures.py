#!/usr/bin/env python3
"""Fixtures of the bad-input catalogue (cases.tsv), made from the repo's own
files: one tiny sequence synthesised once (piston, 3 frames of 64x48) and
tracked once, then mutated copies of its files.

make_fixtures.py LCTRACK SOURCE_DIR FIXTURE_DIR

FIXTURE_DIR is rebuilt from scratch; python3 only (no numpy)."""
import base64
import json
import os
import shutil
import struct
import subprocess
import sys
import zlib

lctrack, src, fx = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(fx, ignore_errors=True)
os.makedirs(fx)
J = os.path.join


def run(*args):
    r = subprocess.run([lctrack, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("fixture command failed (%d): %s\n%s" % (r.returncode, " ".join(args), r.stderr))


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)


def load(path):
    with open(path) as f:
        return json.load(f)


def dump(path, obj):
    write(path, json.dumps(obj, indent=1) + "\n")


def nested(depth, leaf="0"):
    """A JSON array nested `depth` levels deep, as text."""
    return "[" * depth + leaf + "]" * depth


# --- the tiny sequence and its track --------------------------------------
seq = J(fx, "seq")
run("synth", "--scenario", J(src, "scenarios/piston/scenario.json"), "--out", seq, "--frames", "3", "--size", "64x48",
    "--threads", "1")
run("track", "--sequence", seq, "--out", J(fx, "track"), "--decode-threads", "1")
base_scenario = load(J(seq, "scenario.json"))


def sequence_copy(name, drop=(), files=None, keep_manifest=False):
    """A copy of the sequence with `drop` removed and `files` {relative path: content} written.
    Its manifest.json goes too (an edited sequence is no longer synth's: read unmarked, as
    before manifests), unless keep_manifest."""
    d = J(fx, name)
    shutil.copytree(seq, d, symlinks=True)
    if not keep_manifest:
        os.remove(J(d, "manifest.json"))
    for rel in drop:
        p = J(d, rel)
        shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)
    for rel, content in (files or {}).items():
        write(J(d, rel), content)
    return d


# --- scenario files: fx/scen/NAME.json beside a copy of the meshes ---------
scen = J(fx, "scen")
shutil.copytree(J(seq, "meshes"), J(scen, "meshes"))


def scenario(name, mutate=None, text=None):
    if text is None:
        s = json.loads(json.dumps(base_scenario))
        mutate(s)
        text = json.dumps(s, indent=1) + "\n"
    write(J(scen, name + ".json"), text)


def set_cam(key, value, cam=None):
    """Sets `key` of camera `cam` (None: of every camera)."""
    def m(s):
        for c in (s["cameras"] if cam is None else [s["cameras"][cam]]):
            c[key] = value
    return m


def set_scene(key, value):
    def m(s):
        s["scene"][key] = value
    return m


def set_motion(key, value):
    def m(s):
        s["motion"][key] = value
    return m


base_text = json.dumps(base_scenario, indent=1)
scenario("valid", lambda s: None)
scenario("malformed", text=base_text[: len(base_text) // 2])
# 200,000 levels in a preset (merge_patch and the copy recursed on it) ...
deep = base_text.rstrip()[:-1] + ', "presets": {"deep": {"description": ' + nested(200000) + "}}}\n"
scenario("deep_preset", text=deep)
# ... and the deepest nesting accepted: the root object plus 63 levels.
scenario("depth_64", text=base_text.rstrip()[:-1] + ', "x_unknown": ' + nested(63) + "}\n")
scenario("depth_65", text=base_text.rstrip()[:-1] + ', "x_unknown": ' + nested(64) + "}\n")
scenario("image_size_1e10", set_cam("image_size", [1e10, 240]))
scenario("image_size_30000", set_cam("image_size", [30000, 30000]))
scenario("image_size_4097", set_cam("image_size", [4097, 48]))
scenario("image_size_zero", set_cam("image_size", [0, 48]))
scenario("image_size_fraction", set_cam("image_size", [64.5, 48]))
scenario("image_size_one_number", set_cam("image_size", [64]))
scenario("image_size_differs", set_cam("image_size", [80, 60], cam=1))
scenario("image_size_10", set_cam("image_size", [10, 10]))
# k1 = -1: r (1 - r^2) stops growing at r = 0.577, inside the 64x48 image (corner at 0.667 for f 60).
scenario("distortion_folds", set_cam("distortion", [-1, 0, 0, 0]))
scenario("distractors_1e6", set_scene("distractors", 1000000))
scenario("distractors_negative", set_scene("distractors", -1))
scenario("noise_1000", set_scene("noise_sigma_8bit", 1000))
scenario("blur_100", set_scene("blur_sigma_px", 100))
scenario("frames_int_max", set_motion("frames", 2147483647))
scenario("frames_1e20", set_motion("frames", 100000000000000000000))
scenario("frames_zero", set_motion("frames", 0))
scenario("frames_string", set_motion("frames", "3"))
scenario("speed_1e300", lambda s: s["motion"]["driving"][0].__setitem__("speed_deg_per_frame", 1e300))
scenario("base_1e300", lambda s: s["motion"].__setitem__("base", {"pose": {"position_m": [1e300, 0, 0]}}))
scenario("no_cameras", lambda s: s.pop("cameras"))
scenario("bad_format", lambda s: s.__setitem__("format", "lctrack-scenario/9"))
scenario("not_rigid", set_cam("T_cam_world", cam=0, value=[2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1]))
scenario("mechanism_file_missing", lambda s: s.__setitem__("mechanism", "no_such_mechanism.json"))
scenario("depth_scale_zero", set_cam("depth", {"scale_mm": 0}, cam=1))
scenario("depth_grazing_95", set_cam("depth", {"noise": {"grazing_deg": 95}}))


def mech(mutate):
    def m(s):
        mutate(s["mechanism"])
    return m


def link(name):
    def find(m):
        return next(l for l in m["links"] if l["name"] == name)
    return find


scenario("mech_parent_cycle", mech(lambda m: link("crank")(m).__setitem__("parent", "piston")))
scenario("mech_axis_zero", mech(lambda m: link("rod")(m)["joint"].__setitem__("axis", [0, 0, 0])))
scenario("mech_unknown_parent", mech(lambda m: link("rod")(m).__setitem__("parent", "ghost")))
# A link's name names its mesh's copy in meshes/: "../piston" would write beside the sequence.
scenario("mech_link_name_dotdot", mech(lambda m: link("piston")(m).__setitem__("name", "../piston")))


# --- glTF / GLB meshes referenced by a scenario ---------------------------
def gltf(nodes, scene_nodes=(0,), count=3, data=None):
    """A glTF JSON with one triangle (3 float VEC3 positions) in a data URI."""
    data = data if data is not None else struct.pack("<9f", 0, 0, 0, 0.01, 0, 0, 0, 0.01, 0)
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": list(scene_nodes)}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3",
                       "min": [0, 0, 0], "max": [0.01, 0.01, 0]}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(data)}],
        "buffers": [{"byteLength": len(data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
    }


def glb(doc, data, tail=""):
    """doc (without the buffer's uri) + data as a binary glTF; `tail` is
    JSON text appended inside the top-level object (e.g. deep "extras")."""
    doc = json.loads(json.dumps(doc))
    doc["buffers"] = [{"byteLength": len(data)}]
    j = json.dumps(doc)
    j = (j[:-1] + ", " + tail + "}" if tail else j).encode()
    j += b" " * (-len(j) % 4)
    data += b"\0" * (-len(data) % 4)
    body = struct.pack("<I4s", len(j), b"JSON") + j + struct.pack("<I4s", len(data), b"BIN\0") + data
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def mesh_scenario(name, mesh_file, content):
    write(J(scen, "meshes", mesh_file), content if isinstance(content, bytes) else json.dumps(content))
    scenario(name, mech(lambda m: link("rod")(m).__setitem__("mesh", "meshes/" + mesh_file)))


tri = struct.pack("<9f", 0, 0, 0, 0.01, 0, 0, 0, 0.01, 0)
mesh_scenario("gltf_valid", "tri.gltf", gltf([{"mesh": 0}]))
mesh_scenario("gltf_self_child", "self_child.gltf", gltf([{"mesh": 0, "children": [0]}]))
mesh_scenario("gltf_cycle", "cycle.gltf", gltf([{"mesh": 0, "children": [1]}, {"children": [0]}]))
mesh_scenario("gltf_two_parents", "two_parents.gltf",
              gltf([{"children": [1, 2]}, {"children": [3]}, {"children": [3]}, {"mesh": 0}]))
mesh_scenario("gltf_child_out_of_range", "child_range.gltf", gltf([{"mesh": 0, "children": [7]}]))
mesh_scenario("gltf_no_triangles", "empty.gltf", gltf([{}]))
mesh_scenario("gltf_index_past_end", "short_buffer.gltf", gltf([{"mesh": 0}], count=4))
mesh_scenario("glb_count_2p62", "huge_count.glb", glb(gltf([{"mesh": 0}], count=2 ** 62 + 1), tri))
deep_extras = '"extras": ' + nested(100000)
mesh_scenario("gltf_deep_extras", "deep_extras.gltf", (json.dumps(gltf([{"mesh": 0}]))[:-1] + ", " + deep_extras + "}").encode())
mesh_scenario("glb_deep_extras", "deep_extras.glb", glb(gltf([{"mesh": 0}]), tri, deep_extras))
mesh_scenario("glb_truncated", "truncated.glb", glb(gltf([{"mesh": 0}]), tri)[:40])
mesh_scenario("mesh_dae", "tri.dae", b"<COLLADA/>\n")

# --- meshes from other tools (issue 15) -----------------------------------
mesh_scenario("mesh_obj", "tri.obj", b"v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nf 1 2 3\n")


def ply_binary(values, faces, nverts):
    header = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
              "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n" % (nverts, len(faces)))
    return header.encode() + struct.pack("<%df" % len(values), *values) + b"".join(struct.pack("<B3i", 3, *f) for f in faces)


mesh_scenario("ply_upper_case", "TRI.PLY", ply_binary([0, 0, 0, 10, 0, 0, 0, 10, 0], [(0, 1, 2)], 3))
scenario("ply_mm_transform", mech(lambda m: link("rod")(m).update({"mesh": "meshes/TRI.PLY", "mesh_transform": {"scale": 0.001}})))
scenario("mesh_transform_zero_scale", mech(lambda m: link("rod")(m).update({"mesh": "meshes/TRI.PLY", "mesh_transform": {"scale": 0}})))
scenario("mesh_transform_string_scale", mech(lambda m: link("rod")(m).update({"mesh": "meshes/TRI.PLY", "mesh_transform": {"scale": "mm"}})))
mesh_scenario("ply_nan", "nan.ply", ply_binary([0, 0, 0, float("nan"), 0, 0, 0, 10, 0], [(0, 1, 2)], 3))
mesh_scenario("ply_face_out_of_range", "face_range.ply",
              b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
              b"element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
stl = b"binary STL".ljust(80, b" ") + struct.pack("<I", 1000) + struct.pack("<12fH", 0, 0, 1, *struct.unpack("<9f", tri), 0)
mesh_scenario("stl_truncated", "truncated.stl", stl)


def gltf_uri(uri):
    doc = gltf([{"mesh": 0}])
    doc["buffers"][0]["uri"] = uri
    return doc


mesh_scenario("gltf_uri_dev_zero", "dev_zero.gltf", gltf_uri("/dev/zero"))
mesh_scenario("gltf_uri_passwd", "passwd.gltf", gltf_uri("../../../../../../etc/passwd"))
mesh_scenario("gltf_uri_missing", "missing_bin.gltf", gltf_uri("tri_missing.bin"))
write(J(scen, "meshes", "ext", "tri_ext.bin"), tri)
mesh_scenario("gltf_external_bin", "ext/tri_ext.gltf", gltf_uri("tri_ext.bin"))
sparse = gltf([{"mesh": 0}])
sparse["accessors"][0]["sparse"] = {"count": 1, "indices": {"bufferView": 0, "byteOffset": 12, "componentType": 5125},
                                    "values": {"bufferView": 0}}
mesh_scenario("gltf_sparse_index_out_of_range", "sparse_range.gltf", sparse)



# --- base colour textures (issue 15) --------------------------------------
def png(width, height, rgb_rows):
    """An 8-bit RGB PNG of `rgb_rows` (rows of (r, g, b) tuples)."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    raw = b"".join(b"\0" + bytes(c for px in row for c in px) for row in rgb_rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def textured_gltf(image_uri):
    """The one-triangle glTF with TEXCOORD_0 and a baseColorTexture whose image is `image_uri`."""
    data = tri + struct.pack("<6f", 0, 0, 1, 0, 0, 1)
    doc = gltf([{"mesh": 0}], data=data)
    doc["bufferViews"] = [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}]
    doc["accessors"].append({"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"})
    doc["meshes"][0]["primitives"][0].update({"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0})
    doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    doc["textures"] = [{"source": 0}]
    doc["images"] = [{"uri": image_uri}]
    return doc


write(J(scen, "meshes", "tex", "checker.png"), png(2, 2, [[(255, 0, 0), (0, 255, 0)], [(0, 0, 255), (255, 255, 255)]]))
mesh_scenario("gltf_textured", "tex/textured.gltf", textured_gltf("checker.png"))
write(J(scen, "meshes", "tex", "not_an_image.png"), b"this is no image\n")
mesh_scenario("gltf_texture_not_image", "tex/bad_texture.gltf", textured_gltf("not_an_image.png"))

# --- mechanism files (track --model) --------------------------------------
mdir = J(fx, "mech")
shutil.copytree(J(src, "scenarios/piston/meshes"), J(mdir, "meshes"))
mech_base = load(J(src, "scenarios/piston/mechanism.json"))
dump(J(mdir, "valid.json"), mech_base)
mtext = json.dumps(mech_base)
write(J(mdir, "malformed.json"), mtext[:-10])
write(J(mdir, "deep.json"), mtext.rstrip()[:-1] + ', "x_unknown": ' + nested(100000) + "}\n")
m = json.loads(mtext)
m["links"][2]["joint"]["type"] = "helical"
dump(J(mdir, "bad_joint_type.json"), m)
m = json.loads(mtext)
m["links"][1]["mesh"] = "meshes/none.glb"
dump(J(mdir, "mesh_missing.json"), m)
# A scenario whose mechanism is itself (review: load_mechanism recursed until the stack overflowed).
write(J(mdir, "self.json"), json.dumps({"format": "lctrack-scenario/1", "mechanism": "self.json"}))
# fuzz_scenario: a "format" that is no string threw nlohmann's type_error out of load_mechanism.
m = json.loads(mtext)
m["format"] = True
dump(J(mdir, "format_bool.json"), m)

# --- calib.yaml / stereo_calib --------------------------------------------
with open(J(seq, "calib.yaml")) as f:
    calib = f.read()
sequence_copy("calib_mcreate", files={"calib.yaml": "%YAML:1.0\n---\nT:\n   rows: 3\n   :t dd\n"})
sequence_copy("calib_root_seq", files={"calib.yaml": "%YAML:1.0\n---\n- 1\n- 2\n"})
sequence_copy("calib_empty", files={"calib.yaml": ""})
sequence_copy("calib_no_num_cameras", files={"calib.yaml": calib.replace("num_cameras:", "num_kameras:")})
sequence_copy("calib_width_100000", files={"calib.yaml": calib.replace("image_width: 64", "image_width: 100000")})
sequence_copy("calib_width_10", files={"calib.yaml": calib.replace("image_width: 64", "image_width: 10")})
sequence_copy("calib_K_rows", files={"calib.yaml": calib.replace("K_0: !!opencv-matrix\n   rows: 3", "K_0: !!opencv-matrix\n   rows: 1", 1)
                                     .replace("K_0: !!opencv-matrix\n   rows: 1\n   cols: 3", "K_0: !!opencv-matrix\n   rows: 1\n   cols: 9", 1)})
sequence_copy("calib_one_camera", files={"calib.yaml": calib.replace("num_cameras: 2", "num_cameras: 1")})


def opencv_matrix(name, rows, cols, values):
    return "%s: !!opencv-matrix\n   rows: %d\n   cols: %d\n   dt: d\n   data: [ %s ]\n" % (
        name, rows, cols, ", ".join(repr(float(v)) for v in values))


K = [50, 0, 31.5, 0, 50, 23.5, 0, 0, 1]
D = [0, 0, 0, 0, 0]
intr = "%YAML:1.0\n---\n" + opencv_matrix("M1", 3, 3, K) + opencv_matrix("D1", 1, 5, D) + \
       opencv_matrix("M2", 3, 3, K) + opencv_matrix("D2", 1, 5, D)
extr = "%YAML:1.0\n---\n" + opencv_matrix("R", 3, 3, [1, 0, 0, 0, 1, 0, 0, 0, 1]) + opencv_matrix("T", 3, 1, [-0.1, 0, 0])
stereo = {"intrinsics.yml": intr, "extrinsics.yml": extr}
sequence_copy("calib_depth_scale", files={"calib.yaml": calib + "depth_scale_mm_0: -1.\n"})
sequence_copy("calib_depth_K_alone", files={"calib.yaml": calib + opencv_matrix("depth_K_1", 3, 3, K)})

# --- depth images: the tiny sequence again with --depth --------------------
seq_depth = J(fx, "seq_depth")
run("synth", "--scenario", J(src, "scenarios/piston/scenario.json"), "--out", seq_depth, "--frames", "3", "--size",
    "64x48", "--threads", "1", "--depth")
# depth0/ and depth1/ beside a calib.yaml without their scales.
d = J(fx, "depth_no_scale")
shutil.copytree(seq_depth, d, symlinks=True)
shutil.copy(J(seq, "calib.yaml"), J(d, "calib.yaml"))
os.remove(J(d, "manifest.json"))  # edited: read unmarked
sequence_copy("stereo_valid", drop=["calib.yaml"], files=stereo)
# T in millimetres (a target's square size in mm), read as metres unless --calib-unit mm.
sequence_copy("stereo_T_mm", drop=["calib.yaml"],
              files=dict(stereo, **{"extrinsics.yml": extr.replace(opencv_matrix("T", 3, 1, [-0.1, 0, 0]), opencv_matrix("T", 3, 1, [-100, 0, 0]))}))
sequence_copy("stereo_no_M1", drop=["calib.yaml"], files=dict(stereo, **{"intrinsics.yml": intr.replace("M1:", "X1:")}))
sequence_copy("stereo_R_not_rotation", drop=["calib.yaml"],
              files=dict(stereo, **{"extrinsics.yml": "%YAML:1.0\n---\n" + opencv_matrix("R", 3, 3, [2, 0, 0, 0, 1, 0, 0, 0, 1])
                                    + opencv_matrix("T", 3, 1, [-0.1, 0, 0])}))
sequence_copy("stereo_intr_root_seq", drop=["calib.yaml"], files=dict(stereo, **{"intrinsics.yml": "%YAML:1.0\n---\n- 1\n"}))
sequence_copy("stereo_extr_mcreate", drop=["calib.yaml"],
              files=dict(stereo, **{"extrinsics.yml": "%YAML:1.0\n---\nT:\n   rows: 3\n   :t dd\n"}))
# A recording: stereo_calib files, no scenario.json nor meshes/; its model
# (lctrack-model/1) is the piston's mechanism plus tracker options.
sequence_copy("recording", drop=["calib.yaml", "scenario.json", "meshes"], files=stereo)
model_dir = J(fx, "model")
os.makedirs(model_dir, exist_ok=True)
piston_mechanism = J(src, "scenarios/piston/mechanism.json")
# The mechanism relative to the model file, as a user writes it.
dump(J(model_dir, "recording.json"), {"format": "lctrack-model/1", "mechanism": os.path.relpath(piston_mechanism, model_dir),
                                      "tracker": {"segmentation": {"iterations": 12}, "constraints": "soft"}})
dump(J(model_dir, "typo.json"), {"format": "lctrack-model/1", "mechanism": piston_mechanism,
                                 "tracker": {"segmentaton": {"iterations": 12}}})
dump(J(model_dir, "format_bool.json"), {"format": True, "mechanism": piston_mechanism})
dump(J(model_dir, "bad_option.json"), {"format": "lctrack-model/1", "mechanism": piston_mechanism,
                                       "tracker": {"segmentation": {"iterations": -1}}})
dump(J(model_dir, "version_2.json"), {"format": "lctrack-model/2", "mechanism": piston_mechanism})
dump(J(model_dir, "no_format.json"), {"mechanism": piston_mechanism})
# What a user tries first: a scenario file with the mechanism only.
dump(J(model_dir, "scenario_no_motion.json"), {"format": "lctrack-scenario/1", "name": "rec", "mechanism": piston_mechanism})
sequence_copy("stereo_D_three", drop=["calib.yaml"],
              files=dict(stereo, **{"intrinsics.yml": intr.replace(opencv_matrix("D2", 1, 5, D), opencv_matrix("D2", 1, 3, [0, 0, 0]))}))


# --- images ---------------------------------------------------------------
def png_decode(data):
    """8-bit, non-interlaced PNG -> (width, height, channels, rows of bytes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", chunk)
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = ihdr
    assert depth == 8 and interlace == 0 and ctype in (0, 2, 6)
    ch = {0: 1, 2: 3, 6: 4}[ctype]
    raw, stride, rows, prev = zlib.decompress(idat), w * ch, [], bytearray(w * ch)
    for y in range(h):
        ft, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - ch] if i >= ch else 0
            b, c = prev[i], prev[i - ch] if i >= ch else 0
            if ft == 1: line[i] = (line[i] + a) & 255
            elif ft == 2: line[i] = (line[i] + b) & 255
            elif ft == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif ft == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, ch, rows


def png_encode(w, h, ch, rows):
    ctype = {1: 0, 3: 2, 4: 6}[ch]

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    raw = b"".join(b"\0" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, ctype, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


grey = {}
for cam in ("cam0", "cam1"):
    for name in sorted(os.listdir(J(seq, cam))):
        with open(J(seq, cam, name), "rb") as f:
            w, h, ch, rows = png_decode(f.read())
        # OpenCV writes BGR: grey = 0.299 R + 0.587 G + 0.114 B.
        g = [bytes((29 * r[3 * x] + 150 * r[3 * x + 1] + 77 * r[3 * x + 2]) >> 8 for x in range(w)) for r in rows]
        grey[cam + "/" + name] = png_encode(w, h, 1, g)
sequence_copy("images_grey", files=grey)
w, h, ch, rows = png_decode(open(J(seq, "cam0/000000.png"), "rb").read())
rgba = [b"".join(r[3 * x:3 * x + 3] + b"\xff" for x in range(w)) for r in rows]
sequence_copy("images_rgba", files={"cam0/000000.png": png_encode(w, h, 4, rgba)})
sequence_copy("images_huge_number", files={"cam0/99999999999999999999.png": open(J(seq, "cam0/000000.png"), "rb").read()})
sequence_copy("images_gap", drop=["cam0/000001.png"])
sequence_copy("images_cam1_short", drop=["cam1/000002.png"])
sequence_copy("images_corrupt_first", files={"cam0/000000.png": b"not a PNG at all\n"})
sequence_copy("images_corrupt_later", files={"cam1/000001.png": b"not a PNG at all\n"})
sequence_copy("images_none", drop=["cam0/" + n for n in os.listdir(J(seq, "cam0"))])
w, h, ch, rows = png_decode(open(J(seq, "cam0/000000.png"), "rb").read())
sequence_copy("images_wrong_size", files={"cam0/000000.png": png_encode(w, h - 1, ch, rows[:-1])})


def bmp_encode(w, h, rows):
    """24-bit BMP of PNG RGB rows: a frame in another format, named .png."""
    pad = b"\0" * (-3 * w % 4)
    body = b"".join(b"".join(r[3 * x:3 * x + 3][::-1] for x in range(w)) + pad for r in reversed(rows))
    return (b"BM" + struct.pack("<IHHI", 54 + len(body), 0, 0, 54) +
            struct.pack("<IiiHHIIiiII", 40, w, h, 1, 24, 0, len(body), 2835, 2835, 0, 0) + body)


def png_header_only(w, h, depth=8, ctype=2):
    """A PNG whose IHDR claims w x h pixels, with an empty image body."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, ctype, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(b"")) + chunk(b"IEND", b""))


# Another format behind the .png name (OpenCV would decode it by its signature).
sequence_copy("images_bmp", files={"cam0/000000.png": bmp_encode(w, h, rows)})
# Headers claiming 30000 x 30000 pixels (2.7 GB decoded): refused before decoding,
# with the calibrated size and with a recording's, which frame 0 gives.
sequence_copy("images_huge_header", files={"cam0/000000.png": png_header_only(30000, 30000)})
sequence_copy("stereo_huge_frame", drop=["calib.yaml"], files=dict(stereo, **{"cam0/000000.png": png_header_only(30000, 30000)}))
d = J(fx, "depth_huge_header")
shutil.copytree(seq_depth, d, symlinks=True)
os.remove(J(d, "manifest.json"))  # edited: read unmarked
with open(J(d, "depth0/000000.png"), "wb") as f:
    f.write(png_header_only(30000, 30000, depth=16, ctype=0))

# --- state files (init.json, gt.json) -------------------------------------
init = load(J(seq, "init.json"))
gt = load(J(seq, "gt.json"))
with open(J(seq, "init.json")) as f:
    init_text = f.read()
sequence_copy("init_malformed", files={"init.json": init_text[: len(init_text) // 2]})
sequence_copy("init_deep", files={"init.json": init_text.rstrip()[:-1] + ', "x": ' + nested(1000) + "}\n"})
s = json.loads(json.dumps(init)); s["frames"] = []
sequence_copy("init_no_frames", files={"init.json": json.dumps(s)})
s = json.loads(json.dumps(init)); s["joints"] = s["joints"][:-1]
sequence_copy("init_joints_short", files={"init.json": json.dumps(s)})
s = json.loads(json.dumps(init)); s["format"] = "lctrack-state/0"
sequence_copy("init_format", files={"init.json": json.dumps(s)})
sequence_copy("init_missing", drop=["init.json"])
# The minimal init format (lctrack-init/1): a valid one and its errors.
base = {"matrix": init["frames"][0]["T_world_base"]}
minimal = lambda **extra: json.dumps(dict({"format": "lctrack-init/1", "base": base}, **extra))
sequence_copy("init_minimal", files={"init.json": minimal()})
sequence_copy("init_minimal_unknown_joint", files={"init.json": minimal(joints_deg={"krank": 10})})
sequence_copy("init_minimal_wrong_unit", files={"init.json": minimal(joints_mm={"crank": 10})})
sequence_copy("init_minimal_base_typo", files={"init.json": json.dumps({"format": "lctrack-init/1", "base": {"positon_m": [0, 0, 0]}})})
sequence_copy("init_minimal_no_base", files={"init.json": json.dumps({"format": "lctrack-init/1"})})
sequence_copy("init_minimal_unknown_key", files={"init.json": minimal(joint_deg={"crank": 10})})
s = json.loads(json.dumps(gt)); s["frames"] = s["frames"][:1]
sequence_copy("gt_one_frame", files={"gt.json": json.dumps(s)})
sequence_copy("gt_malformed", files={"gt.json": "{\"format\": "})

# --- track.json for eval ---------------------------------------------------
track = load(J(fx, "track", "track.json"))
with open(J(fx, "track", "track.json")) as f:
    track_text = f.read()
tdir = J(fx, "tracks")
os.makedirs(tdir)
write(J(tdir, "malformed.json"), track_text[: len(track_text) // 3])
write(J(tdir, "deep.json"), track_text.rstrip()[:-1] + ', "x": ' + nested(500) + "}\n")
t = json.loads(json.dumps(track)); t["format"] = "something-else/1"
dump(J(tdir, "format.json"), t)
t = json.loads(json.dumps(track)); t["frames"] = t["frames"][:2]
dump(J(tdir, "two_frames.json"), t)
t = json.loads(json.dumps(track)); t["links"] = t["links"][:-1]
dump(J(tdir, "links_short.json"), t)

# --- incomplete sequences: synth's manifest.json (docs/sequence.md) -----------
manifest = load(J(seq, "manifest.json"))
assert manifest["status"] == "complete", "the fixture sequence's manifest.json is not complete"
sequence_copy("seq_unmarked")
# What a killed synth leaves: the in-progress manifest, frames 0 and 1 only.
m = dict(manifest, status="in_progress", files=[])
sequence_copy("manifest_in_progress", keep_manifest=True, drop=["cam0/000002.png", "cam1/000002.png", "mask0/000002.png"],
              files={"manifest.json": json.dumps(m, indent=1) + "\n"})
sequence_copy("manifest_frame_deleted", keep_manifest=True, drop=["cam1/000001.png"])
sequence_copy("manifest_frame_truncated", keep_manifest=True,
              files={"cam0/000002.png": open(J(seq, "cam0/000002.png"), "rb").read()[:10]})
# Two shards of the same sequence, then the second shard's manifest removed.
seq_shards = J(fx, "seq_shards")
for i in range(2):
    run("synth", "--scenario", J(src, "scenarios/piston/scenario.json"), "--out", seq_shards, "--frames", "3", "--size",
        "64x48", "--threads", "1", "--shard", "%d/2" % i)
d = J(fx, "manifest_shard_missing")
shutil.copytree(seq_shards, d, symlinks=True)
os.remove(J(d, "manifest.shard-1-of-2.json"))

# --- fuzz findings (tests/fuzz): each a regression case ---------------------
# fuzz_calib: "rows:" followed by a no-break space (0xa0) reads as INT_MAX
# rows, and OpenCV allocated 51 GB for K_0 before looking at its data.
sequence_copy("calib_rows_mangled", files={"calib.yaml": calib.encode().replace(b"K_0: !!opencv-matrix\n   rows: 3",
                                                                              b"K_0: !!opencv-matrix\n   rows:\xa03", 1)})
# fuzz_mesh: assimp 5.2's PLY reader crashed (SIGSEGV) on this header, "element" mangled and no end_header.
mesh_scenario("ply_fuzz_crash", "fuzz_crash.ply",
              b"ply\nformat binary_little_endian 1.0\nelem" + b"@" * 53 + b"ent vertex 3\nproperty float x\nproperty float y\n"
              b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_h,eader\n" + bytes(14) + b" A" +
              bytes(14) + b" A\x00\x00\x00\x00\x03\x00\x00\x00\x00\x01\x00\x00\x00\x02\x00\x00\x00")
# fuzz_mesh: assimp 5.2's post-processing aborted the process on a binary PLY face index out of range.
mesh_scenario("ply_binary_face_range", "binary_face_range.ply",
              b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
              b"element face 1\nproperty list uchar int vertex_indices\nend_header\n" + tri + struct.pack("<B3i", 3, 0, 1, 7))
# fuzz_mesh: assimp 5.2's OBJ reader crashed (SIGSEGV) on these 16 bytes (minimised from a 24 kB finding);
# lctrack reads OBJ itself since.
mesh_scenario("obj_assimp_crash", "fuzz_crash.obj", b"mtllib b\x00map_ns\x00")
mesh_scenario("obj_unknown_statement", "unknown.obj", b"v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nfc 1 2 3\n")
mesh_scenario("obj_index_range", "index_range.obj", b"v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nf 1 2 4\n")
# A binary PLY whose last face's list count (255) runs past the end of the file.
mesh_scenario("ply_list_past_end", "list_past_end.ply",
              b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
              b"element face 2\nproperty list uchar int vertex_indices\nend_header\n" + tri + struct.pack("<B3i", 3, 0, 1, 2) +
              struct.pack("<B3i", 255, 0, 1, 2))
mesh_scenario("obj_index_min", "index_min.obj", b"v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nf -9223372036854775808 1 2\n")
mesh_scenario("obj_valid", "tri.obj", b"# a triangle\nv 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nvn 0 0 1\nf -3//1 -2//1 -1//1\n")
# The same within the YAML subset: 999999999 rows are refused before OpenCV allocates them.
sequence_copy("calib_rows_huge", files={"calib.yaml": calib.replace("K_0: !!opencv-matrix\n   rows: 3",
                                                                   "K_0: !!opencv-matrix\n   rows: 999999999", 1)})
# fuzz_calib: OpenCV 4.6's YAML parser loops for ever on these 19 bytes (minimised from the finding).
sequence_copy("calib_opencv_hang", files={"calib.yaml": "%YAML:1.\n s:]\necv-\n"})
sequence_copy("calib_opencv_hang_header_ok", files={"calib.yaml": "%YAML:1.0\n s:]\necv-\n"})

# --- valid OBJ, PLY and STL files: seeds of fuzz_mesh (tests/fuzz) ------------
cube_v = [(x, y, z) for x in (0, 0.01) for y in (0, 0.01) for z in (0, 0.01)]
cube_q = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
cube_t = [t for q in cube_q for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]
write(J(fx, "mesh_seeds", "cube.obj"), "# cube\nmtllib c.mtl\no cube\n" + "".join("v %g %g %g\n" % v for v in cube_v) +
      "vt 0 0\nvn 1 0 0\ns 1\nusemtl m\n" + "".join("f %d/1/1 %d/1/1 %d/1/1 %d/1/1\n" % tuple(i + 1 for i in q) for q in cube_q[:3]) +
      "".join("f %d %d %d %d\n" % tuple(i - 8 for i in q) for q in cube_q[3:]))
write(J(fx, "mesh_seeds", "cube_ascii.ply"), "ply\nformat ascii 1.0\ncomment seed\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n" +
      "".join("%g %g %g\n" % v for v in cube_v) + "".join("4 %d %d %d %d\n" % q for q in cube_q))
write(J(fx, "mesh_seeds", "cube_binary.ply"), b"ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
      b"property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n" +
      b"".join(struct.pack("<3f", *v) for v in cube_v) + b"".join(struct.pack("<B3i", 3, *t) for t in cube_t))
write(J(fx, "mesh_seeds", "cube_ascii.stl"), "solid cube\n" + "".join(
    "facet normal 0 0 0\nouter loop\n" + "".join("vertex %g %g %g\n" % cube_v[i] for i in t) + "endloop\nendfacet\n" for t in cube_t) +
      "endsolid cube\n")
write(J(fx, "mesh_seeds", "cube_binary.stl"), bytes(80) + struct.pack("<I", len(cube_t)) + b"".join(
    struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *cube_v[i]) for i in t) + bytes(2) for t in cube_t))

# --- plain files where directories are expected ---------------------------
write(J(fx, "a_file"), "not a directory\n")
# A plot's name taken by a non-empty directory: its rename must fail.
write(J(fx, "plots_blocked", "joint_angles.png", "keep"), "x\n")
print("fixtures in", fx)
