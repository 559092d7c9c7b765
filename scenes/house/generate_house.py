#!/usr/bin/env python3
"""Writes scenes/house/house.ifc: a two-storey house in IFC 2x3, the way a
commercial BIM tool exports one (millimetres, mapped window and door types,
openings voiding walls and filled by doors and windows, a roof aggregating its
slab, a stair aggregating its flight, zero-thickness panes and panels, UTF-8
names encoded with STEP's \\X2\\ escapes, spaces, furniture, a railing and a
ceiling covering). Geometry and layout: docs/scenes.md ("scenes/house").

Usage: generate_house.py [out.ifc]   (default: house.ifc next to this script)
"""
import os
import sys

MM = 1000.0   # the file's length unit is the millimetre


def step_string(text):
    """A STEP string literal; non-ASCII characters as \\X2\\hhhh\\X0\\ (UTF-16)."""
    out = []
    for ch in text:
        if ch == "'":
            out.append("''")
        elif ch == "\\":
            out.append("\\\\")
        elif ord(ch) < 128:
            out.append(ch)
        else:
            units = ch.encode("utf-16-be")
            out.append("\\X2\\" + units.hex().upper() + "\\X0\\")
    return "'" + "".join(out) + "'"


class Ref(str):
    pass


def fmt(v):
    if v is None:
        return "$"
    if isinstance(v, Ref):
        return v
    if isinstance(v, bool):
        return ".T." if v else ".F."
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        s = repr(v)
        if "e" in s or "E" in s:   # STEP reals always have a decimal point: 1.E-05
            mant, exp = s.upper().split("E")
            return (mant if "." in mant else mant + ".") + "E" + exp
        return s if "." in s else s + "."
    if isinstance(v, str):
        if v.startswith(".") and v.endswith(".") and len(v) > 2:
            return v   # an enumeration
        return step_string(v)
    if isinstance(v, (list, tuple)):
        return "(" + ",".join(fmt(x) for x in v) + ")"
    raise TypeError(v)


class Writer:
    def __init__(self):
        self.lines = []
        self.n = 0
        self.guid_n = 0

    def add(self, entity, *args):
        self.n += 1
        self.lines.append("#%d=%s(%s);" % (self.n, entity, ",".join(fmt(a) for a in args)))
        return Ref("#%d" % self.n)

    def comment(self, text):
        self.lines.append("/* %s */" % text)

    def guid(self):
        """A deterministic, unique 22-character IFC GlobalId (IFC's base-64 alphabet)."""
        chars = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_$"
        self.guid_n += 1
        v, s = self.guid_n, ""
        for _ in range(8):
            s = chars[v % 64] + s
            v //= 64
        return "1Haus0waco0twin" [:14] + s


class House:
    def __init__(self):
        w = self.w = Writer()
        self.person = w.add("IFCPERSON", None, "Architekt", None, None, None, None, None, None)
        org = w.add("IFCORGANIZATION", None, "waco-twin", None, None, None)
        po = w.add("IFCPERSONANDORGANIZATION", self.person, org, None)
        app = w.add("IFCAPPLICATION", org, "1.0", "waco-twin house writer", "waco")
        self.oh = w.add("IFCOWNERHISTORY", po, app, None, ".ADDED.", None, None, None, 1700000000)
        mm = w.add("IFCSIUNIT", Ref("*"), ".LENGTHUNIT.", ".MILLI.", ".METRE.")
        rad = w.add("IFCSIUNIT", Ref("*"), ".PLANEANGLEUNIT.", None, ".RADIAN.")
        units = w.add("IFCUNITASSIGNMENT", [mm, rad])
        self.origin = self.point(0, 0, 0)
        self.z = w.add("IFCDIRECTION", (0.0, 0.0, 1.0))
        self.x = w.add("IFCDIRECTION", (1.0, 0.0, 0.0))
        self.world = w.add("IFCAXIS2PLACEMENT3D", self.origin, self.z, self.x)
        self.ctx = w.add("IFCGEOMETRICREPRESENTATIONCONTEXT", None, "Model", 3, 1.0e-5, self.world, None)
        self.project = w.add("IFCPROJECT", w.guid(), self.oh, "Haus am Hang", None, None, None, None, [self.ctx], units)
        self.site_pl = w.add("IFCLOCALPLACEMENT", None, self.world)
        site = w.add("IFCSITE", w.guid(), self.oh, "Gelände", None, None, self.site_pl, None, None, ".ELEMENT.",
                     None, None, None, None, None)
        self.bldg_pl = w.add("IFCLOCALPLACEMENT", self.site_pl, self.world)
        bldg = w.add("IFCBUILDING", w.guid(), self.oh, "Einfamilienhaus", None, None, self.bldg_pl, None, None,
                     ".ELEMENT.", None, None, None)
        w.add("IFCRELAGGREGATES", w.guid(), self.oh, None, None, self.project, [site])
        w.add("IFCRELAGGREGATES", w.guid(), self.oh, None, None, site, [bldg])
        self.storeys = []
        for name, elev in (("Erdgeschoss", 0.0), ("Obergeschoss", 3000.0)):
            pl = w.add("IFCLOCALPLACEMENT", self.bldg_pl, self.placement(0, 0, elev))
            s = w.add("IFCBUILDINGSTOREY", w.guid(), self.oh, name, None, None, pl, None, None, ".ELEMENT.", elev)
            self.storeys.append((s, pl, []))
        w.add("IFCRELAGGREGATES", w.guid(), self.oh, None, None, bldg, [s for s, _, _ in self.storeys])

    # -- geometry helpers (millimetres) ---------------------------------------
    def point(self, *c):
        return self.w.add("IFCCARTESIANPOINT", tuple(float(v) for v in c))

    def placement(self, x, y, z, axis=None, ref=None):
        a = self.z if axis is None else self.w.add("IFCDIRECTION", tuple(float(v) for v in axis))
        r = self.x if ref is None else self.w.add("IFCDIRECTION", tuple(float(v) for v in ref))
        return self.w.add("IFCAXIS2PLACEMENT3D", self.point(x, y, z), a, r)

    def box_solid(self, x0, y0, z0, x1, y1, z1):
        """An extruded rectangle from (x0, y0, z0) to (x1, y1, z1) in the local frame."""
        w = self.w
        c = w.add("IFCAXIS2PLACEMENT2D", self.point(0.5 * (x0 + x1), 0.5 * (y0 + y1)), None)
        prof = w.add("IFCRECTANGLEPROFILEDEF", ".AREA.", None, c, float(x1 - x0), float(y1 - y0))
        return w.add("IFCEXTRUDEDAREASOLID", prof, self.placement(0, 0, z0), self.z, float(z1 - z0))

    def polygon_solid(self, pts, z0, z1):
        """An extruded closed polyline (x, y) from z0 to z1."""
        w = self.w
        poly = w.add("IFCPOLYLINE", [self.point(x, y) for x, y in list(pts) + [pts[0]]])
        prof = w.add("IFCARBITRARYCLOSEDPROFILEDEF", ".AREA.", None, poly)
        return w.add("IFCEXTRUDEDAREASOLID", prof, self.placement(0, 0, z0), self.z, float(z1 - z0))

    def flat_face(self, corners):
        """A zero-thickness planar face (a pane, a panel) as a face-based surface model."""
        w = self.w
        loop = w.add("IFCPOLYLOOP", [self.point(*c) for c in corners])
        bound = w.add("IFCFACEOUTERBOUND", loop, True)
        face = w.add("IFCFACE", [bound])
        fs = w.add("IFCCONNECTEDFACESET", [face])
        return w.add("IFCFACEBASEDSURFACEMODEL", [fs])

    def shape(self, items, kind="SweptSolid"):
        rep = self.w.add("IFCSHAPEREPRESENTATION", self.ctx, "Body", kind, items)
        return self.w.add("IFCPRODUCTDEFINITIONSHAPE", None, None, [rep])

    def mapped(self, rmap, x, y, z, rot90=False):
        """A product shape that places a representation map (a type's geometry)."""
        w = self.w
        ax1 = w.add("IFCDIRECTION", (0.0, 1.0, 0.0) if rot90 else (1.0, 0.0, 0.0))
        ax2 = w.add("IFCDIRECTION", (-1.0, 0.0, 0.0) if rot90 else (0.0, 1.0, 0.0))
        op = w.add("IFCCARTESIANTRANSFORMATIONOPERATOR3D", ax1, ax2, self.point(x, y, z), 1.0, self.z)
        item = w.add("IFCMAPPEDITEM", rmap, op)
        rep = w.add("IFCSHAPEREPRESENTATION", self.ctx, "Body", "MappedRepresentation", [item])
        return w.add("IFCPRODUCTDEFINITIONSHAPE", None, None, [rep])

    def rep_map(self, items, kind="SweptSolid"):
        rep = self.w.add("IFCSHAPEREPRESENTATION", self.ctx, "Body", kind, items)
        return self.w.add("IFCREPRESENTATIONMAP", self.world, rep)

    # -- products -------------------------------------------------------------
    def product(self, entity, storey, name, shape, extra=(), placement=None):
        s, spl, members = self.storeys[storey]
        pl = placement or self.w.add("IFCLOCALPLACEMENT", spl, self.world)
        p = self.w.add(entity, self.w.guid(), self.oh, name, None, None, pl, shape, None, *extra)
        members.append(p)
        return p, pl

    def opening(self, host, host_pl, x0, y0, z0, x1, y1, z1):
        """An IfcOpeningElement voiding `host` (coordinates in the host's storey frame)."""
        w = self.w
        pl = w.add("IFCLOCALPLACEMENT", host_pl, self.world)
        o = w.add("IFCOPENINGELEMENT", w.guid(), self.oh, "Öffnung", None, None, pl,
                  self.shape([self.box_solid(x0, y0, z0, x1, y1, z1)]), None)
        w.add("IFCRELVOIDSELEMENT", w.guid(), self.oh, None, None, host, o)
        return o

    def fill(self, opening, element):
        self.w.add("IFCRELFILLSELEMENT", self.w.guid(), self.oh, None, None, opening, element)

    def finish(self):
        w = self.w
        for s, _, members in self.storeys:
            w.add("IFCRELCONTAINEDINSPATIALSTRUCTURE", w.guid(), self.oh, None, None, members, s)
        head = ["ISO-10303-21;", "HEADER;",
                "FILE_DESCRIPTION(('ViewDefinition [CoordinationView_V2.0]'),'2;1');",
                "FILE_NAME('house.ifc','2026-12-22T00:00:00',('waco-twin'),('waco-twin'),"
                "'generate_house.py','waco-twin scenes/house','');",
                "FILE_SCHEMA(('IFC2X3'));", "ENDSEC;", "DATA;"]
        return "\n".join(head + w.lines + ["ENDSEC;", "END-ISO-10303-21;", ""])


# Layout in millimetres; the building's interior is [0, 12000] x [0, 8000].
T_OUT, T_IN = 300.0, 200.0
H_STOREY, T_SLAB = 2800.0, 200.0
L, W = 12000.0, 8000.0
DOOR_MAIN = (3200.0, 4800.0)   # y-range of the double door in the partition (1.60 m)
DOOR_BATH = (10000.0, 10800.0)  # x-range of the bathroom door (0.80 m)
STAIR = (1000.0, 4500.0, 7000.0, 8000.0)   # x0, x1, y0, y1 of the stair (and the slab's hole)


def outer_walls(h, storey, top):
    walls = []
    specs = [("Außenwand Süd", (-T_OUT, -T_OUT, L + T_OUT, 0.0)),
             ("Außenwand Nord", (-T_OUT, W, L + T_OUT, W + T_OUT)),
             ("Außenwand West", (-T_OUT, 0.0, 0.0, W)),
             ("Außenwand Ost", (L, 0.0, L + T_OUT, W))]
    for name, (x0, y0, x1, y1) in specs:
        p, pl = h.product("IFCWALLSTANDARDCASE", storey, name, h.shape([h.box_solid(x0, y0, 0.0, x1, y1, top)]))
        walls.append((name, p, pl))
    return walls


def window_type(h):
    """A window type: a 1.2 m x 1.2 m frame of four bars and a zero-thickness pane."""
    bars = [h.box_solid(0, 0, 0, 1200, 70, 70), h.box_solid(0, 0, 1130, 1200, 70, 1200),
            h.box_solid(0, 0, 70, 70, 70, 1130), h.box_solid(1130, 0, 70, 1200, 70, 1130)]
    pane = h.flat_face([(70, 35, 70), (1130, 35, 70), (1130, 35, 1130), (70, 35, 1130)])
    return h.rep_map(bars + [pane], "Brep")


def add_window(h, storey, wall, x, name, rmap):
    """A window in a south/north wall at x (mm) from the west, sill at 900 mm."""
    y0 = -T_OUT if wall[0].endswith("Süd") else W
    o = h.opening(wall[1], wall[2], x, y0, 900.0, x + 1200.0, y0 + T_OUT, 2100.0)
    shape = h.mapped(rmap, x, y0 + 0.5 * T_OUT - 35.0, 900.0)
    p, _ = h.product("IFCWINDOW", storey, name, shape, (1200.0, 1200.0))
    h.fill(o, p)


def add_door(h, storey, name, host, host_pl, box, width, leaf_rmap_args):
    """A door: its opening in the host wall and a mapped door leaf filling it."""
    x0, y0, x1, y1 = box
    o = h.opening(host, host_pl, x0, y0, 0.0, x1, y1, 2100.0)
    rmap, origin, rot90 = leaf_rmap_args
    p, _ = h.product("IFCDOOR", storey, name, h.mapped(rmap, *origin, rot90=rot90), (2100.0, width))
    h.fill(o, p)


def ground_floor(h):
    w = h.w
    w.comment("Erdgeschoss: slab, outer walls, partition with the kitchen door, bathroom")
    h.product("IFCSLAB", 0, "Bodenplatte", h.shape([h.box_solid(-T_OUT, -T_OUT, -250.0, L + T_OUT, W + T_OUT, 0.0)]),
              (".BASESLAB.",))
    walls = outer_walls(h, 0, H_STOREY)
    part, part_pl = h.product("IFCWALLSTANDARDCASE", 0, "Innenwand Küche",
                              h.shape([h.box_solid(5900.0, 0.0, 0.0, 6100.0, W, H_STOREY)]))
    bath_s, bath_s_pl = h.product("IFCWALLSTANDARDCASE", 0, "Wand Bad Süd",
                                  h.shape([h.box_solid(9000.0, 5400.0, 0.0, L, 5550.0, H_STOREY)]))
    h.product("IFCWALLSTANDARDCASE", 0, "Wand Bad West",
              h.shape([h.box_solid(8850.0, 5400.0, 0.0, 9000.0, W, H_STOREY)]))
    # Door leaves: one type, 40 mm thick, placed by mapped items (as BIM tools export them).
    # The kitchen's double door: two 0.8 m leaves of one door product.
    leaves = h.rep_map([h.box_solid(0, -20.0, 0, 795.0, 20.0, 2090.0), h.box_solid(805.0, -20.0, 0, 1600.0, 20.0, 2090.0)])
    add_door(h, 0, "Tür Küche", part, part_pl, (5900.0, DOOR_MAIN[0], 6100.0, DOOR_MAIN[1]), 1600.0,
             (leaves, (6000.0, DOOR_MAIN[0], 0.0), True))
    bath_leaf = h.rep_map([h.box_solid(0, -20.0, 0, 800.0, 20.0, 2090.0)])
    add_door(h, 0, "Tür Bad", bath_s, bath_s_pl, (DOOR_BATH[0], 5400.0, DOOR_BATH[1], 5550.0), 800.0,
             (bath_leaf, (DOOR_BATH[0], 5475.0, 0.0), False))
    types = window_type(h)
    walls_by_name = {name: (name, p, pl) for name, p, pl in walls}
    add_window(h, 0, walls_by_name["Außenwand Süd"], 2000.0, "Fenster Wohnen", types)
    add_window(h, 0, walls_by_name["Außenwand Süd"], 8500.0, "Fenster Küche", types)
    add_window(h, 0, walls_by_name["Außenwand Nord"], 10200.0, "Fenster Bad", types)
    # The shower panel: a zero-thickness glass plate in the bathroom.
    h.product("IFCPLATE", 0, "Duschwand",
              h.shape([h.flat_face([(11000.0, 6500.0, 0.0), (11000.0, 8000.0, 0.0), (11000.0, 8000.0, 2000.0),
                                    (11000.0, 6500.0, 2000.0)])], "SurfaceModel"))
    h.product("IFCFURNISHINGELEMENT", 0, "Esstisch", h.shape([h.box_solid(1700.0, 800.0, 0.0, 3300.0, 1700.0, 750.0)]))
    h.product("IFCFURNISHINGELEMENT", 0, "Sofa", h.shape([h.box_solid(8500.0, 300.0, 0.0, 10500.0, 1200.0, 800.0)]))
    h.product("IFCCOVERING", 0, "Gipskartondecke",
              h.shape([h.box_solid(6100.0, 0.0, H_STOREY - 12.5, L, 5400.0, H_STOREY)]), (".CEILING.",))
    stair(h)
    for name, x0, y0, x1, y1 in (("Wohnen", 0, 0, 5900, W), ("Küche", 6100, 0, L, 5400), ("Bad", 9000, 5550, L, W)):
        h.product("IFCSPACE", 0, name, h.shape([h.box_solid(x0, y0, 0.0, x1, y1, H_STOREY)]),
                  (".ELEMENT.", ".INTERNAL.", None))


def stair(h):
    """A straight flight along the north wall of the living room, up to the upper floor."""
    x0, x1, y0, y1 = STAIR
    n = 16
    rise, run = (H_STOREY + T_SLAB) / n, (x1 - x0) / n
    pts = [(0.0, 0.0)]
    for i in range(n):
        pts += [(i * run, (i + 1) * rise), ((i + 1) * run, (i + 1) * rise)]
    pts += [(n * run, (n - 2) * rise), (2 * run, 0.0)]
    w = h.w
    poly = w.add("IFCPOLYLINE", [h.point(x, y) for x, y in pts + [pts[0]]])
    prof = w.add("IFCARBITRARYCLOSEDPROFILEDEF", ".AREA.", None, poly)
    # Profile in the vertical x-z plane: local z = -y (extrusion), local x = x, local y = z.
    pos = h.placement(x0, y1, 0.0, axis=(0.0, -1.0, 0.0), ref=(1.0, 0.0, 0.0))
    solid = w.add("IFCEXTRUDEDAREASOLID", prof, pos, h.z, float(y1 - y0))
    s, spl, members = h.storeys[0]
    stair_pl = w.add("IFCLOCALPLACEMENT", spl, h.world)
    st = w.add("IFCSTAIR", w.guid(), h.oh, "Treppe", None, None, stair_pl, None, None, ".STRAIGHT_RUN_STAIR.")
    members.append(st)
    flight_pl = w.add("IFCLOCALPLACEMENT", stair_pl, h.world)
    fl = w.add("IFCSTAIRFLIGHT", w.guid(), h.oh, "Treppenlauf", None, None, flight_pl, h.shape([solid]), None,
               n, n, rise, run)
    w.add("IFCRELAGGREGATES", w.guid(), h.oh, None, None, st, [fl])


def upper_floor(h):
    w = h.w
    w.comment("Obergeschoss: slab with the stair hole, outer walls, railing, flat roof")
    x0, x1, y0, y1 = STAIR
    outline = [(-T_OUT, -T_OUT), (L + T_OUT, -T_OUT), (L + T_OUT, W + T_OUT), (x1, W + T_OUT), (x1, y0),
               (x0, y0), (x0, W + T_OUT), (-T_OUT, W + T_OUT)]
    # Slab of the upper storey: its top is the storey's floor (local z = 0).
    h.product("IFCSLAB", 1, "Geschossdecke", h.shape([h.polygon_solid(outline, -T_SLAB, 0.0)]), (".FLOOR.",))
    h.product("IFCRAILING", 1, "Geländer", h.shape([h.box_solid(x0, y0 - 50.0, 0.0, x1, y0, 1000.0)]), (".GUARDRAIL.",))
    walls = outer_walls(h, 1, H_STOREY - T_SLAB)
    types = window_type(h)
    south = [x for x in walls if x[0].endswith("Süd")][0]
    add_window(h, 1, south, 2000.0, "Fenster Schlafen", types)
    add_window(h, 1, south, 8500.0, "Fenster Kind", types)
    roof_pl = w.add("IFCLOCALPLACEMENT", h.storeys[1][1], h.world)
    roof = w.add("IFCROOF", w.guid(), h.oh, "Flachdach", None, None, roof_pl, None, None, ".FLAT_ROOF.")
    h.storeys[1][2].append(roof)
    slab_pl = w.add("IFCLOCALPLACEMENT", roof_pl, h.world)
    top = H_STOREY - T_SLAB
    slab = w.add("IFCSLAB", w.guid(), h.oh, "Dachplatte", None, None, slab_pl,
                 h.shape([h.box_solid(-T_OUT, -T_OUT, top, L + T_OUT, W + T_OUT, top + 250.0)]), None, ".ROOF.")
    w.add("IFCRELAGGREGATES", w.guid(), h.oh, None, None, roof, [slab])


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "house.ifc")
    h = House()
    ground_floor(h)
    upper_floor(h)
    with open(out, "w", encoding="ascii") as f:
        f.write(h.finish())
    print("wrote", out)


if __name__ == "__main__":
    main()
