*KEYWORD
*TITLE
Drop test of the paper's Fig. 6: a sphere falls 1 m onto a sphere on a floor
$
$ Units: m, s, kg, N, Pa. Two spheres of radius 0.05 m, "rock" (E = 5 GPa, nu = 0.25,
$ rho = 2650 kg/m^3), with the particle card of the paper (Karajan et al., listing of
$ *CONTROL_DISCRETE_ELEMENT). The lower sphere rests on a 1 m x 1 m rigid floor at z = 0; the
$ gap between the two spheres' surfaces is 1 m, as in the paper's drop test.
$
*CONTROL_TERMINATION
$#  endtim    endcyc     dtmin    endeng    endmas     nosol
       1.0
*CONTROL_TIMESTEP
$#  dtinit    tssfac      isdo    tslimt     dt2ms      lctm     erode     ms1st
       0.0      0.05
$ output: particle and wall snapshots (VTU) every 10 ms, diagnostics.csv every 1 ms
*DATABASE_BINARY_D3PLOT
$#      dt      lcdt      beam     npltc    psetid
      0.01
*DATABASE_GLSTAT
$#      dt    binary      lcur     ioopt
     0.001
*CONTROL_DISCRETE_ELEMENT
$#   ndamp     tdamp      fric     fricr     normk    sheark       cap     mxnsc
     0.700     0.400      0.41     0.001      0.01    0.0029         0         0
$#   gamma    capvol    capang
      26.4      0.66      10.0
$
$ ---- the spheres -------------------------------------------------------------------------
*PART
$# heading
rock spheres
$#     pid     secid       mid     eosid      hgid      grav    adpopt      tmid
         1         1         1
*SECTION_SOLID
$#   secid    elform       aet
         1         1
*MAT_ELASTIC_TITLE
rock
$#     mid        ro         e        pr        da        db         k
         1    2650.0     5.0E9      0.25
$ MASS and INERTIA from eq. (2): M = 4/3 pi r^3 rho, I = 2/5 M r^2
*ELEMENT_DISCRETE_SPHERE
$#     nid       pid      mass   inertia    radius
         1         1  1.387537.001387537      0.05
         2         1  1.387537.001387537      0.05
*NODE
$#   nid               x               y               z      tc      rc
       1             0.0             0.0            0.05
       2             0.0             0.0            1.15
$
$ ---- the floor: one rigid shell, coupled to the spheres --------------------------------
*PART
$# heading
floor
$#     pid     secid       mid     eosid      hgid      grav    adpopt      tmid
         2         2         2
*SECTION_SHELL
$#   secid    elform      shrf       nip     propt
         2         2       1.0         2
$#      t1        t2        t3        t4
     0.005     0.005     0.005     0.005
*MAT_RIGID
$#     mid        ro         e        pr         n    couple         m     alias
         2    7850.0   2.0E+11       0.3
$#     cmo      con1      con2
       1.0         7         7
$#lco or a1       a2        a3        v1        v2        v3

*ELEMENT_SHELL
$#   eid     pid      n1      n2      n3      n4
       1       2      11      12      13      14
*NODE
$#   nid               x               y               z      tc      rc
      11            -0.5            -0.5             0.0
      12             0.5            -0.5             0.0
      13             0.5             0.5             0.0
      14            -0.5             0.5             0.0
*DEFINE_DE_TO_SURFACE_COUPLING
$#   slave    master     stype     mtype
         1         2         3         1
$#   frics     fricd      damp     bsort      lcvx      lcvy      lcvz     wearc
      0.41     0.001     0.700
$
$ ---- gravity: a constant base acceleration of 9.81 m/s^2 along +z, i.e. g along -z --------
*LOAD_BODY_Z
$#    lcid        sf    lciddr        xc        yc        zc       cid
         1      9.81
*DEFINE_CURVE_TITLE
gravity
$#    lcid      sidr       sfa       sfo      offa      offo    dattyp
         1
$#                a1                  o1
                 0.0                 1.0
               100.0                 1.0
*END
