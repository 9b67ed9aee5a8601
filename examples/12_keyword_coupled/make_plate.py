#!/usr/bin/env python3
"""Writes plate.k: a clamped aluminium plate of 8 x 8 x 2 hexahedra (*ELEMENT_SOLID) with four
steel spheres (*ELEMENT_DISCRETE_SPHERE) falling on it under gravity, coupled by
*DEFINE_DE_TO_SURFACE_COUPLING on the segment set of its top faces. SI units.

    python3 examples/12_keyword_coupled/make_plate.py > examples/12_keyword_coupled/plate.k
"""
import math

NX, NY, NZ = 8, 8, 2
LX, LY, LZ = 0.2, 0.2, 0.006
R = 0.008  # sphere radius [m]


def node_id(i, j, k):
    return 1 + i + (NX + 1) * j + (NX + 1) * (NY + 1) * k


def elem_id(i, j, k):
    return 1 + i + NX * j + NX * NY * k


out = []
w = out.append
w("*KEYWORD")
w("*TITLE")
w("steel spheres on a clamped aluminium plate of hexahedra")
w("$ the run: 40 ms, TSSFAC = 0.1 of demfem's critical DEM step, output every 0.5 ms")
w("*CONTROL_TERMINATION")
w("$   ENDTIM")
w("     0.040")
w("*CONTROL_TIMESTEP")
w("$   DTINIT    TSSFAC")
w("       0.0       0.1")
w("*CONTROL_DISCRETE_ELEMENT")
w("$    NDAMP     TDAMP      FRIC     FRICR     NORMK    SHEARK")
w("       0.2       0.0       0.0       0.0      0.01  0.285714")
w("*DATABASE_GLSTAT")
w("   2.5e-04")
w("*DATABASE_BINARY_D3PLOT")
w("   2.0e-03")
w("*LOAD_BODY_Z")
w("$     LCID        SF")
w("         1      9.81")
w("*DEFINE_CURVE")
w("         1")
w("                 0.0                 1.0")
w("                 1.0                 1.0")
w("$ ---- the spheres: part 1, steel")
w("*PART")
w("spheres")
w("$      PID     SECID       MID")
w("         1         0         1")
w("*MAT_ELASTIC_TITLE")
w("steel")
w("$      MID        RO         E        PR")
w("         1    7850.0   2.0E+11       0.3")
w("$ ---- the plate: part 2, aluminium hexahedra (ELFORM 2: fully integrated)")
w("*PART")
w("plate")
w("         2         1         2")
w("*SECTION_SOLID")
w("$    SECID    ELFORM")
w("         1         2")
w("*MAT_ELASTIC_TITLE")
w("aluminium")
w("         2    2700.0   7.0E+10      0.33")
w("*NODE")
w("$    NID               X               Y               Z")
for k in range(NZ + 1):
    for j in range(NY + 1):
        for i in range(NX + 1):
            w(f"{node_id(i, j, k):8d}{i * LX / NX:16.8g}{j * LY / NY:16.8g}{k * LZ / NZ:16.8g}")
# four spheres over the plate, released at rest 2, 4, 6 and 8 mm above its top face
spheres = [(0.10, 0.10), (0.075, 0.10), (0.10, 0.125), (0.125, 0.075)]
for n, (x, y) in enumerate(spheres):
    z = LZ + R + 0.002 * (n + 1)
    w(f"{1001 + n:8d}{x:16.8g}{y:16.8g}{z:16.8g}")
w("*ELEMENT_SOLID")
w("$    EID     PID      N1      N2      N3      N4      N5      N6      N7      N8")
for k in range(NZ):
    for j in range(NY):
        for i in range(NX):
            b = [node_id(i, j, k), node_id(i + 1, j, k), node_id(i + 1, j + 1, k),
                 node_id(i, j + 1, k)]
            t = [node_id(i, j, k + 1), node_id(i + 1, j, k + 1), node_id(i + 1, j + 1, k + 1),
                 node_id(i, j + 1, k + 1)]
            w(f"{elem_id(i, j, k):8d}{2:8d}" + "".join(f"{n:8d}" for n in b + t))
w("$ ---- clamped edges: every node of the four side faces, all translations")
w("*SET_NODE_LIST")
w("$      SID")
w("         1")
edge = [node_id(i, j, k) for k in range(NZ + 1) for j in range(NY + 1) for i in range(NX + 1)
        if i in (0, NX) or j in (0, NY)]
for s in range(0, len(edge), 8):
    w("".join(f"{n:10d}" for n in edge[s:s + 8]))
w("*BOUNDARY_SPC_SET")
w("$     NSID       CID      DOFX      DOFY      DOFZ     DOFRX     DOFRY     DOFRZ")
w("         1         0         1         1         1         0         0         0")
w("$ ---- the top faces, the surface the spheres touch (normals up, N1-N4 counter-clockwise)")
w("*SET_SEGMENT")
w("         1")
for j in range(NY):
    for i in range(NX):
        seg = [node_id(i, j, NZ), node_id(i + 1, j, NZ), node_id(i + 1, j + 1, NZ),
               node_id(i, j + 1, NZ)]
        w("".join(f"{n:10d}" for n in seg))
w("*DEFINE_DE_TO_SURFACE_COUPLING")
w("$    SLAVE    MASTER     STYPE     MTYPE")
w("         1         1         3         2")
w("$    FRICS     FRICD      DAMP")
w("       0.0       0.0       0.2")
w("*ELEMENT_DISCRETE_SPHERE")
w("$      NID       PID      MASS   INERTIA    RADIUS")
for n in range(len(spheres)):
    w(f"{1001 + n:10d}{1:10d}{'':10s}{'':10s}{R:10.4g}")
w("*END")
print("\n".join(out))
