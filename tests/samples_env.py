"""Small valid files of the environment and geometry formats, written fresh for tests.

``write_samples(folder)`` writes one file of each ``.env`` era (with the meshes they name),
the BYU cube of the thesis (Fig. 14), meshes in every trimesh format we read (a Collada file
with a Z-up node transform among them) and a two-link URDF, and returns their paths.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tests.sample_files import write_texts
from vizmo.formats.mesh import save_mesh
from vizmo.model import Mesh

THESIS_CUBE = """\
1      8      12      36 // #parts, #vertices, #polygons, #number of edges
1      12 // beggining and end polygon indexes
0.95 0.95 0.95 // vertex1 (x, y, z)
0.95 0.95 -0.95 // vertex2 (x, y, z)
0.95 -0.95 0.95 //
0.95 -0.95 -0.95 //
-0.95 0.95 0.95 //
-0.95 0.95 -0.95 //
-0.95 -0.95 0.95 //
-0.95 -0.95 -0.95 // vertex8 (x, y, z)
1 5 -7 // triangle formed by vertices 1, 5, 7
1 7 -3
1 2 -6
1 6 -5
1 3 -4
1 4 -2
5 6 -8
5 8 -7
2 4 -8
2 8 -6
3 7 -8
8 8 -4
"""

PLATE = """\
1 8 6 24
1 6
-4 -0.1 -4
4 -0.1 -4
4 0.1 -4
-4 0.1 -4
-4 -0.1 4
4 -0.1 4
4 0.1 4
-4 0.1 4
1 2 3 -4
5 8 7 -6
1 5 6 -2
2 6 7 -3
3 7 8 -4
4 8 5 -1
"""

LINK_OBJ = """\
# a 1 x 0.2 x 0.2 bar along x
v 0 -0.1 -0.1
v 1 -0.1 -0.1
v 1 0.1 -0.1
v 0 0.1 -0.1
v 0 -0.1 0.1
v 1 -0.1 0.1
v 1 0.1 0.1
v 0 0.1 0.1
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
"""

NARROW_ENV = """\
# The 'narrow' environment: a rigid robot between two parallel plates.
Boundary Box [-10:10 ; -10:10 ; -10:10]
PositionRes 0.05
Orientation 0.05

Multibodies
3

Active
1
cube.g -c(1 0 0 1) Volumetric Rotational
Connections
0

Passive
plate.g -c(0.5 0.5 0.5 1) 0 2 0 0 0 0

Passive
plate.g -c(0.5 0.5 0.5 1) 0 -2 0 0 0 0
"""

ARM_ENV = """\
# A three-link arm on a free base, a floor to stand on and a moving obstacle.
Boundary Sphere [0 0 0 ; 20]
Multibodies
3

Active
4
cube.g -c(0.2 0.4 1 1) -a(None) Volumetric Rotational
link.obj -c(0 1 0 1) -t(wood.png) Joint
link.obj -a(Surface) 2.5 Joint
link.obj Joint
Adjacencies
1
0 2
Connections
3
0 1 Revolute -0.5:0.5
1 0 0 0 0 0   0 0 0 0   1 0 0 0 0 0
1 2 Spherical -1:1 -0.25:0.25
2 0 0 0 0 90   1.5707963267948966 0 0 0   0 0 0 0 0 0
2 3 NonActuated
2 0 0 0 0 0   0 0 0 0.5   0 0 0 0 0 0

Surface
floor
plate.g 0 -5 0 0 0 0

#VIZMO_MOVING Volumetric Translational
Passive
cube.g 5 5 5 0 45 0
"""

MAZE_ENV = """\
# A 2D maze: a planar robot among four walls.
Boundary Box2D [-10:10 ; -10:10]
Multibodies
5

Active
1
cube.g Planar Rotational
Connections
0

Passive
plate.g 0 6 0 90 0 0
Passive
plate.g 0 -6 0 90 0 0
Passive
plate.g 6 0 0 90 0 90
Passive
plate.g -3 2 0 90 0 90
"""

VIZMO_2013_ENV = """\
Boundary Box -8:7 -16.5:16.5 -9:11
Multibodies
2

Active
2
#VIZMO_COLOR 0 1 0.34
cube.g Volumetric Rotational
link.obj Joint
Connection
1
0 1 Revolute
1 0 0 0 0 0   0 0 0 0   0 0 0 0 0 0

Passive
#VIZMO_COLOR 0.5 0.5 0.5
plate.g 0 -3 0 0 0 0
"""

PLUM_ENV = """\
2
MultiBody   Active
2
#VIZMO_COLOR 0 1 0.34
FreeBody 0 link.obj 0 0 0 0 0 0
FreeBody 1 link.obj
Connection
1
0 1  Actuated
0.2 0 0 -90 0 0      90 0.2 0 30   Revolute 0 0 0 0 0 0

MultiBody   Pasive
2
FixedBody 0 plate.g 0 -3 0 0 0 0
FixedBody 1 plate.g 0 3 0 0 0 0
Connection
0
"""

OPENPPL_ENV = """\
Boundary Box [-10:10 ; -10:10 ; -10:10]

Obstacles
2

Passive
plate.g -c(0.5 0.5 0.5 1) 0 -2 0 0 0 0

Passive
cube.g 3 0 0 0 0 30
"""

ZUP_DAE = """\
<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset>
    <unit name="centimeter" meter="0.01"/>
    <up_axis>Z_UP</up_axis>
  </asset>
  <library_geometries>
    <geometry id="tetra" name="tetra">
      <mesh>
        <source id="tetra-pos">
          <float_array id="tetra-pos-array" count="12">0 0 0 100 0 0 0 100 0 0 0 100</float_array>
          <technique_common>
            <accessor source="#tetra-pos-array" count="4" stride="3">
              <param name="X" type="float"/>
              <param name="Y" type="float"/>
              <param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="tetra-vtx"><input semantic="POSITION" source="#tetra-pos"/></vertices>
        <triangles count="4">
          <input semantic="VERTEX" source="#tetra-vtx" offset="0"/>
          <p>0 2 1 0 1 3 0 3 2 1 2 3</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="placed" name="placed">
        <translate>10 20 30</translate>
        <instance_geometry url="#tetra"/>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"""
"""A tetrahedron in centimetres, Z up, moved by its node by (10, 20, 30)."""

TWO_LINK_URDF = """\
<?xml version="1.0"?>
<robot name="two_link">
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="base">
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><box size="0.2 0.2 0.1"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="upper">
    <inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0.5 0"/>
      <geometry><mesh filename="link.obj"/></geometry>
      <material name="red"><color rgba="1 0 0 1"/></material>
    </visual>
  </link>
  <link name="lower">
    <visual><geometry><cylinder radius="0.02" length="0.4"/></geometry></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="prismatic">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0 0 0.5" rpy="0.1 0.2 0"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="0" upper="0.3" effort="1" velocity="1"/>
  </joint>
</robot>
"""

ENV_SAMPLES = {
    "narrow.env": NARROW_ENV,
    "arm.env": ARM_ENV,
    "maze.env": MAZE_ENV,
    "vizmo2013.env": VIZMO_2013_ENV,
    "plum.env": PLUM_ENV,
    "openppl.env": OPENPPL_ENV,
}

BOX = Mesh(
    vertices=np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.25, 0.25) for z in (-1.0, 1.0)]),
    faces=np.array(
        [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],
            [0, 2, 6],
            [0, 6, 4],
            [1, 5, 7],
            [1, 7, 3],
        ]
    ),
)
"""A closed 1 x 0.5 x 2 box, for the mesh formats written through trimesh."""

TETRAHEDRON_STL = """\
solid tetrahedron
facet normal 0 0 -1
  outer loop
    vertex 0 0 0
    vertex 0 1 0
    vertex 1 0 0
  endloop
endfacet
facet normal 0 -1 0
  outer loop
    vertex 0 0 0
    vertex 1 0 0
    vertex 0 0 1
  endloop
endfacet
facet normal -1 0 0
  outer loop
    vertex 0 0 0
    vertex 0 0 1
    vertex 0 1 0
  endloop
endfacet
facet normal 0.577 0.577 0.577
  outer loop
    vertex 1 0 0
    vertex 0 1 0
    vertex 0 0 1
  endloop
endfacet
endsolid tetrahedron
"""
"""A unit corner tetrahedron in ASCII STL (:func:`save_mesh` writes binary STL)."""

TETRAHEDRON_PLY = """\
ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 4
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
0 0 1
3 0 2 1
3 0 1 3
3 0 3 2
3 1 2 3
"""
"""The same tetrahedron in ASCII PLY (:func:`save_mesh` writes binary PLY)."""

TRIMESH_FORMATS = (".stl", ".ply", ".off", ".glb", ".gltf")


def write_samples(folder: Path) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    texts = {
        **ENV_SAMPLES,
        "cube.g": THESIS_CUBE,
        "plate.g": PLATE,
        "link.obj": LINK_OBJ,
        "zup.dae": ZUP_DAE,
        "two_link.urdf": TWO_LINK_URDF,
        "tetrahedron.stl": TETRAHEDRON_STL,
        "tetrahedron.ply": TETRAHEDRON_PLY,
    }
    paths = write_texts(folder, texts)
    for suffix in TRIMESH_FORMATS:
        path = folder / f"box{suffix}"
        save_mesh(BOX, path)
        paths.append(path)
    return paths
