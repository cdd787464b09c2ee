"""`wbc robot import`: a URDF biped to an MJCF for the plant and a robot.yaml to edit.

MuJoCo reads the URDF (`mujoco.MjSpec.from_file`) and does the geometry work (fitting
primitives to meshes, fusing fixed links); the modules here edit its spec and guess what a
URDF does not say (feet, soles, torso, a stance): docs/robots.md. The entry point is
`wbc.urdf_import.importer.import_urdf`.
"""
