#!/usr/bin/env python3
"""Writes the seed meshes of the mesh_stl, mesh_ply and mesh_gltf fuzz targets
(tests/fuzz/corpus/) from the shipped hall (scenes/hall/hall.obj): the same
components, in the building frame (metres, z up), as ASCII and binary STL, ASCII
and binary PLY and a glTF 2.0 file with its buffer embedded as a data URI (y up,
as the specification says). Deterministic: running it again writes the same bytes.

    tests/fuzz/make_mesh_seeds.py          (from anywhere)
"""
import base64
import json
import pathlib
import struct

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "fuzz" / "corpus"
# Components written (the first ones of the file keep each seed a few KB).
MAX_OBJECTS = 6


def read_obj(path):
    """[(name, vertices [(x, y, z)], triangles [(i, j, k)] 0-based within the object)]."""
    objects, all_vertices = [], []
    for line in path.read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "o":
            objects.append({"name": parts[1], "vertices": [], "index": {}, "triangles": []})
        elif parts[0] == "v":
            all_vertices.append(tuple(float(p) for p in parts[1:4]))
        elif parts[0] == "f":
            obj = objects[-1]
            tri = []
            for p in parts[1:4]:
                g = int(p.split("/")[0]) - 1
                if g not in obj["index"]:
                    obj["index"][g] = len(obj["vertices"])
                    obj["vertices"].append(all_vertices[g])
                tri.append(obj["index"][g])
            obj["triangles"].append(tuple(tri))
    return [(o["name"], o["vertices"], o["triangles"]) for o in objects if o["triangles"]]


def normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    length = sum(x * x for x in n) ** 0.5 or 1.0
    return [x / length for x in n]


def triangles(objects):
    for _, verts, tris in objects:
        for t in tris:
            yield [verts[i] for i in t]


def write_stl(objects):
    lines = ["solid hall"]
    for a, b, c in triangles(objects):
        lines.append("  facet normal %g %g %g" % tuple(normal(a, b, c)))
        lines.append("    outer loop")
        lines += ["      vertex %g %g %g" % p for p in (a, b, c)]
        lines += ["    endloop", "  endfacet"]
    lines.append("endsolid hall")
    (CORPUS / "mesh_stl" / "hall_ascii.stl").write_text("\n".join(lines) + "\n")
    tris = list(triangles(objects))
    data = bytearray(b"hall (binary STL, waco-twin fuzz seed)".ljust(80, b" "))
    data += struct.pack("<I", len(tris))
    for a, b, c in tris:
        data += struct.pack("<12fH", *normal(a, b, c), *a, *b, *c, 0)
    (CORPUS / "mesh_stl" / "hall_binary.stl").write_bytes(bytes(data))


def merged(objects):
    verts, tris = [], []
    for _, v, t in objects:
        base = len(verts)
        verts += v
        tris += [tuple(base + i for i in tri) for tri in t]
    return verts, tris


def write_ply(objects):
    verts, tris = merged(objects)
    header = ["ply", "format %s 1.0", "comment hall (waco-twin fuzz seed)", "element vertex %d" % len(verts),
              "property float x", "property float y", "property float z", "element face %d" % len(tris),
              "property list uchar int vertex_indices", "end_header"]
    ascii_body = ["%g %g %g" % v for v in verts] + ["3 %d %d %d" % t for t in tris]
    text = "\n".join(header) % "ascii" + "\n" + "\n".join(ascii_body) + "\n"
    (CORPUS / "mesh_ply" / "hall_ascii.ply").write_text(text)
    body = b"".join(struct.pack("<3f", *v) for v in verts) + b"".join(struct.pack("<B3i", 3, *t) for t in tris)
    binary = ("\n".join(header) % "binary_little_endian" + "\n").encode() + body
    (CORPUS / "mesh_ply" / "hall_binary.ply").write_bytes(binary)


def write_gltf(objects):
    buffer, meshes, nodes, views, accessors = bytearray(), [], [], [], []
    for name, verts, tris in objects:
        y_up = [(x, z, -y) for x, y, z in verts]   # building z up -> glTF y up
        pos_offset = len(buffer)
        buffer += b"".join(struct.pack("<3f", *v) for v in y_up)
        idx_offset = len(buffer)
        buffer += b"".join(struct.pack("<3I", *t) for t in tris)
        views += [{"buffer": 0, "byteOffset": pos_offset, "byteLength": idx_offset - pos_offset, "target": 34962},
                  {"buffer": 0, "byteOffset": idx_offset, "byteLength": len(buffer) - idx_offset, "target": 34963}]
        lo = [min(v[i] for v in y_up) for i in range(3)]
        hi = [max(v[i] for v in y_up) for i in range(3)]
        accessors += [{"bufferView": len(views) - 2, "componentType": 5126, "count": len(y_up), "type": "VEC3",
                       "min": lo, "max": hi},
                      {"bufferView": len(views) - 1, "componentType": 5125, "count": 3 * len(tris), "type": "SCALAR"}]
        meshes.append({"name": name, "primitives": [{"attributes": {"POSITION": len(accessors) - 2},
                                                      "indices": len(accessors) - 1}]})
        nodes.append({"name": name, "mesh": len(meshes) - 1})
    doc = {"asset": {"version": "2.0", "generator": "waco-twin tests/fuzz/make_mesh_seeds.py"},
           "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes, "meshes": meshes,
           "accessors": accessors, "bufferViews": views,
           "buffers": [{"byteLength": len(buffer),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(buffer)).decode()}]}
    (CORPUS / "mesh_gltf" / "hall.gltf").write_text(json.dumps(doc, indent=1) + "\n")


def main():
    objects = read_obj(ROOT / "scenes" / "hall" / "hall.obj")[:MAX_OBJECTS]
    write_stl(objects)
    write_ply(objects)
    write_gltf(objects)


if __name__ == "__main__":
    main()
