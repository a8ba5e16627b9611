#!/usr/bin/env python3
"""Writes the Assimp reader's test fixtures into this script's folder (Python 3 stdlib only).

Run it again after editing it; its output is deterministic (byte-identical on every run),
and the fixtures are committed with it. tests/meshing/assimp_test.cpp reads them.

The geometry, in scene coordinates (metres, y up), as box.obj holds it:

  room   a closed 2 x 3 x 4 m box, 6 quads (12 triangles in glTF), every normal facing INTO
         the box (counter-clockwise seen from inside). World bounds: x in [10, 14],
         y in [0, 3], z in [-7, -5]. Area 2 (2*3 + 2*4 + 3*4) = 52 m^2. Material "white".
  panel  a 0.5 x 0.5 m quad at y = 2.875 (just below the 3 m ceiling), facing down (-y),
         centred on the ceiling: x in [11.75, 12.25], z in [-6.25, -5.75]. Area 0.25 m^2.
         Material "lamp".
  total  52.25 m^2; the bounding box of every corner is [10, 0, -7] .. [14, 3, -5].

The node tree (glTF; box.dae has the same tree in its own frame, see below):

  site        translation [10, 0, -5] (m)
  room_node   matrix: +90 deg about y, (x, y, z) -> (z, y, -x); holds mesh "room",
              local box [0, 2] x [0, 3] x [0, 4] m
  panel_node  translation [1, 2.875, 2] (m), scale 2; holds mesh "panel", local quad
              x, z in [-0.125, 0.125] m at y = 0, facing -y

Every number is exact in binary floating point (Assimp stores floats), so box.gltf and
box.glb reproduce box.obj exactly; the rotation is a matrix, not a quaternion, for the
same reason (cos 45 deg is not exact).

Materials: "white" base colour / diffuse 0.7 grey; "lamp" 0.8 grey, emissive [1, 1, 1]
(glTF's emissiveFactor, COLLADA's <emission>: no photometric unit). box.mtl gives the lamp
Ke 100, i.e. what the glTF gives with "emission_scale_lm_m2": 100.

Fixtures:

  box.gltf       glTF 2.0, JSON with the buffer embedded as a base64 data URI.
  box.glb        the same as binary glTF (one JSON chunk and one BIN chunk).
  box.dae        COLLADA 1.4.1 of the same tree in centimetres (<unit meter="0.01">) and
                 z up (<up_axis>Z_UP</up_axis>): a scene point (X, Y, Z) m is written as
                 100 (X, -Z, Y), and each node's <matrix> is the glTF node's transform
                 conjugated the same way. Read with the unit and the up axis applied (z-up to
                 y-up: x' = x, y' = z, z' = -y), it is box.obj again. Its faces are quads
                 (<polylist>), so they exercise the polygon path.
  box.obj        the geometry in scene coordinates, groups "room" and "panel";
  box.mtl        its materials: white Kd 0.7, lamp Kd 0.8 and Ke 100.
  broken.gltf    box.gltf whose POSITION accessor of "room" has count 800 (9600 bytes),
                 past the end of its 96-byte buffer view and the 228-byte buffer.
  malformed.gltf box.gltf with a JSON syntax error: the comma after the "asset" object
                 (line 5) is missing, so a parser stops at the next key, "scene" (line 6,
                 column 8 is its closing quote).
  truncated.glb  the first half of box.glb.
  quad_cm.fbx    ASCII FBX 7.4, UnitScaleFactor 1 (centimetres, FBX's default), y up: one
                 quad of 100 x 200 cm in its z = 0 plane, facing +z, in model "quad" at
                 "Lcl Translation" 300 cm along x. In metres: x in [3, 4], y in [0, 2],
                 z = 0, area 2 m^2. Its material "fbxmat" has DiffuseColor [0.6, 0.5, 0.4]
                 and EmissiveColor [1, 1, 1] x EmissiveFactor 2 (Assimp multiplies them:
                 emissive 2, so 100 lm/m^2 at "emission_scale_lm_m2": 50).
"""

import base64
import json
import pathlib
import struct
from fractions import Fraction

HERE = pathlib.Path(__file__).resolve().parent

# ---------------------------------------------------------------------------------------
# Geometry and node tree (metres, y up). Matrices are 4x4 row-major lists, for column
# vectors (p' = M p), in exact rational arithmetic.


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def apply(m, p):
    v = [Fraction(p[0]), Fraction(p[1]), Fraction(p[2]), Fraction(1)]
    return tuple(sum(m[i][k] * v[k] for k in range(4)) for i in range(3))


def translation(t):
    return [[1, 0, 0, Fraction(t[0])], [0, 1, 0, Fraction(t[1])], [0, 0, 1, Fraction(t[2])], [0, 0, 0, 1]]


def scaling(s):
    s = Fraction(s)
    return [[s, 0, 0, 0], [0, s, 0, 0], [0, 0, s, 0], [0, 0, 0, 1]]


# +90 degrees about y: (x, y, z) -> (z, y, -x).
ROT_Y90 = [[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]]

SITE_T = (10, 0, -5)
PANEL_T = (1, Fraction(23, 8), 2)  # 2.875 m: 0.125 m below the ceiling
PANEL_S = 2

M_SITE = translation(SITE_T)
M_ROOM = ROT_Y90
M_PANEL = mat_mul(translation(PANEL_T), scaling(PANEL_S))

ROOM_SIZE = (2, 3, 4)  # m, local x, y, z
# Corner i of the local box: x bit 1, y bit 2, z bit 4.
ROOM_LOCAL = [
    (ROOM_SIZE[0] * (i & 1), ROOM_SIZE[1] * ((i >> 1) & 1), ROOM_SIZE[2] * ((i >> 2) & 1)) for i in range(8)
]


def room_quads():
    """The 6 faces of the box as corner indices, counter-clockwise seen from inside."""
    centre = [Fraction(s, 2) for s in ROOM_SIZE]
    quads = []
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        for side in (0, 1):
            cyc = [(0, 0), (1, 0), (1, 1), (0, 1)]
            q = [(side << axis) | (cu << u) | (cv << v) for cu, cv in cyc]
            p = [ROOM_LOCAL[i] for i in q]
            e1 = [p[1][k] - p[0][k] for k in range(3)]
            e2 = [p[2][k] - p[0][k] for k in range(3)]
            n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]]
            inward = [centre[k] - p[0][k] for k in range(3)]
            if sum(n[k] * inward[k] for k in range(3)) < 0:
                q.reverse()
            quads.append(q)
    return quads


ROOM_QUADS = room_quads()
H = Fraction(1, 8)  # half the panel's local side (m)
# Local panel, facing -y: x then z is counter-clockwise seen from below.
PANEL_LOCAL = [(-H, 0, -H), (H, 0, -H), (H, 0, H), (-H, 0, H)]
PANEL_QUAD = [0, 1, 2, 3]


def fmt(x):
    """A number as the shortest exact decimal (every value here is a dyadic rational)."""
    f = float(x)
    assert Fraction(f) == Fraction(x), x
    return repr(f) if f != int(f) else str(int(f))


# ---------------------------------------------------------------------------------------
# glTF


def triangles(quads):
    return [t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]


def gltf_document():
    """The glTF JSON (without buffer uri) and its binary buffer."""
    room_pos = b"".join(struct.pack("<3f", *map(float, p)) for p in ROOM_LOCAL)
    panel_pos = b"".join(struct.pack("<3f", *map(float, p)) for p in PANEL_LOCAL)
    room_idx = b"".join(struct.pack("<3H", *t) for t in triangles(ROOM_QUADS))
    panel_idx = b"".join(struct.pack("<3H", *t) for t in triangles([PANEL_QUAD]))
    views, blob = [], b""
    for data, target in ((room_pos, 34962), (panel_pos, 34962), (room_idx, 34963), (panel_idx, 34963)):
        assert len(blob) % 4 == 0
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob += data
    blob += b"\0" * (-len(blob) % 4)

    def bounds(pts):
        return ([float(min(p[k] for p in pts)) for k in range(3)], [float(max(p[k] for p in pts)) for k in range(3)])

    rmin, rmax = bounds(ROOM_LOCAL)
    pmin, pmax = bounds(PANEL_LOCAL)
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": rmin, "max": rmax},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3", "min": pmin, "max": pmax},
        {"bufferView": 2, "componentType": 5123, "count": 36, "type": "SCALAR"},
        {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
    ]
    # glTF matrices are column-major.
    room_matrix = [float(M_ROOM[r][c]) for c in range(4) for r in range(4)]
    doc = {
        "asset": {"version": "2.0", "generator": "lightwell tests/meshing/assimp/make_fixtures.py"},
        "scene": 0,
        "scenes": [{"name": "scene", "nodes": [0]}],
        "nodes": [
            {"name": "site", "translation": [float(x) for x in SITE_T], "children": [1]},
            {"name": "room_node", "matrix": room_matrix, "mesh": 0, "children": [2]},
            {"name": "panel_node", "translation": [float(x) for x in PANEL_T], "scale": [float(PANEL_S)] * 3, "mesh": 1},
        ],
        "meshes": [
            {"name": "room", "primitives": [{"attributes": {"POSITION": 0}, "indices": 2, "material": 0, "mode": 4}]},
            {"name": "panel", "primitives": [{"attributes": {"POSITION": 1}, "indices": 3, "material": 1, "mode": 4}]},
        ],
        "materials": [
            {"name": "white",
             "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}},
            {"name": "lamp",
             "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
             "emissiveFactor": [1.0, 1.0, 1.0]},
        ],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    return doc, blob


def gltf_text(doc):
    return json.dumps(doc, indent=1) + "\n"


def write_gltf_files():
    doc, blob = gltf_document()
    embedded = json.loads(json.dumps(doc))
    embedded["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode("ascii")
    (HERE / "box.gltf").write_text(gltf_text(embedded), encoding="utf-8")

    # Binary glTF: 12-byte header, a JSON chunk padded with spaces, a BIN chunk padded with 0.
    js = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    js += b" " * (-len(js) % 4)
    body = struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(blob), b"BIN\0") + blob
    glb = struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body
    (HERE / "box.glb").write_bytes(glb)
    # The first half of it: the BIN chunk (and part of the JSON) is cut off.
    (HERE / "truncated.glb").write_bytes(glb[: len(glb) // 2])

    broken = json.loads(json.dumps(embedded))
    broken["accessors"][0]["count"] = 800  # 800 * 12 bytes, from a 96-byte view
    (HERE / "broken.gltf").write_text(gltf_text(broken), encoding="utf-8")

    text = gltf_text(embedded)
    marker = '"generator": "lightwell tests/meshing/assimp/make_fixtures.py"\n },\n'
    assert text.count(marker) == 1
    malformed = text.replace(marker, marker.replace("},", "}"))  # drops the comma after "asset"
    (HERE / "malformed.gltf").write_text(malformed, encoding="utf-8")


# ---------------------------------------------------------------------------------------
# OBJ + MTL, in scene coordinates


def world_room():
    m = mat_mul(M_SITE, M_ROOM)
    return [apply(m, p) for p in ROOM_LOCAL]


def world_panel():
    m = mat_mul(mat_mul(M_SITE, M_ROOM), M_PANEL)
    return [apply(m, p) for p in PANEL_LOCAL]


def write_obj():
    lines = ["# The Assimp fixtures' geometry in scene coordinates (m, y up); see make_fixtures.py.",
             "mtllib box.mtl"]
    for p in world_room() + world_panel():
        lines.append("v " + " ".join(fmt(x) for x in p))
    lines += ["g room", "usemtl white"]
    for q in ROOM_QUADS:
        lines.append("f " + " ".join(str(i + 1) for i in q))
    lines += ["g panel", "usemtl lamp", "f " + " ".join(str(8 + i + 1) for i in PANEL_QUAD)]
    (HERE / "box.obj").write_text("\n".join(lines) + "\n", encoding="utf-8")
    mtl = ["# Materials of box.obj; the lamp's Ke is the glTF's emissive 1 at emission_scale_lm_m2 100.",
           "newmtl white", "Kd 0.7 0.7 0.7", "",
           "newmtl lamp", "Kd 0.8 0.8 0.8", "Ke 100 100 100"]
    (HERE / "box.mtl").write_text("\n".join(mtl) + "\n", encoding="utf-8")


# ---------------------------------------------------------------------------------------
# COLLADA, in centimetres and z up

# Scene (m, y up) to file (cm, z up): (X, Y, Z) -> 100 (X, -Z, Y).
A = [[100, 0, 0, 0], [0, 0, -100, 0], [0, 100, 0, 0], [0, 0, 0, 1]]
A_INV = [[Fraction(1, 100), 0, 0, 0], [0, 0, Fraction(1, 100), 0], [0, Fraction(-1, 100), 0, 0], [0, 0, 0, 1]]
assert mat_mul(A, A_INV) == [[int(i == j) for j in range(4)] for i in range(4)]


def to_file_frame(m):
    return mat_mul(mat_mul(A, m), A_INV)


def dae_matrix(m):
    # COLLADA <matrix> is row-major, for column vectors.
    return " ".join(fmt(m[r][c]) for r in range(4) for c in range(4))


def dae_mesh(gid, name, material, points, quads):
    pts = [apply(A, p) for p in points]
    floats = " ".join(fmt(x) for p in pts for x in p)
    return f"""    <geometry id="{gid}" name="{name}">
      <mesh>
        <source id="{gid}-positions">
          <float_array id="{gid}-positions-array" count="{3 * len(pts)}">{floats}</float_array>
          <technique_common>
            <accessor source="#{gid}-positions-array" count="{len(pts)}" stride="3">
              <param name="X" type="float"/>
              <param name="Y" type="float"/>
              <param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="{gid}-vertices">
          <input semantic="POSITION" source="#{gid}-positions"/>
        </vertices>
        <polylist material="{material}-symbol" count="{len(quads)}">
          <input semantic="VERTEX" source="#{gid}-vertices" offset="0"/>
          <vcount>{" ".join("4" for _ in quads)}</vcount>
          <p>{" ".join(str(i) for q in quads for i in q)}</p>
        </polylist>
      </mesh>
    </geometry>
"""


def dae_effect(name, diffuse, emission):
    return f"""    <effect id="{name}-effect">
      <profile_COMMON>
        <technique sid="common">
          <lambert>
            <emission><color sid="emission">{emission} {emission} {emission} 1</color></emission>
            <diffuse><color sid="diffuse">{diffuse} {diffuse} {diffuse} 1</color></diffuse>
          </lambert>
        </technique>
      </profile_COMMON>
    </effect>
"""


def bind(material):
    return f"""<bind_material><technique_common><instance_material symbol="{material}-symbol" target="#{material}"/></technique_common></bind_material>"""


def write_dae():
    text = f"""<?xml version="1.0" encoding="utf-8"?>
<!-- The Assimp fixtures' geometry in centimetres, z up; see make_fixtures.py. -->
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset>
    <contributor><authoring_tool>lightwell tests/meshing/assimp/make_fixtures.py</authoring_tool></contributor>
    <created>2024-01-01T00:00:00Z</created>
    <modified>2024-01-01T00:00:00Z</modified>
    <unit name="centimeter" meter="0.01"/>
    <up_axis>Z_UP</up_axis>
  </asset>
  <library_effects>
{dae_effect("white", "0.7", "0")}{dae_effect("lamp", "0.8", "1")}  </library_effects>
  <library_materials>
    <material id="white" name="white"><instance_effect url="#white-effect"/></material>
    <material id="lamp" name="lamp"><instance_effect url="#lamp-effect"/></material>
  </library_materials>
  <library_geometries>
{dae_mesh("room-mesh", "room", "white", ROOM_LOCAL, ROOM_QUADS)}{dae_mesh("panel-mesh", "panel", "lamp", PANEL_LOCAL, [PANEL_QUAD])}  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene" name="scene">
      <node id="site" name="site" type="NODE">
        <matrix sid="transform">{dae_matrix(to_file_frame(M_SITE))}</matrix>
        <node id="room_node" name="room_node" type="NODE">
          <matrix sid="transform">{dae_matrix(to_file_frame(M_ROOM))}</matrix>
          <instance_geometry url="#room-mesh" name="room">{bind("white")}</instance_geometry>
          <node id="panel_node" name="panel_node" type="NODE">
            <matrix sid="transform">{dae_matrix(to_file_frame(M_PANEL))}</matrix>
            <instance_geometry url="#panel-mesh" name="panel">{bind("lamp")}</instance_geometry>
          </node>
        </node>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene>
    <instance_visual_scene url="#scene"/>
  </scene>
</COLLADA>
"""
    (HERE / "box.dae").write_text(text, encoding="utf-8")


# ---------------------------------------------------------------------------------------
# FBX (ASCII), in centimetres

FBX = """; FBX 7.4.0 project file
; lightwell tests/meshing/assimp/make_fixtures.py: a 100 x 200 cm quad at x = 300 cm.
FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 7400
	Creator: "lightwell make_fixtures.py"
}
GlobalSettings:  {
	Version: 1000
	Properties70:  {
		P: "UpAxis", "int", "Integer", "",1
		P: "UpAxisSign", "int", "Integer", "",1
		P: "FrontAxis", "int", "Integer", "",2
		P: "FrontAxisSign", "int", "Integer", "",1
		P: "CoordAxis", "int", "Integer", "",0
		P: "CoordAxisSign", "int", "Integer", "",1
		P: "UnitScaleFactor", "double", "Number", "",1
	}
}
Objects:  {
	Geometry: 1000, "Geometry::quad", "Mesh" {
		Vertices: *12 {
			a: 0,0,0,100,0,0,100,200,0,0,200,0
		}
		PolygonVertexIndex: *4 {
			a: 0,1,2,-4
		}
		LayerElementMaterial: 0 {
			Version: 101
			Name: ""
			MappingInformationType: "AllSame"
			ReferenceInformationType: "IndexToDirect"
			Materials: *1 {
				a: 0
			}
		}
		Layer: 0 {
			Version: 100
			LayerElement:  {
				Type: "LayerElementMaterial"
				TypedIndex: 0
			}
		}
	}
	Model: 2000, "Model::quad", "Mesh" {
		Version: 232
		Properties70:  {
			P: "Lcl Translation", "Lcl Translation", "", "A",300,0,0
		}
	}
	Material: 3000, "Material::fbxmat", "" {
		Version: 102
		ShadingModel: "phong"
		Properties70:  {
			P: "DiffuseColor", "Color", "", "A",0.6,0.5,0.4
			P: "EmissiveColor", "Color", "", "A",1,1,1
			P: "EmissiveFactor", "Number", "", "A",2
		}
	}
}
Connections:  {
	C: "OO",2000,0
	C: "OO",1000,2000
	C: "OO",3000,2000
}
"""


def write_fbx():
    (HERE / "quad_cm.fbx").write_text(FBX, encoding="utf-8")


def check():
    """The docstring's numbers, from the geometry itself."""
    room, panel = world_room(), world_panel()
    pts = room + panel
    assert [min(p[k] for p in pts) for k in range(3)] == [10, 0, -7]
    assert [max(p[k] for p in pts) for k in range(3)] == [14, 3, -5]
    assert sorted({p[1] for p in panel}) == [Fraction(23, 8)]
    assert [min(p[0] for p in panel), max(p[0] for p in panel)] == [Fraction(47, 4), Fraction(49, 4)]
    assert [min(p[2] for p in panel), max(p[2] for p in panel)] == [Fraction(-25, 4), Fraction(-23, 4)]
    # Panel normal -y: (p1 - p0) x (p2 - p0).
    e1 = [panel[1][k] - panel[0][k] for k in range(3)]
    e2 = [panel[2][k] - panel[0][k] for k in range(3)]
    assert e1[2] * e2[0] - e1[0] * e2[2] < 0


def main():
    check()
    write_gltf_files()
    write_obj()
    write_dae()
    write_fbx()


if __name__ == "__main__":
    main()
